// Frictionless linear spring-dashpot normal contact (docs/physics.md#normal-contact-law):
//   F_i = (k delta - b v_n) n,
// n the unit vector from the closest point of j to that of i, delta the
// overlap, v_n = (v_i^c - v_j^c) . n the normal relative velocity at the
// contact point (positive when separating). Dissipated power b v_n^2.
//
// b and the collision time t_c follow from the restitution coefficient e of
// a head-on collision with reduced mass m_eff (damped oscillator
// m_eff x'' = -k x - b x'):
//   b   = -2 ln(e) sqrt(k m_eff) / sqrt(pi^2 + ln^2 e)
//   t_c = sqrt(pi^2 + ln^2 e) sqrt(m_eff / k)
// Units: k = 1, masses in rho d^3, times in sqrt(rho d^3 / k).
#pragma once

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace rodflow::contact {

struct NormalContactParams {
  double stiffness;  // k, force per length
  double damping;    // b, force per velocity
  double collision_time;

  // Derived from k, e in (0, 1] and the reduced mass of the reference pair.
  static NormalContactParams from_restitution(double stiffness, double restitution,
                                              double reduced_mass) {
    if (!(restitution > 0.0 && restitution <= 1.0)) {
      throw std::invalid_argument("restitution coefficient e = " + std::to_string(restitution) +
                                  " is outside the allowed range (0, 1]");
    }
    if (!(stiffness > 0.0) || !(reduced_mass > 0.0)) {
      throw std::invalid_argument("contact stiffness and reduced mass must be positive");
    }
    const double ln_e = std::log(restitution);
    const double root = std::sqrt(std::numbers::pi * std::numbers::pi + ln_e * ln_e);
    return {stiffness, -2.0 * ln_e * std::sqrt(stiffness * reduced_mass) / root,
            root * std::sqrt(reduced_mass / stiffness)};
  }
};

// The contact law as an evaluator (after HOOMD-blue's EvaluatorPair*): a
// param_type with the constants, and the force, dissipated power and stored
// energy of one contact, the force templated on the number type so that the
// reference loop (Simulation::force_kernel) and every backend of the kernel
// layer (kernel/pair_pipeline.hpp, one lane per pair) inline the same
// expression, operation for operation: every path gives the same bits.
//   force(delta, v_n)   = k delta - b v_n   along n, positive repulsive
//   dissipation(v_n)    = b v_n^2           power lost by the dashpot
//   energy(delta)       = k delta^2 / 2     stored in the spring
// delta > 0 is the overlap, v_n the normal relative velocity at the contact
// point (positive when separating).
class NormalContactEvaluator {
 public:
  using param_type = NormalContactParams;
  explicit NormalContactEvaluator(const param_type& p) noexcept : k_(p.stiffness), b_(p.damping) {}
  // The law for any number type (double, or a SIMD lane vector), given k, b.
  template <class T>
  static T force(T delta, T v_n, T k, T b) noexcept {
    return k * delta - b * v_n;
  }
  double force(double delta, double v_n) const noexcept {
    return force<double>(delta, v_n, k_, b_);
  }
  double dissipation(double v_n) const noexcept { return b_ * v_n * v_n; }
  double energy(double delta) const noexcept { return 0.5 * k_ * delta * delta; }

 private:
  double k_, b_;
};

}  // namespace rodflow::contact
