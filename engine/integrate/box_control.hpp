// The box control in y: how L_y evolves from step to step, a feedback loop
// on the normal stress P_yy = -sigma_yy (ShearControl::Stress) or an
// imposed rate (ShearControl::Volume). The drift applies the rate:
// L_y' = (1 + rate dt) L_y (Simulation::drift). Units as
// sim/simulation.hpp (k = 1, d = 1).
#pragma once

#include <algorithm>

namespace rodflow {

// How L_y evolves.
enum class ShearControl {
  Stress,  // L_y follows a feedback loop on sigma_yy = -p_y
  Volume,  // L_y fixed
};

}  // namespace rodflow

namespace rodflow::integrate {

// The constants of the feedback (StepSettings documents the law).
struct BoxFeedback {
  double target_pressure = 0.0;  // p_y, force per area
  double controller_time = 0.0;  // the elastic loop's correction time, time
  double controller_gain = 0.0;  // ln L_y per unit strain per relative stress error
  double max_box_rate = 0.0;     // |d ln L_y / dt| at most, 1 / time
  double stiffness = 0.0;        // k of the normal contact law, force per length
  double gamma_dot = 0.0;        // imposed shear rate, 1 / time
};

// The integral feedback: d ln L_y / dt = (P_yy - p_y) g clamped to
// +-max_box_rate, g = max(1 / (k controller_time), controller_gain
// gamma_dot / p_y). L_y grows when P_yy exceeds p_y.
inline double feedback_rate(double pressure_yy, const BoxFeedback& f) {
  const double elastic = 1.0 / (f.stiffness * f.controller_time);
  const double strain_based = f.controller_gain * f.gamma_dot / f.target_pressure;
  const double rate = (pressure_yy - f.target_pressure) * std::max(elastic, strain_based);
  return std::clamp(rate, -f.max_box_rate, f.max_box_rate);
}

// The control's state: d ln L_y / dt, applied in the next drift.
class BoxControl {
 public:
  // After a step that measured P_yy: the feedback's rate (Stress), or the
  // imposed one (Volume: imposed_rate, 0 for a fixed L_y).
  void update(ShearControl control, double pressure_yy, const BoxFeedback& law,
              double imposed_rate) noexcept {
    rate_ = control == ShearControl::Stress ? feedback_rate(pressure_yy, law) : imposed_rate;
  }
  double rate() const noexcept { return rate_; }
  void set_rate(double rate) noexcept { rate_ = rate; }
  // L_y' / L_y over one drift of dt.
  double scale(double dt) const noexcept { return 1.0 + rate_ * dt; }

  template <class Archive>
  void checkpoint(Archive& ar) {
    ar.io("control/box_rate", rate_);
  }

 private:
  double rate_ = 0.0;
};

}  // namespace rodflow::integrate
