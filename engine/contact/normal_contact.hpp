// Frictionless linear spring-dashpot normal contact (SPEC.md):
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

// Magnitude of the normal force along n for overlap delta > 0 and normal
// relative velocity v_n. Positive is repulsive.
inline double normal_force(const NormalContactParams& p, double delta, double v_n) noexcept {
  return p.stiffness * delta - p.damping * v_n;
}

}  // namespace rodflow::contact
