// Exact torque-free rotation of a symmetric top (I_1 = I_2 = I_perp,
// I_3 = I_par about the body z axis) over a time dt.
//
// With the space-frame angular momentum L constant, the motion is
//   R(t) = Rot(L_hat, |L| t / I_perp) R(0) Rot_body(e_z, (1/I_par - 1/I_perp) (L.u) t),
// whose angular velocity is L / I_perp + (1/I_par - 1/I_perp) (L.u) u, as it
// must be. Composed with half kicks of L by the torque this is a symplectic,
// time-reversible splitting (the rigid-body analogue of velocity Verlet,
// cf. Dullweber, Leimkuhler & McLachlan 1997; Omelyan 1998), and it keeps
// the quaternion normalised up to round-off (renormalised here anyway).
#pragma once

#include <cmath>

#include "geometry/vec.hpp"

namespace rodflow::integrate {

// sin(x) / x and cos(x). Per-step rotation angles are tiny (|omega| dt of
// order 1e-4), where the Taylor series to x^8 is exact in double precision
// (the next term is below 1e-20 relative for |x| < 1e-2); that saves the
// libm sincos call in the innermost rotation loop.
struct SinCos {
  double sinc;  // sin(x) / x
  double cos;
};
inline SinCos sinc_cos(double x) noexcept {
  if (std::abs(x) < 1e-2) {
    const double x2 = x * x;
    return {1.0 - x2 / 6.0 * (1.0 - x2 / 20.0 * (1.0 - x2 / 42.0 * (1.0 - x2 / 72.0))),
            1.0 - x2 / 2.0 * (1.0 - x2 / 12.0 * (1.0 - x2 / 30.0 * (1.0 - x2 / 56.0)))};
  }
  return {std::sin(x) / x, std::cos(x)};
}

// Quaternion from a rotation vector theta (axis * angle), exact.
inline Quat rotation_quaternion(const Vec3& theta) noexcept {
  const double half = 0.5 * theta.norm();
  const SinCos sc = sinc_cos(half);
  const Vec3 v = theta * (0.5 * sc.sinc);  // axis * sin(angle / 2)
  return Quat(sc.cos, v.x(), v.y(), v.z());
}

// Orientation after free rotation over dt. u = q * e_z is the current axis;
// inv_par, inv_perp the inverse moments of inertia.
inline Quat free_rotation_inv(const Quat& q, const Vec3& ang_mom, const Vec3& u, double inv_par,
                              double inv_perp, double dt) noexcept {
  const Quat space = rotation_quaternion(ang_mom * (dt * inv_perp));
  const double half = 0.5 * (inv_par - inv_perp) * ang_mom.dot(u) * dt;
  const SinCos sc = sinc_cos(half);
  const Quat body(sc.cos, 0.0, 0.0, half * sc.sinc);
  return (space * q * body).normalized();
}
inline Quat free_rotation(const Quat& q, const Vec3& ang_mom, const Vec3& u, double i_par,
                          double i_perp, double dt) noexcept {
  return free_rotation_inv(q, ang_mom, u, 1.0 / i_par, 1.0 / i_perp, dt);
}

// Space-frame axis of orientation q: q * e_z (third column of the rotation).
inline Vec3 axis_of(const Quat& q) noexcept {
  const double w = q.w(), x = q.x(), y = q.y(), z = q.z();
  return {2.0 * (x * z + w * y), 2.0 * (y * z - w * x), 1.0 - 2.0 * (x * x + y * y)};
}

}  // namespace rodflow::integrate
