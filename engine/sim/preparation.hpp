// The preparation of a shear run (docs/physics.md#preparation): the random
// placement compressed, overdamped, to p_y (stress control) or to the
// target volume fraction (volume control), then settling windows until the
// packing rests on target. The run (sim/shear_run.hpp) starts the shear when
// advance() says the packing is ready. Units as sim/simulation.hpp.
#pragma once

#include <cstdint>
#include <stdexcept>

#include "sim/run_parameters.hpp"
#include "sim/simulation.hpp"

namespace rodflow {

// Raised when the overdamped compression does not reach the target.
class PreparationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Preparation {
 public:
  // Settling windows of window_steps steps each (>= 1).
  Preparation() = default;
  explicit Preparation(std::uint64_t window_steps) noexcept : window_steps_(window_steps) {}

  // Up to n more steps of `sim`, compressing towards L_y = ly_target
  // (volume control) or p_y (stress control) and settling; true once the
  // packing is ready (after the step that found it so). particle_volume: the
  // particles' total volume (d^3). Throws PreparationError after 400
  // settling windows that did not converge.
  bool advance(Simulation& sim, const RunParams& params, std::uint64_t n, double ly_target,
               double particle_volume);

  // Steps taken so far (a warm start takes none: clear_steps).
  std::uint64_t steps() const noexcept { return steps_; }
  void clear_steps() noexcept { steps_ = 0; }

  template <class Archive>
  void checkpoint(Archive& ar) {
    ar.io("run/preparation_steps", steps_);
    ar.io("run/preparation_stage", stage_);
    ar.io("run/window_steps", window_steps_);
    ar.io("run/window_count", window_count_);
    ar.io("run/windows", windows_);
    ar.io("run/window_pressure", window_pressure_);
  }

 private:
  // Stage 0: one step of the compression; hands over to settling (stage 1).
  void compress(Simulation& sim, const RunParams& params, double ly_target, double particle_volume);
  // Stage 1: one step of a settling window; true when the packing is ready.
  bool settle(Simulation& sim, const RunParams& params);

  std::uint64_t steps_ = 0;
  int stage_ = 0;  // 0 compress, 1 settle under feedback (or at fixed L_y)
  std::uint64_t window_steps_ = 0, window_count_ = 0, windows_ = 0;
  double window_pressure_ = 0.0;
};

}  // namespace rodflow
