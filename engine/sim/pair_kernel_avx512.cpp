// The AVX-512 backend of the pair kernel: 8 pairs per instruction. This file
// alone is compiled with -mavx512f -mavx512dq -mavx512vl (engine/CMakeLists.txt),
// runs only after a run-time CPU check, and keeps everything it instantiates
// local (anonymous namespace, templates on its own lane type), so that no
// AVX-512 code can stand in for a generic inline function elsewhere.
#include "integrate/drift_kernel.hpp"
#include "sim/pair_kernel.hpp"

#if defined(RODFLOW_HAVE_AVX512)
// GCC 12 warns inside its own gather intrinsic (an unset pass-through
// operand it never reads).
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#include <immintrin.h>

#include <cmath>

#include "integrate/drift_pipeline.hpp"
#include "sim/pair_pipeline.hpp"

namespace rodflow::kernel {
namespace {

struct Avx512 {
  static constexpr int W = 8;
  using V = __m512d;
  using M = __mmask8;
  using I = __m256i;
  static V set1(double x) { return _mm512_set1_pd(x); }
  static M first_n(int n) { return static_cast<M>((1u << n) - 1u); }
  static I load_idx(const std::uint32_t* p, M valid) { return _mm256_maskz_loadu_epi32(valid, p); }
  static I times3(I i) { return _mm256_add_epi32(_mm256_add_epi32(i, i), i); }
  static I iota(std::uint32_t m) {
    return _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(m)),
                            _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
  }
  static V gather(const double* base, I idx) { return _mm512_i32gather_pd(idx, base, 8); }
  static V load(const double* p, M valid) { return _mm512_maskz_loadu_pd(valid, p); }
  static void store(double* p, V v, M valid) { _mm512_mask_storeu_pd(p, valid, v); }
  // Compress in registers, then a masked store (the memory form of
  // vcompress is microcoded and slow on some cores).
  static void compress_store(double* p, M m, V v) {
    _mm512_mask_storeu_pd(p, first_n(__builtin_popcount(m)), _mm512_maskz_compress_pd(m, v));
  }
  static void compress_store_idx(std::uint32_t* p, M m, I v) {
    _mm256_mask_storeu_epi32(p, first_n(__builtin_popcount(m)), _mm256_maskz_compress_epi32(m, v));
  }
  static std::size_t popcount(M m) { return static_cast<std::size_t>(__builtin_popcount(m)); }
  static bool any(M m) { return m != 0; }
  static M lt(V a, V b) { return _mm512_cmp_pd_mask(a, b, _CMP_LT_OQ); }
  static M le(V a, V b) { return _mm512_cmp_pd_mask(a, b, _CMP_LE_OQ); }
  static M gt(V a, V b) { return _mm512_cmp_pd_mask(a, b, _CMP_GT_OQ); }
  static M ge(V a, V b) { return _mm512_cmp_pd_mask(a, b, _CMP_GE_OQ); }
  static M mand(M a, M b) { return static_cast<M>(a & b); }
  static M mor(M a, M b) { return static_cast<M>(a | b); }
  static M mnot(M a) { return static_cast<M>(~a); }
  static M mandnot(M a, M b) { return static_cast<M>(~a & b); }
  static V select(M m, V a, V b) { return _mm512_mask_blend_pd(m, b, a); }
  // max_pd(x, y) is (x > y) ? x : y, so std::max(a, b) = (a < b) ? b : a is
  // max_pd(b, a), signed zeros and NaN included; min likewise.
  static V max(V a, V b) { return _mm512_max_pd(b, a); }
  static V min(V a, V b) { return _mm512_min_pd(b, a); }
  static V sqrt(V a) { return _mm512_sqrt_pd(a); }
  static V abs(V a) { return _mm512_abs_pd(a); }
  static bool all(M m) { return m == 0xFF; }
  static I iota_masked(std::uint32_t m, M valid) { return _mm256_maskz_mov_epi32(valid, iota(m)); }
  static I times4(I i) { return _mm256_slli_epi32(i, 2); }
  static void scatter(double* base, I idx, V v, M valid) {
    _mm512_mask_i32scatter_pd(base, valid, idx, v, 8);
  }
  static void scatter3(double* base, I idx3, const pipeline::Vec<Avx512>& v, M valid) {
    scatter(base, idx3, v.x, valid);
    scatter(base + 1, idx3, v.y, valid);
    scatter(base + 2, idx3, v.z, valid);
  }
  static double reduce_max(V a) { return _mm512_reduce_max_pd(a); }
  // Lanes beyond the series' range: libm, lane by lane (rare: a particle
  // turning by more than 0.02 rad in one step).
  static void sinc_cos_large(V x, M small, V& sinc, V& cosine) {
    alignas(64) double xs[8], ss[8], cs[8];
    _mm512_store_pd(xs, x);
    _mm512_store_pd(ss, sinc);
    _mm512_store_pd(cs, cosine);
    for (int l = 0; l < 8; ++l) {
      if (small & (1u << l)) continue;
      ss[l] = std::sin(xs[l]) / xs[l];
      cs[l] = std::cos(xs[l]);
    }
    sinc = _mm512_load_pd(ss);
    cosine = _mm512_load_pd(cs);
  }
};

std::size_t avx512_rod(const PairInput& in, const ContactSlots& out, std::size_t m0,
                       std::size_t m1, bool* bad) {
  return pipeline::pair_chunk<Avx512, true>(in, out, m0, m1, bad);
}
std::size_t avx512_sphere(const PairInput& in, const ContactSlots& out, std::size_t m0,
                          std::size_t m1, bool* bad) {
  return pipeline::pair_chunk<Avx512, false>(in, out, m0, m1, bad);
}

double avx512_drift_rod(const DriftInput& in, std::size_t i0, std::size_t i1) {
  return pipeline::drift_range<Avx512, true>(in, i0, i1);
}
double avx512_drift_sphere(const DriftInput& in, std::size_t i0, std::size_t i1) {
  return pipeline::drift_range<Avx512, false>(in, i0, i1);
}

}  // namespace

namespace detail {
ChunkFunction avx512_chunk_function(bool rod) noexcept { return rod ? avx512_rod : avx512_sphere; }
DriftFunction avx512_drift_function(bool rod) noexcept {
  return rod ? avx512_drift_rod : avx512_drift_sphere;
}
}  // namespace detail
}  // namespace rodflow::kernel

#else
namespace rodflow::kernel::detail {
ChunkFunction avx512_chunk_function(bool) noexcept { return nullptr; }
DriftFunction avx512_drift_function(bool) noexcept { return nullptr; }
}  // namespace rodflow::kernel::detail
#endif
