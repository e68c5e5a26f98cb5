// Particle store, structure of arrays: one array per property, all of the
// same length. Orientation is a unit quaternion rotating the body frame
// (axis = body z) to the space frame; u caches the axis in space.
// Rotational state is the space-frame angular momentum L (exact free
// rotation of a symmetric top needs L); omega caches the angular velocity.
// Spheres (h = 0 for all) keep q, u, L and omega unused.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "geometry/vec.hpp"

namespace rodflow {

struct Particles {
  // Kinematics (space frame).
  std::vector<Vec3> x;        // centre position, in [0, L) per axis
  std::vector<Vec3> v;        // velocity (lab frame, includes the shear flow)
  std::vector<Quat> q;        // orientation
  std::vector<Vec3> u;        // axis unit vector, q * e_z
  std::vector<Vec3> ang_mom;  // angular momentum L about the centre
  std::vector<Vec3> omega;    // angular velocity
  // Forces of the current step.
  std::vector<Vec3> f;
  std::vector<Vec3> torque;
  // Shape and mass (constant during a run).
  std::vector<double> radius;
  std::vector<double> half_length;  // h, half the cylinder length
  std::vector<double> mass;
  std::vector<double> inv_mass;
  std::vector<double> i_par;   // moment of inertia about the axis
  std::vector<double> i_perp;  // about a normal axis

  std::size_t size() const noexcept { return x.size(); }
  void resize(std::size_t n);

  // Reorder every array so that new index k holds old index order[k].
  void permute(const std::vector<std::uint32_t>& order);
};

// Angular velocity of a symmetric top from its angular momentum and axis,
// given the inverse moments of inertia (the hot loop precomputes them):
// omega = L / I_perp + (1/I_par - 1/I_perp) (L . u) u.
inline Vec3 angular_velocity_inv(const Vec3& ang_mom, const Vec3& u, double inv_par,
                                 double inv_perp) noexcept {
  return ang_mom * inv_perp + ((inv_par - inv_perp) * ang_mom.dot(u)) * u;
}
inline Vec3 angular_velocity(const Vec3& ang_mom, const Vec3& u, double i_par,
                             double i_perp) noexcept {
  return angular_velocity_inv(ang_mom, u, 1.0 / i_par, 1.0 / i_perp);
}

}  // namespace rodflow
