#include "kernel/dispatch.hpp"

#include <cmath>

#include "kernel/avx512.hpp"
#include "kernel/drift_pipeline.hpp"
#include "kernel/pair_pipeline.hpp"

namespace rodflow::kernel {

namespace {

// One lane: the reference arithmetic itself.
struct Scalar {
  static constexpr int W = 1;
  using V = double;
  using M = bool;
  using I = std::uint32_t;
  static V set1(double x) { return x; }
  static M first_n(int n) { return n > 0; }
  static I load_idx(const std::uint32_t* p, M valid) { return valid ? *p : 0u; }
  static I times3(I i) { return 3u * i; }
  static void load_records(const double* rec, I idx, V out[8]) {
    for (int c = 0; c < 8; ++c) out[c] = rec[8 * static_cast<std::size_t>(idx) + c];
  }
  static void load_records4(const double* rec, I idx, V out[4]) {
    for (int c = 0; c < 4; ++c)
      out[c] = rec[4 * static_cast<std::size_t>(idx) + c];  // sphere records
  }
  static V load(const double* p, M valid) { return valid ? *p : 0.0; }
  static void store(double* p, V v, M valid) {
    if (valid) *p = v;
  }
  // The lanes of m, packed to p (here at most one).
  static void compress_store(double* p, M m, V v) {
    if (m) *p = v;
  }
  static void compress_store_idx(std::uint32_t* p, M m, I v) {
    if (m) *p = v;
  }
  static std::size_t popcount(M m) { return m ? 1 : 0; }
  static unsigned bits(M m) { return m ? 1u : 0u; }  // lane l in contact: bit l
  static bool any(M m) { return m; }
  static M lt(V a, V b) { return a < b; }
  static M le(V a, V b) { return a <= b; }
  static M gt(V a, V b) { return a > b; }
  static M ge(V a, V b) { return a >= b; }
  static M mand(M a, M b) { return a && b; }
  static M mor(M a, M b) { return a || b; }
  static M mnot(M a) { return !a; }
  static M mandnot(M a, M b) { return !a && b; }  // (not a) and b
  static V select(M m, V a, V b) { return m ? a : b; }
  static V max(V a, V b) { return (a < b) ? b : a; }  // std::max
  static V min(V a, V b) { return (b < a) ? b : a; }  // std::min
  static V sqrt(V a) { return std::sqrt(a); }
  static V abs(V a) { return std::abs(a); }
  static bool all(M m) { return m; }
  static I iota_masked(std::uint32_t m, M valid) { return valid ? m : 0u; }
  static I times4(I i) { return 4u * i; }
  static double reduce_max(V a) { return a; }
  static pipeline::Vec<Scalar> load3(const double* base, std::size_t, M valid, I i3) {
    if (!valid) return {0.0, 0.0, 0.0};
    return {base[i3], base[i3 + 1], base[i3 + 2]};
  }
  static pipeline::Quat4<Scalar> load4(const double* base, std::size_t, M, I i4) {
    return {base[i4], base[i4 + 1], base[i4 + 2], base[i4 + 3]};
  }
  static void store4(double* base, std::size_t, const pipeline::Quat4<Scalar>& q, M valid, I i4) {
    if (!valid) return;
    base[i4] = q.x;
    base[i4 + 1] = q.y;
    base[i4 + 2] = q.z;
    base[i4 + 3] = q.w;
  }
  static void store3(double* base, std::size_t, const pipeline::Vec<Scalar>& v, M valid, I i3) {
    if (!valid) return;
    base[i3] = v.x;
    base[i3 + 1] = v.y;
    base[i3 + 2] = v.z;
  }
  static void sinc_cos_large(V x, M small, V& sinc, V& cosine) {
    if (!small) {
      sinc = std::sin(x) / x;
      cosine = std::cos(x);
    }
  }
};

bool cpu_has_avx512() noexcept {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
         __builtin_cpu_supports("avx512vl");
#else
  return false;
#endif
}

}  // namespace

bool available(Backend b) noexcept {
  switch (b) {
    case Backend::Scalar:
      return true;
    case Backend::Avx512:
      return detail::avx512_chunk_function(true, false, false) != nullptr && cpu_has_avx512();
  }
  return false;
}

Backend best_backend() noexcept {
  return available(Backend::Avx512) ? Backend::Avx512 : Backend::Scalar;
}

const char* backend_name(Backend b) noexcept {
  switch (b) {
    case Backend::Scalar:
      return "scalar";
    case Backend::Avx512:
      return "avx512";
  }
  return "?";
}

ChunkFunction chunk_function(Backend b, bool rod, bool friction, bool pair_damping) noexcept {
  if (b == Backend::Avx512 && available(b))
    return detail::avx512_chunk_function(rod, friction, pair_damping);
  return pipeline::chunk_for<Scalar>(rod, friction, pair_damping);
}

DriftFunction drift_function(Backend b, bool rod, bool spin) noexcept {
  if (b == Backend::Avx512 && available(b)) return detail::avx512_drift_function(rod, spin);
  if (spin && !rod) return pipeline::drift_range<Scalar, false, true>;
  return rod ? pipeline::drift_range<Scalar, true> : pipeline::drift_range<Scalar, false>;
}

KickFunction kick_function(Backend b, bool rod) noexcept {
  if (b == Backend::Avx512 && available(b)) return detail::avx512_kick_function(rod);
  return rod ? pipeline::kick_range<Scalar, true> : pipeline::kick_range<Scalar, false>;
}

}  // namespace rodflow::kernel
