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
// With the option damping_mass = pair (PairDampingParams below) every
// contact has its own b_ij, the same formula at the pair's reduced mass
// m_ij = m_i m_j / (m_i + m_j), so that every head-on binary collision has
// the restitution e (docs/physics.md#damping-and-collision-time).
// Units: k = 1, masses in rho d^3, times in sqrt(rho d^3 / k).
#pragma once

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace rodflow::contact {

// The arithmetic of the contact laws (this file's dashpot, the tangential
// law of contact/tangential_contact.hpp) for double: the kernel layer's lane
// types (kernel/pair_pipeline.hpp) provide the same operations.
struct ScalarOps {
  static double set1(double a) { return a; }
  static double sqrt(double a) { return std::sqrt(a); }
  static bool gt(double a, double b) { return a > b; }
  static double select(bool m, double a, double b) { return m ? a : b; }
  static double max(double a, double b) { return (a < b) ? b : a; }  // std::max
};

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
    return {stiffness, damping_of(-2.0 * ln_e, root, stiffness, reduced_mass),
            root * std::sqrt(reduced_mass / stiffness)};
  }

  // b = (-2 ln e) sqrt(k m_eff) / sqrt(pi^2 + ln^2 e), given -2 ln e and the
  // root: the expression of every b, the mean particles' (above) and each
  // pair's (PairDampingParams), so that equal masses give equal bits.
  template <class Ops, class T>
  static T damping_of(T neg_two_ln_e, T root, T stiffness, T reduced_mass) {
    return (neg_two_ln_e * Ops::sqrt(stiffness * reduced_mass)) / root;
  }
  static double damping_of(double neg_two_ln_e, double root, double stiffness,
                           double reduced_mass) {
    return damping_of<ScalarOps, double>(neg_two_ln_e, root, stiffness, reduced_mass);
  }
};

// The dashpot from each pair's reduced mass (run parameter damping_mass =
// pair): b_ij = (-2 ln e) sqrt(k m_ij) / sqrt(pi^2 + ln^2 e) with
// m_ij = m_i / (1 + m_i / m_j) (= m_i m_j / (m_i + m_j); this form gives
// exactly m / 2 for equal masses, so a pair of two mean particles gets the
// bits of NormalContactParams::damping), and the tangential dashpot
// gamma_t,ij = x_gt b_ij. on = false: the one b of NormalContactParams (and
// gamma_t of TangentialContactParams) for every pair, as before the option.
struct PairDampingParams {
  bool on = false;
  double neg_two_ln_e = 0.0;      // -2 ln e
  double root = 0.0;              // sqrt(pi^2 + ln^2 e)
  double tangential_ratio = 0.0;  // x_gt = gamma_t / b (with friction)

  static PairDampingParams from_restitution(double restitution, double tangential_ratio) {
    if (!(restitution > 0.0 && restitution <= 1.0)) {
      throw std::invalid_argument("restitution coefficient e = " + std::to_string(restitution) +
                                  " is outside the allowed range (0, 1]");
    }
    if (!(tangential_ratio >= 0.0) || !std::isfinite(tangential_ratio))
      throw std::invalid_argument("tangential damping x_gt = " + std::to_string(tangential_ratio) +
                                  " is not allowed: must be finite and >= 0");
    const double ln_e = std::log(restitution);
    return {true, -2.0 * ln_e, std::sqrt(std::numbers::pi * std::numbers::pi + ln_e * ln_e),
            tangential_ratio};
  }

  // b_ij of particles of masses mi, mj, for any number type T with its
  // operations Ops (contact::ScalarOps, or a backend of the kernel layer):
  // the same IEEE operations in the reference loop and in every lane.
  template <class Ops, class T>
  static T damping(T mi, T mj, T stiffness, T neg_two_ln_e, T root) {
    const T reduced = mi / (Ops::set1(1.0) + mi / mj);
    return NormalContactParams::damping_of<Ops>(neg_two_ln_e, root, stiffness, reduced);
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
  double dissipation(double v_n) const noexcept { return dissipation(v_n, b_); }
  // The same for a pair's own b (PairDampingParams).
  static double dissipation(double v_n, double b) noexcept { return b * v_n * v_n; }
  double energy(double delta) const noexcept { return 0.5 * k_ * delta * delta; }

 private:
  double k_, b_;
};

}  // namespace rodflow::contact
