// The AVX-512 backend of the pair kernel: 8 pairs per instruction. This file
// alone is compiled with -mavx512f -mavx512dq -mavx512vl (engine/CMakeLists.txt),
// runs only after a run-time CPU check, and keeps everything it instantiates
// local (anonymous namespace, templates on its own lane type), so that no
// AVX-512 code can stand in for a generic inline function elsewhere.
#include "kernel/avx512.hpp"

#if defined(RODFLOW_HAVE_AVX512)
// GCC 12 warns inside its own gather intrinsic (an unset pass-through
// operand it never reads).
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#include <immintrin.h>

#include <cmath>

#include "kernel/drift_pipeline.hpp"
#include "kernel/pair_pipeline.hpp"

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
  // Records of 8 doubles, one per lane: eight loads and an 8 x 8 transpose
  // (24 permutes) instead of eight gathers.
  static void load_records(const double* rec, I idx, V out[8]) {
    alignas(32) std::uint32_t k[8];
    _mm256_store_si256(reinterpret_cast<__m256i*>(k), idx);
    V r[8];
    for (int l = 0; l < 8; ++l) r[l] = _mm512_load_pd(rec + 8 * static_cast<std::size_t>(k[l]));
    const __m512i lo = _mm512_setr_epi64(0, 8, 1, 9, 2, 10, 3, 11);
    const __m512i hi = _mm512_setr_epi64(4, 12, 5, 13, 6, 14, 7, 15);
    V a[8];  // a[2p]: components 0-3 of rows 2p, 2p+1 interleaved; a[2p+1]: 4-7
    // NOLINTBEGIN(bugprone-implicit-widening-of-multiplication-result): indices below 8
    for (int p = 0; p < 4; ++p) {
      a[2 * p] = _mm512_permutex2var_pd(r[2 * p], lo, r[2 * p + 1]);
      a[2 * p + 1] = _mm512_permutex2var_pd(r[2 * p], hi, r[2 * p + 1]);
    }
    // NOLINTEND(bugprone-implicit-widening-of-multiplication-result)
    const __m512i lo2 = _mm512_setr_epi64(0, 1, 8, 9, 2, 3, 10, 11);
    const __m512i hi2 = _mm512_setr_epi64(4, 5, 12, 13, 6, 7, 14, 15);
    // b[4h + 2g + e]: rows 4g..4g+3, components 4h + 2e, 4h + 2e + 1
    V b[8];
    for (int h = 0; h < 2; ++h) {
      for (int g = 0; g < 2; ++g) {
        b[4 * h + 2 * g] = _mm512_permutex2var_pd(a[4 * g + h], lo2, a[4 * g + 2 + h]);
        b[4 * h + 2 * g + 1] = _mm512_permutex2var_pd(a[4 * g + h], hi2, a[4 * g + 2 + h]);
      }
    }
    const __m512i lo3 = _mm512_setr_epi64(0, 1, 2, 3, 8, 9, 10, 11);
    const __m512i hi3 = _mm512_setr_epi64(4, 5, 6, 7, 12, 13, 14, 15);
    for (int h = 0; h < 2; ++h) {
      for (int e = 0; e < 2; ++e) {
        out[4 * h + 2 * e] = _mm512_permutex2var_pd(b[4 * h + e], lo3, b[4 * h + 2 + e]);
        out[4 * h + 2 * e + 1] = _mm512_permutex2var_pd(b[4 * h + e], hi3, b[4 * h + 2 + e]);
      }
    }
  }
  // The 8 records of 4 doubles of spheres (x y z R, vx vy vz -): half-width
  // loads and a 4 x 8 transpose, 12 shuffles instead of 24.
  static void load_records4(const double* rec, I idx, V out[4]) {
    alignas(32) std::uint32_t k[8];
    _mm256_store_si256(reinterpret_cast<__m256i*>(k), idx);
    V z[4];  // z[p]: row p's components 0-3, then row p + 4's
    for (int p = 0; p < 4; ++p) {
      const __m256d a = _mm256_load_pd(rec + 4 * static_cast<std::size_t>(k[p]));
      const __m256d b = _mm256_load_pd(rec + 4 * static_cast<std::size_t>(k[p + 4]));
      z[p] = _mm512_insertf64x4(_mm512_castpd256_pd512(a), b, 1);
    }
    // t0: c0, c2 of rows 0, 1 (and 4, 5); t1: c1, c3; t2, t3 likewise rows 2, 3 (6, 7).
    const V t0 = _mm512_unpacklo_pd(z[0], z[1]), t1 = _mm512_unpackhi_pd(z[0], z[1]);
    const V t2 = _mm512_unpacklo_pd(z[2], z[3]), t3 = _mm512_unpackhi_pd(z[2], z[3]);
    const __m512i even = _mm512_setr_epi64(0, 1, 8, 9, 4, 5, 12, 13);
    const __m512i odd = _mm512_setr_epi64(2, 3, 10, 11, 6, 7, 14, 15);
    out[0] = _mm512_permutex2var_pd(t0, even, t2);
    out[1] = _mm512_permutex2var_pd(t1, even, t3);
    out[2] = _mm512_permutex2var_pd(t0, odd, t2);
    out[3] = _mm512_permutex2var_pd(t1, odd, t3);
  }
  static V load(const double* p, M valid) { return _mm512_maskz_loadu_pd(valid, p); }
  static void store(double* p, V v, M valid) { _mm512_mask_storeu_pd(p, valid, v); }
  // The lanes of m, packed to p[0, popcount(m)), p[popcount(m), 8) written
  // too. The compress in a register and a whole store: the compress to
  // memory is microcoded on some cores (AMD Zen 4: tens of cycles).
  static void compress_store(double* p, M m, V v) {
    _mm512_storeu_pd(p, _mm512_maskz_compress_pd(m, v));
  }
  static void compress_store_idx(std::uint32_t* p, M m, I v) {
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(p), _mm256_maskz_compress_epi32(m, v));
  }
  static std::size_t popcount(M m) { return static_cast<std::size_t>(__builtin_popcount(m)); }
  static unsigned bits(M m) { return m; }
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
  // 3-vectors of 8 consecutive particles (x0 y0 z0 x1 ...): three loads and
  // six permutes instead of three gathers; a partial block gathers.
  static pipeline::Vec<Avx512> load3(const double* base, std::size_t i, M valid, I i3) {
    if (valid != 0xFF) return {gather(base, i3), gather(base + 1, i3), gather(base + 2, i3)};
    const double* p = base + 3 * i;
    const V a0 = _mm512_loadu_pd(p), a1 = _mm512_loadu_pd(p + 8), a2 = _mm512_loadu_pd(p + 16);
    const V tx = _mm512_permutex2var_pd(a0, _mm512_setr_epi64(0, 3, 6, 9, 12, 15, 0, 0), a1);
    const V ty = _mm512_permutex2var_pd(a0, _mm512_setr_epi64(1, 4, 7, 10, 13, 0, 0, 0), a1);
    const V tz = _mm512_permutex2var_pd(a0, _mm512_setr_epi64(2, 5, 8, 11, 14, 0, 0, 0), a1);
    return {_mm512_permutex2var_pd(tx, _mm512_setr_epi64(0, 1, 2, 3, 4, 5, 10, 13), a2),
            _mm512_permutex2var_pd(ty, _mm512_setr_epi64(0, 1, 2, 3, 4, 8, 11, 14), a2),
            _mm512_permutex2var_pd(tz, _mm512_setr_epi64(0, 1, 2, 3, 4, 9, 12, 15), a2)};
  }
  // Quaternions (x y z w) of 8 consecutive particles: four loads, 12 permutes.
  static pipeline::Quat4<Avx512> load4(const double* base, std::size_t i, M valid, I i4) {
    if (valid != 0xFF)
      return {gather(base, i4), gather(base + 1, i4), gather(base + 2, i4), gather(base + 3, i4)};
    const double* p = base + 4 * i;
    const V a0 = _mm512_loadu_pd(p), a1 = _mm512_loadu_pd(p + 8);
    const V a2 = _mm512_loadu_pd(p + 16), a3 = _mm512_loadu_pd(p + 24);
    const __m512i low = _mm512_setr_epi64(0, 1, 2, 3, 8, 9, 10, 11);
    V out[4];
    for (int c = 0; c < 4; ++c) {
      const __m512i idx = _mm512_setr_epi64(c, 4 + c, 8 + c, 12 + c, 0, 0, 0, 0);
      out[c] = _mm512_permutex2var_pd(_mm512_permutex2var_pd(a0, idx, a1), low,
                                      _mm512_permutex2var_pd(a2, idx, a3));
    }
    return {out[0], out[1], out[2], out[3]};
  }
  static void store4(double* base, std::size_t i, const pipeline::Quat4<Avx512>& q, M valid, I i4) {
    if (valid != 0xFF) {
      scatter(base, i4, q.x, valid);
      scatter(base + 1, i4, q.y, valid);
      scatter(base + 2, i4, q.z, valid);
      scatter(base + 3, i4, q.w, valid);
      return;
    }
    double* p = base + 4 * i;
    const __m512i mix = _mm512_setr_epi64(0, 1, 8, 9, 4, 5, 12, 13);
    // NOLINTBEGIN(bugprone-implicit-widening-of-multiplication-result): k < 4, offsets below 32
    for (int k = 0; k < 4; ++k) {
      const __m512i idx = _mm512_setr_epi64(2 * k, 8 + 2 * k, 0, 0, 2 * k + 1, 9 + 2 * k, 0, 0);
      const V xy = _mm512_permutex2var_pd(q.x, idx, q.y);
      const V zw = _mm512_permutex2var_pd(q.z, idx, q.w);
      _mm512_storeu_pd(p + 8 * k, _mm512_permutex2var_pd(xy, mix, zw));
    }
    // NOLINTEND(bugprone-implicit-widening-of-multiplication-result)
  }
  static void store3(double* base, std::size_t i, const pipeline::Vec<Avx512>& v, M valid, I i3) {
    if (valid != 0xFF) {
      scatter3(base, i3, v, valid);
      return;
    }
    double* p = base + 3 * i;
    const V t0 = _mm512_permutex2var_pd(v.x, _mm512_setr_epi64(0, 8, 0, 1, 9, 0, 2, 10), v.y);
    const V t1 = _mm512_permutex2var_pd(v.x, _mm512_setr_epi64(0, 3, 11, 0, 4, 12, 0, 5), v.y);
    const V t2 = _mm512_permutex2var_pd(v.x, _mm512_setr_epi64(13, 0, 6, 14, 0, 7, 15, 0), v.y);
    _mm512_storeu_pd(p, _mm512_permutex2var_pd(t0, _mm512_setr_epi64(0, 1, 8, 3, 4, 9, 6, 7), v.z));
    _mm512_storeu_pd(p + 8,
                     _mm512_permutex2var_pd(t1, _mm512_setr_epi64(10, 1, 2, 11, 4, 5, 12, 7), v.z));
    _mm512_storeu_pd(p + 16,
                     _mm512_permutex2var_pd(t2, _mm512_setr_epi64(0, 13, 2, 3, 14, 5, 6, 15), v.z));
  }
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

}  // namespace

namespace detail {
// The instantiations on the local lane type have internal linkage.
ChunkFunction avx512_chunk_function(bool rod, bool friction, bool pair_damping) noexcept {
  return pipeline::chunk_for<Avx512>(rod, friction, pair_damping);
}
DriftFunction avx512_drift_function(bool rod, bool spin) noexcept {
  if (spin && !rod) return pipeline::drift_range<Avx512, false, true>;
  return rod ? pipeline::drift_range<Avx512, true> : pipeline::drift_range<Avx512, false>;
}
KickFunction avx512_kick_function(bool rod) noexcept {
  return rod ? pipeline::kick_range<Avx512, true> : pipeline::kick_range<Avx512, false>;
}
}  // namespace detail
}  // namespace rodflow::kernel

#else
namespace rodflow::kernel::detail {
ChunkFunction avx512_chunk_function(bool, bool, bool) noexcept { return nullptr; }
DriftFunction avx512_drift_function(bool, bool) noexcept { return nullptr; }
KickFunction avx512_kick_function(bool) noexcept { return nullptr; }
}  // namespace rodflow::kernel::detail
#endif
