#include "sim/preparation.hpp"

#include <cmath>
#include <string>

namespace rodflow {

namespace {
constexpr double kSlowDown = 0.45;  // compression slows down above this volume fraction
}  // namespace

bool Preparation::advance(Simulation& sim, const RunParams& params, std::uint64_t n,
                          double ly_target, double particle_volume) {
  for (std::uint64_t k = 0; k < n; ++k) {
    sim.step(false);
    ++steps_;
    if (stage_ == 0) {
      compress(sim, params, ly_target, particle_volume);
      continue;
    }
    if (settle(sim, params)) return true;
  }
  return false;
}

void Preparation::compress(Simulation& sim, const RunParams& params, double ly_target,
                           double particle_volume) {
  // Compress fast while dilute. Beyond kSlowDown, stress control goes
  // over to a proportional loop, d ln L_y / dt = G (P_yy - p_y) / p_y
  // with G a tenth of the fast rate: a slow compression while P_yy << p_y
  // (the pressure of an unjammed packing is mostly viscous), settling on
  // p_y without overshoot. Volume control compresses at rate G until the
  // target volume fraction.
  StepSettings& s = sim.settings_mutable();
  const bool stress = params.volume_fraction <= 0.0;
  const double phi = particle_volume / sim.box().volume();
  if (phi <= kSlowDown && !(!stress && sim.box().ly <= ly_target)) return;
  const double slow = 0.1 * s.max_box_rate;
  if (stress) {
    s.control = ShearControl::Stress;
    s.controller_time = params.pressure / (sim.contact_params().stiffness * slow);
    stage_ = 1;
  } else if (sim.box().ly <= ly_target) {
    s.imposed_box_rate = 0.0;
    sim.set_box_rate(0.0);
    sim.scale_ly(ly_target / sim.box().ly);
    stage_ = 1;
  } else {
    s.imposed_box_rate = -slow;
  }
}

bool Preparation::settle(Simulation& sim, const RunParams& params) {
  window_pressure_ += sim.pressure_yy();
  if (++window_count_ < window_steps_) return false;
  // End of a settling window: converged when the mean P_yy is within 5 %
  // of p_y (stress control) and the packing has come to rest.
  const bool stress = params.volume_fraction <= 0.0;
  const double mean_p = window_pressure_ / static_cast<double>(window_count_);
  window_pressure_ = 0.0;
  window_count_ = 0;
  ++windows_;
  const double ke = sim.kinetic_energy() / static_cast<double>(params.particles);
  const bool settled = ke < 1e-3 * params.pressure;  // per particle, p d^3 units
  // 5 % is plenty: the shear phase re-equilibrates the packing anyway.
  const bool on_target = !stress || std::abs(mean_p - params.pressure) < 0.05 * params.pressure;
  if (settled && on_target) return true;
  if (windows_ > 400) {
    throw PreparationError("preparation did not converge after " + std::to_string(steps_) +
                           " steps: mean P_yy = " + short_number(mean_p) +
                           " for target p_y = " + short_number(params.pressure) +
                           ", kinetic energy per particle " + short_number(ke));
  }
  return false;
}

}  // namespace rodflow
