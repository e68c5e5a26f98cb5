// The scalar reference of the pair force, one listed pair at a time
// (Simulation::force_kernel), as small pure functions in the order the loop
// calls them: the pair's geometry, the contact point and relative motion,
// the contact law (engine/contact/: normal, and with friction tangential).
// kernel/pair_pipeline.hpp repeats every expression operation for operation
// (tests/engine/kernel/test_pair_kernel.cpp compares the two bit for bit): change one,
// change both. Units as contact/normal_contact.hpp.
#pragma once

#include <algorithm>
#include <cmath>

#include "contact/normal_contact.hpp"
#include "contact/tangential_contact.hpp"
#include "geometry/segment_distance.hpp"
#include "geometry/sheared_box.hpp"
#include "geometry/vec.hpp"

namespace rodflow::kernel::reference {

// What the pair force reads of one particle: centre, velocity, angular
// velocity, axis (rods), radius and half length of the cylinder (rods).
struct Body {
  const Vec3& x;
  const Vec3& v;
  const Vec3& omega;
  const Vec3& u;
  double radius;
  double half_length;
};

// Where a listed pair (i, j) may touch.
struct PairGeometry {
  Vec3 r;                   // x_i - x_j through the periodic / Lees-Edwards image
  int image = 0;            // Lees-Edwards images crossed in y (ShearedBox::minimum_image)
  Vec3 d;                   // i's closest point minus j's (r for spheres)
  double dist2 = 0.0;       // |d|^2
  double s = 0.0, t = 0.0;  // rods: the closest points along u_i, u_j from the centres
  double sum_r = 0.0;       // R_i + R_j
};

// The geometry of pair (i, j); false when it does not touch (|d| >= R_i +
// R_j; rods first by their centres against the reach R_i + R_j + h_i + h_j).
template <bool Rod>
inline bool pair_geometry(const geometry::ShearedBox& box, const Body& i, const Body& j,
                          PairGeometry& g) {
  g.r = i.x - j.x;
  g.image = box.minimum_image(g.r);
  const double sum_r = i.radius + j.radius;
  g.sum_r = sum_r;
  if constexpr (Rod) {
    const double reach = sum_r + i.half_length + j.half_length;
    if (g.r.squaredNorm() >= reach * reach) return false;
    const auto cp = geometry::closest_points(g.r, i.u, i.half_length, j.u, j.half_length);
    if (cp.dist2 >= sum_r * sum_r) return false;
    g.d = cp.d;
    g.dist2 = cp.dist2;
    g.s = cp.s;
    g.t = cp.t;
  } else {
    g.d = g.r;
    g.dist2 = g.r.squaredNorm();
    if (g.dist2 >= sum_r * sum_r) return false;
  }
  return true;
}

// A touching pair's contact: the overlap, the unit normal n (from j to i),
// the lever arms from each centre to the contact point (rods and spinning
// spheres), and the relative velocity of the surfaces there (i's minus j's,
// the shear flow's image jump removed) with its normal part v_n.
struct Contact {
  double delta = 0.0;  // R_i + R_j - |d|
  Vec3 nrm;
  Vec3 arm_i, arm_j;  // (Spin: set)
  Vec3 vrel;
  double vn = 0.0;  // vrel . n, positive when separating
};

// Spin: the particles turn (rods; spheres with friction). image_speed =
// gamma_dot L_y, the velocity jump across the y boundary.
template <bool Rod, bool Spin>
inline Contact contact_of(const PairGeometry& g, const Body& i, const Body& j, double image_speed) {
  Contact c;
  const double dist = std::sqrt(g.dist2);
  c.delta = g.sum_r - dist;
  // Coincident axes have no defined normal: push along y (never happens in
  // a sane state; the overlap guard reports it).
  c.nrm = dist > 0.0 ? Vec3(g.d * (1.0 / dist)) : Vec3::UnitY();
  c.vrel = i.v - j.v;
  c.vrel.x() -= g.image * image_speed;
  if constexpr (Rod) {
    // Contact point midway through the overlap, measured from each centre.
    c.arm_i = g.s * i.u - (i.radius - 0.5 * c.delta) * c.nrm;
    c.arm_j = g.t * j.u + (j.radius - 0.5 * c.delta) * c.nrm;
    c.vrel += i.omega.cross(c.arm_i) - j.omega.cross(c.arm_j);
  } else if constexpr (Spin) {
    // A spinning sphere: the contact point on the line of centres.
    const double ci = i.radius - 0.5 * c.delta, cj = j.radius - 0.5 * c.delta;
    c.arm_i = (-ci) * c.nrm;
    c.arm_j = cj * c.nrm;
    c.vrel += i.omega.cross(c.arm_i) - j.omega.cross(c.arm_j);
  }
  c.vn = c.vrel.dot(c.nrm);
  return c;
}

// The blow-up guard: an overlap beyond limit times the smaller radius (or NaN).
inline bool overlap_too_large(double delta, double ri, double rj, double limit) {
  return !(delta <= limit * std::min(ri, rj));
}

// The normal force F_n = k delta - b v_n (contact::NormalContactEvaluator),
// positive repulsive.
inline double normal_force(const Contact& c, double k, double b) {
  return contact::NormalContactEvaluator::force(c.delta, c.vn, k, b);
}

// The tangential law's constants (contact::TangentialContactParams, the
// stiffness negated as the law takes it, and its reciprocal) and the time step.
struct TangentialLaw {
  double neg_kt = 0.0, inv_neg_kt = 0.0, gt = 0.0, mu = 0.0, dt = 0.0;
};

// One contact of the tangential law: the history xi in (before this step) and
// out, the tangential relative velocity, the force on i, and whether it slides.
struct Tangential {
  double xi[3] = {0.0, 0.0, 0.0};
  double vt[3] = {0.0, 0.0, 0.0};
  double ft[3] = {0.0, 0.0, 0.0};
  double old2 = 0.0;  // |xi|^2 before
  bool slip = false;
};

// The tangential law (contact::TangentialContactEvaluator) on t.xi, given
// the contact and its normal force fn (with damping).
inline void tangential_force(const Contact& c, double fn, const TangentialLaw& law, Tangential& t) {
  double* const xi = t.xi;
  const double n3[3] = {c.nrm.x(), c.nrm.y(), c.nrm.z()};
  t.vt[0] = c.vrel.x() - c.vn * c.nrm.x();
  t.vt[1] = c.vrel.y() - c.vn * c.nrm.y();
  t.vt[2] = c.vrel.z() - c.vn * c.nrm.z();
  t.old2 = (xi[0] * xi[0] + xi[1] * xi[1]) + xi[2] * xi[2];
  t.slip = contact::TangentialContactEvaluator::force<contact::ScalarOps>(
      t.xi, n3, t.vt, fn, law.neg_kt, law.inv_neg_kt, law.gt, law.mu, law.dt, t.ft);
}

// The tangential dissipation of one contact (sample steps): the work of F_t
// on the relative motion of the surfaces, less what the spring of stiffness
// kt stored meanwhile (docs/physics.md#friction).
inline double tangential_power(const Tangential& t, double kt, double dt) {
  const double new2 = (t.xi[0] * t.xi[0] + t.xi[1] * t.xi[1]) + t.xi[2] * t.xi[2];
  return -((t.ft[0] * t.vt[0] + t.ft[1] * t.vt[1]) + t.ft[2] * t.vt[2]) -
         0.5 * kt * (new2 - t.old2) / dt;
}

// The total force on i, normal plus tangential (-it on j).
inline Vec3 with_tangential(const Vec3& normal, const Tangential& t) {
  return Vec3(normal.x() + t.ft[0], normal.y() + t.ft[1], normal.z() + t.ft[2]);
}

}  // namespace rodflow::kernel::reference
