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

// Quaternion from a rotation vector theta (axis * angle), exact.
inline Quat rotation_quaternion(const Vec3& theta) noexcept {
  const double angle = theta.norm();
  if (angle == 0.0) return Quat::Identity();
  const double half = 0.5 * angle;
  const Vec3 axis = theta * (std::sin(half) / angle);
  return Quat(std::cos(half), axis.x(), axis.y(), axis.z());
}

// Orientation after free rotation over dt. u = q * e_z is the current axis.
inline Quat free_rotation(const Quat& q, const Vec3& ang_mom, const Vec3& u, double i_par,
                          double i_perp, double dt) noexcept {
  const Quat space = rotation_quaternion(ang_mom * (dt / i_perp));
  const double spin = (1.0 / i_par - 1.0 / i_perp) * ang_mom.dot(u) * dt;
  const double half = 0.5 * spin;
  const Quat body(std::cos(half), 0.0, 0.0, std::sin(half));
  return (space * q * body).normalized();
}

// Space-frame axis of orientation q: q * e_z (third column of the rotation).
inline Vec3 axis_of(const Quat& q) noexcept {
  const double w = q.w(), x = q.x(), y = q.y(), z = q.z();
  return {2.0 * (x * z + w * y), 2.0 * (y * z - w * x), 1.0 - 2.0 * (x * x + y * y)};
}

}  // namespace rodflow::integrate
