// The drift of drift_kernel.hpp written once for any backend B (see
// kernel/pair_pipeline.hpp for the backend operations). Included only by the
// backend files.
#pragma once

#include <cstddef>
#include <cstdint>

#include "kernel/drift_kernel.hpp"
#include "kernel/lanes.hpp"

namespace rodflow::kernel::pipeline {

// Eigen's quaternion product (Geometry_SIMD.h), term for term.
template <class B>
inline Quat4<B> quat_mul(const Quat4<B>& a, const Quat4<B>& b) {
  return {(a.w * b.x + a.y * b.z) - (a.z * b.y - a.x * b.w),
          (a.w * b.y + a.y * b.w) + (a.z * b.x - a.x * b.z),
          (a.w * b.z - a.y * b.x) + (a.z * b.w + a.x * b.y),
          (a.w * b.w - a.y * b.y) - (a.z * b.z + a.x * b.x)};
}

// a + b c, component by component (Eigen's a += b * c).
template <class B>
inline Vec<B> add_scaled(const Vec<B>& a, const Vec<B>& b, typename B::V c) {
  return {a.x + b.x * c, a.y + b.y * c, a.z + b.z * c};
}

// angular_velocity_inv (system/particles.hpp): L / I_perp + (1/I_par - 1/I_perp) (L.u) u.
template <class B>
inline Vec<B> angular_velocity(const Vec<B>& lm, const Vec<B>& u, typename B::V inv_par,
                               typename B::V inv_perp) {
  const typename B::V along = (inv_par - inv_perp) * dot<B>(lm, u);
  return {lm.x * inv_perp + along * u.x, lm.y * inv_perp + along * u.y,
          lm.z * inv_perp + along * u.z};
}

// free_rotation.hpp's sinc_cos: the series below 1e-2, libm above (B::sinc_cos_large).
template <class B>
inline void sinc_cos(typename B::V x, typename B::V& sinc, typename B::V& cosine) {
  using V = typename B::V;
  const V one = B::set1(1.0);
  const V x2 = x * x;
  sinc = one -
         x2 / B::set1(6.0) *
             (one - x2 / B::set1(20.0) * (one - x2 / B::set1(42.0) * (one - x2 / B::set1(72.0))));
  cosine = one -
           x2 / B::set1(2.0) *
               (one - x2 / B::set1(12.0) * (one - x2 / B::set1(30.0) * (one - x2 / B::set1(56.0))));
  const auto small = B::lt(B::abs(x), B::set1(1e-2));
  if (!B::all(small)) B::sinc_cos_large(x, small, sinc, cosine);
}

// The half kick of the angular momentum, L += T dt/2, stored and returned.
template <class B>
inline Vec<B> angular_half_kick(const DriftInput& in, std::size_t i, typename B::M valid,
                                typename B::I i3, typename B::V hdt) {
  Vec<B> lm = B::load3(in.ang_mom, i, valid, i3);
  lm = add_scaled<B>(lm, B::load3(in.torque, i, valid, i3), hdt);
  B::store3(in.ang_mom, i, lm, valid, i3);
  return lm;
}

// omega from L about the particle's current axis u (angular_velocity above).
template <class B>
inline void store_omega(const DriftInput& in, std::size_t i, typename B::M valid, typename B::I i3,
                        const Vec<B>& lm) {
  const auto inv_par = B::load(in.inv_i_par + i, valid);
  const auto inv_perp = B::load(in.inv_i_perp + i, valid);
  const Vec<B> u = B::load3(in.u, i, valid, i3);
  B::store3(in.omega, i, angular_velocity<B>(lm, u, inv_par, inv_perp), valid, i3);
}

// Spin (with Rod false): spinning spheres, whose angular momentum takes its
// half kick and gives omega, with no orientation to turn.
template <class B, bool Rod, bool Spin = Rod>
double drift_range(const DriftInput& in, std::size_t i0, std::size_t i1) {
  using V = typename B::V;
  using M = typename B::M;
  using I = typename B::I;
  constexpr int W = B::W;
  const V dt = B::set1(in.dt), hdt = B::set1(in.hdt);
  const V zero = B::set1(0.0), one = B::set1(1.0), half = B::set1(0.5);
  const V lx = B::set1(in.lx), ly = B::set1(in.ly), lz = B::set1(in.lz);
  const V off = B::set1(in.offset), jump = B::set1(in.jump);
  const bool scaled = in.scale != 1.0;
  const V sm1 = B::set1(in.scale - 1.0);
  const V gd_sm1 = B::set1(in.gamma_dot * (in.scale - 1.0));
  const V half_ly_old = B::set1(0.5 * in.ly_old);
  V max_move2 = zero;
  for (std::size_t i = i0; i < i1; i += W) {
    const M valid = B::first_n(i1 - i < W ? static_cast<int>(i1 - i) : W);
    const I ii = B::iota_masked(static_cast<std::uint32_t>(i), valid);  // 0 beyond the end
    const I i3 = B::times3(ii);
    const V im = B::load(in.inv_mass + i, valid);
    Vec<B> v = B::load3(in.v, i, valid, i3);
    const Vec<B> f = B::load3(in.f, i, valid, i3);
    v = add_scaled<B>(v, f, im * hdt);
    const Vec<B> x0 = B::load3(in.x, i, valid, i3);
    const Vec<B> moved{v.x * dt, v.y * dt, v.z * dt};
    Vec<B> x{x0.x + moved.x, x0.y + moved.y, x0.z + moved.z};
    if (scaled) {
      const V dy = sm1 * x.y;
      v.x = v.x + gd_sm1 * (x.y - half_ly_old);
      x.y = x.y + dy;
    }
    const M above = B::ge(x.y, ly);
    const M below = B::mandnot(above, B::lt(x.y, zero));
    x.y = B::select(above, x.y - ly, B::select(below, x.y + ly, x.y));
    x.x = B::select(above, x.x - off, B::select(below, x.x + off, x.x));
    v.x = B::select(above, v.x - jump, B::select(below, v.x + jump, v.x));
    x.x = B::select(B::ge(x.x, lx), x.x - lx, x.x);
    x.x = B::select(B::ge(x.x, lx), x.x - lx, x.x);
    x.x = B::select(B::lt(x.x, zero), x.x + lx, x.x);
    x.x = B::select(B::lt(x.x, zero), x.x + lx, x.x);
    x.z = B::select(B::ge(x.z, lz), x.z - lz, x.z);
    x.z = B::select(B::lt(x.z, zero), x.z + lz, x.z);
    B::store3(in.x, i, x, valid, i3);
    B::store3(in.v, i, v, valid, i3);
    Vec<B> disp = B::load3(in.disp, i, valid, i3);
    disp = {disp.x + moved.x, disp.y + moved.y, disp.z + moved.z};
    B::store3(in.disp, i, disp, valid, i3);
    V move2 = dot<B>(disp, disp);
    if constexpr (Rod) {
      const V inv_par = B::load(in.inv_i_par + i, valid);
      const V inv_perp = B::load(in.inv_i_perp + i, valid);
      const Vec<B> lm = angular_half_kick<B>(in, i, valid, i3, hdt);
      const Vec<B> u0 = B::load3(in.u, i, valid, i3);
      // free_rotation_inv: space-frame rotation about L, body rotation about u.
      const V c_perp = dt * inv_perp;
      const Vec<B> theta{lm.x * c_perp, lm.y * c_perp, lm.z * c_perp};
      V sinc, cosine;
      sinc_cos<B>(half * B::sqrt(dot<B>(theta, theta)), sinc, cosine);
      const V hs = half * sinc;
      const Quat4<B> space{theta.x * hs, theta.y * hs, theta.z * hs, cosine};
      const V body_half = half * (inv_par - inv_perp) * dot<B>(lm, u0) * dt;
      V bsinc, bcos;
      sinc_cos<B>(body_half, bsinc, bcos);
      const Quat4<B> body{zero, zero, body_half * bsinc, bcos};
      const I i4 = B::times4(ii);
      const Quat4<B> q0 = B::load4(in.q, i, valid, i4);
      Quat4<B> q = quat_mul<B>(quat_mul<B>(space, q0), body);
      // Eigen's normalized(): divide by the norm when it is positive.
      const V n2 = (q.x * q.x + q.z * q.z) + (q.y * q.y + q.w * q.w);
      const M pos = B::gt(n2, zero);
      const V norm = B::sqrt(B::select(pos, n2, one));
      q = {B::select(pos, q.x / norm, q.x), B::select(pos, q.y / norm, q.y),
           B::select(pos, q.z / norm, q.z), B::select(pos, q.w / norm, q.w)};
      B::store4(in.q, i, q, valid, i4);
      // axis_of
      const V two = B::set1(2.0);
      const Vec<B> u{two * (q.x * q.z + q.w * q.y), two * (q.y * q.z - q.w * q.x),
                     one - two * (q.x * q.x + q.y * q.y)};
      B::store3(in.u, i, u, valid, i3);
      B::store3(in.omega, i, angular_velocity<B>(lm, u, inv_par, inv_perp), valid, i3);
      const Vec<B> ur = B::load3(in.u_ref, i, valid, i3);
      const Vec<B> du{u.x - ur.x, u.y - ur.y, u.z - ur.z};
      const V move = B::sqrt(move2) + B::load(in.half_length + i, valid) * B::sqrt(dot<B>(du, du));
      move2 = move * move;
    } else if constexpr (Spin) {
      store_omega<B>(in, i, valid, i3, angular_half_kick<B>(in, i, valid, i3, hdt));
    }
    // std::max(max_move2, move2) over the valid lanes.
    max_move2 = B::select(valid, B::max(max_move2, move2), max_move2);
  }
  return B::reduce_max(max_move2);
}

template <class B, bool Rod>
bool kick_range(const DriftInput& in, std::size_t i0, std::size_t i1) {
  using V = typename B::V;
  using M = typename B::M;
  using I = typename B::I;
  constexpr int W = B::W;
  const V hdt = B::set1(in.hdt), vmax2 = B::set1(in.vmax2);
  M bad = B::first_n(0);
  for (std::size_t i = i0; i < i1; i += W) {
    const M valid = B::first_n(i1 - i < W ? static_cast<int>(i1 - i) : W);
    const I ii = B::iota_masked(static_cast<std::uint32_t>(i), valid);
    const I i3 = B::times3(ii);
    const V kick = B::load(in.inv_mass + i, valid) * hdt;
    Vec<B> v = B::load3(in.v, i, valid, i3);
    const Vec<B> f = B::load3(in.f, i, valid, i3);
    v = add_scaled<B>(v, f, kick);
    B::store3(in.v, i, v, valid, i3);
    bad = B::mor(bad, B::mand(valid, B::mnot(B::le(dot<B>(v, v), vmax2))));
    if constexpr (Rod) {
      store_omega<B>(in, i, valid, i3, angular_half_kick<B>(in, i, valid, i3, hdt));
    }
  }
  return B::any(bad);
}

}  // namespace rodflow::kernel::pipeline
