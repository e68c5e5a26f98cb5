// Coulomb friction with a tangential spring that remembers the contact
// (docs/physics.md#friction): the model of LAMMPS `pair_style granular`
// with `tangential linear_history k_t x_gt mu_p` and `damping velocity`.
//
// Each contact carries xi, the elastic tangential displacement of i's
// surface relative to j's. Every force evaluation:
//   1. xi is turned into the current tangent plane (its component along the
//      normal n removed, its length kept): xi <- xi_p sqrt(|xi|^2 / |xi_p|^2),
//      xi_p = xi - (xi . n) n (xi <- 0 when the projection vanishes);
//   2. xi += v_t dt, v_t = v_c - (v_c . n) n the tangential part of the
//      relative velocity of the surfaces at the contact point;
//   3. F_t = -k_t xi - gamma_t v_t, gamma_t = x_gt b (b the normal dashpot);
//   4. Coulomb: when |F_t| > F_c = mu_p max(F_n, 0), F_n the normal force
//      with its damping, the contact slides: F_t <- F_c F_t / |F_t| and
//      xi <- -(F_t + gamma_t v_t) / k_t, the displacement whose spring alone
//      (with the damping) gives the capped force.
// F_t acts on i, -F_t on j. A pair that stops touching loses xi (xi = 0).
// Units: k_t in k, gamma_t in sqrt(k m), lengths in d, times in
// sqrt(rho d^3 / k).
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>

#include "contact/normal_contact.hpp"

namespace rodflow::contact {

struct TangentialContactParams {
  double friction = 0.0;   // mu_p, Coulomb coefficient (0: frictionless)
  double stiffness = 0.0;  // k_t, force per length
  double damping = 0.0;    // gamma_t, force per velocity

  // From mu_p >= 0, k_t / k > 0 and x_gt >= 0 and the normal law (k, b).
  static TangentialContactParams from_ratios(double friction, double stiffness_ratio,
                                             double damping_ratio,
                                             const NormalContactParams& normal) {
    if (!(friction >= 0.0) || !std::isfinite(friction))
      throw std::invalid_argument("friction mu_p = " + std::to_string(friction) +
                                  " is not allowed: must be finite and >= 0");
    if (!(stiffness_ratio > 0.0) || !std::isfinite(stiffness_ratio))
      throw std::invalid_argument(
          "tangential stiffness k_t / k = " + std::to_string(stiffness_ratio) +
          " is not allowed: must be finite and > 0");
    if (!(damping_ratio >= 0.0) || !std::isfinite(damping_ratio))
      throw std::invalid_argument("tangential damping x_gt = " + std::to_string(damping_ratio) +
                                  " is not allowed: must be finite and >= 0");
    return {friction, stiffness_ratio * normal.stiffness, damping_ratio * normal.damping};
  }
};

// The law as an evaluator, templated on the number type T and its
// operations Ops (ScalarOps of contact/normal_contact.hpp, or a backend of the kernel layer), so
// that the reference loop (Simulation::force_kernel) and every SIMD lane perform the same IEEE
// operations in the same order: the same bits.
class TangentialContactEvaluator {
 public:
  using param_type = TangentialContactParams;

  // One contact: xi (in/out, the history), n the unit normal, vt the
  // tangential relative velocity, fn the normal force (with damping,
  // positive repulsive), dt the time step; writes the tangential force on i
  // into ft. neg_kt = -k_t, inv_neg_kt = 1 / -k_t (the slip reset multiplies
  // by it: no division per contact), gt = gamma_t, mu = mu_p. Returns the
  // mask of the contacts that slide (step 4: ft capped at the Coulomb limit).
  // Two square roots and two divisions per contact: the length kept in step
  // 1 is one root of the ratio of the squared lengths.
  template <class Ops, class T>
  static auto force(T (&xi)[3], const T (&n)[3], const T (&vt)[3], T fn, T neg_kt, T inv_neg_kt,
                    T gt, T mu, T dt, T (&ft)[3]) {
    const T zero = Ops::set1(0.0), one = Ops::set1(1.0);
    // 1. Into the tangent plane, length kept: scale = sqrt(|xi|^2 / |p|^2).
    const T along = (xi[0] * n[0] + xi[1] * n[1]) + xi[2] * n[2];
    const T old2 = (xi[0] * xi[0] + xi[1] * xi[1]) + xi[2] * xi[2];
    T p[3];
    for (int c = 0; c < 3; ++c) p[c] = xi[c] - along * n[c];
    const T p2 = (p[0] * p[0] + p[1] * p[1]) + p[2] * p[2];
    const auto some = Ops::gt(p2, zero);
    const T scale = Ops::select(some, Ops::sqrt(old2 / Ops::select(some, p2, one)), zero);
    // 2. The new displacement; 3. the force of spring and dashpot.
    for (int c = 0; c < 3; ++c) {
      xi[c] = p[c] * scale + vt[c] * dt;
      ft[c] = neg_kt * xi[c] - gt * vt[c];
    }
    // 4. The Coulomb limit.
    const T limit = mu * Ops::max(fn, zero);
    const T mag = Ops::sqrt((ft[0] * ft[0] + ft[1] * ft[1]) + ft[2] * ft[2]);
    const auto slip = Ops::gt(mag, limit);
    const T ratio = limit / Ops::select(slip, mag, one);
    for (int c = 0; c < 3; ++c) {
      const T capped = ft[c] * ratio;
      xi[c] = Ops::select(slip, (capped + gt * vt[c]) * inv_neg_kt, xi[c]);
      ft[c] = Ops::select(slip, capped, ft[c]);
    }
    return slip;
  }

  // The energy stored in the tangential spring, k_t |xi|^2 / 2.
  static double energy(double stiffness, const double (&xi)[3]) {
    return 0.5 * stiffness * ((xi[0] * xi[0] + xi[1] * xi[1]) + xi[2] * xi[2]);
  }
};

}  // namespace rodflow::contact
