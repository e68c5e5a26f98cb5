// One simulation of the study, the protocol: preparation (random placement,
// then sim/preparation.hpp: overdamped compression to p_y or to a volume
// fraction), shear at constant gamma_dot until the steady state, then time
// averages with block-averaged errors; when to stop is sim/stopping_rule.hpp,
// what is accumulated besides the time series sim/run_observers.hpp.
//
// The run advances in chunks (advance(max_steps)) so that the caller can
// report progress and checkpoint between chunks; the engine itself does no
// I/O. Units: mean diameter 1, density 1, stiffness 1 (docs/physics.md#units).
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "observe/block_average.hpp"
#include "sim/preparation.hpp"
#include "sim/run_observers.hpp"
#include "sim/run_parameters.hpp"
#include "sim/simulation.hpp"
#include "sim/stopping_rule.hpp"
#include "system/random.hpp"

namespace rodflow {

enum class Phase { Prepare, Equilibrate, Average, Done };
const char* phase_name(Phase ph) noexcept;

struct NamedEstimate {
  std::string name;
  observe::Estimate value;
};

struct RunResult {
  std::vector<NamedEstimate> estimates;  // mu, n1, n2, phi, z, z_nr, theta_av, s, ...
  const observe::Estimate& get(const std::string& name) const;
  std::vector<double> theta_bin_centres_deg, theta_pdf;  // pdf per degree
  std::vector<double> profile_y, profile_vx;  // y / L_y - 1/2 and <v_x> / (gamma_dot L_y)
  double profile_max_deviation = 0.0;         // max |profile_vx - profile_y|
  double strain_averaged = 0.0;
  double strain_steady = 0.0;  // shear strain where the averages begin
  double strain_total = 0.0;   // shear strain at the end
  StopReason stop_reason = StopReason::FixedStrain;
  std::uint64_t steps = 0, preparation_steps = 0, samples = 0, neighbor_builds = 0;
  double dt = 0.0, collision_time = 0.0, damping = 0.0, gamma_dot = 0.0;
  double lx = 0.0, lz = 0.0;
};

class ShearRun {
 public:
  explicit ShearRun(const RunParams& params);

  // Runs up to max_steps more steps (fewer if the run ends). Throws
  // NumericalBlowUp or PreparationError.
  void advance(std::uint64_t max_steps);

  Phase phase() const noexcept { return phase_; }
  bool done() const noexcept { return phase_ == Phase::Done; }
  // Strain of the shear phase so far and its total target.
  double strain() const noexcept { return sim_ ? sim_->strain() : 0.0; }
  // With a target error: strain_max until the steady state is found, then
  // an estimate from the error so far (error ~ 1/sqrt(strain)).
  double total_strain() const noexcept { return stopping_.total_strain(params_, series_); }
  std::uint64_t total_steps() const noexcept { return sim_->steps(); }
  std::uint64_t preparation_steps() const noexcept { return prep_.steps(); }
  // Estimated steps still needed for the shear phase.
  std::uint64_t remaining_shear_steps() const noexcept;

  const Simulation& simulation() const { return *sim_; }
  // Threads of each step (>= 1). Not a parameter of the run: results are
  // bit-identical for every thread count, and it is not checkpointed.
  void set_threads(int threads);
  int threads() const noexcept { return threads_; }
  // Force code of ordinary steps (Simulation::set_force_backend); for
  // benchmarks and checks: every choice gives the same bits.
  void set_force_backend(ForceBackend b) { sim_->set_force_backend(b); }
  // Verlet skin of the steps from now on (Simulation::set_skin), for
  // benchmarks of the list's cost: the task's parameters keep theirs.
  void set_skin(double skin) { sim_->set_skin(skin); }
  // Simulation::set_gather_all, for benchmarks.
  void set_gather_all(bool on) { sim_->set_gather_all(on); }
  const RunParams& params() const noexcept { return params_; }
  const TimeSeries& series() const noexcept { return series_; }
  const observe::DissipationMap& dissipation_map() const noexcept {
    return observers_.dissipation_map();
  }
  // Shear strain spanned by the samples in the histograms, the velocity
  // profile and the dissipation map (0 before the first sample after a reset).
  double strain_accumulated() const { return stopping_.strain_accumulated(series_); }
  // Empty unless params().snapshot_strain > 0.
  const Snapshots& snapshots() const noexcept { return observers_.snapshots(); }

  // Warm start (paper: steady state of another shear rate, then strain 10):
  // takes over the configuration and box of `parent`, a run of the same Q,
  // N and p_y, and starts this run's shear phase from it at this run's
  // shear rate, with fresh strain, accumulators and time series. Throws
  // ParameterError when the parent does not match.
  void warm_start_from(const ShearRun& parent);

  // The whole state of the run (the simulation, the phase, the random
  // generator, every accumulator and time series) for an exact
  // continuation. To restore: construct from the same parameters, then load.
  template <class Archive>
  void checkpoint(Archive& ar);

  // Averages so far (also usable before Done for a preview). Requires at
  // least one sample.
  RunResult result() const;

 private:
  void start_shear();
  void record_sample();
  bool adaptive() const noexcept { return params_.target_error > 0.0; }
  void check_steady_state();  // stopping_'s decision applied
  void prepare_steps(std::uint64_t n);
  // After loading a checkpoint: its series must be the vocabulary's
  // (observe/quantities.hpp) or a prefix of it, written by a build with
  // fewer quantities (new ones are appended); the missing columns get NaN
  // for the samples taken (their averages are NaN: NULL in the results).
  // Throws CheckpointError for any other list.
  void adopt_vocabulary();

  RunParams params_;
  int threads_ = 1;
  Random rng_;
  std::optional<Simulation> sim_;
  Phase phase_ = Phase::Prepare;
  double gamma_dot_ = 0.0, dt_ = 0.0, ly_target_ = 0.0, l_max_ = 0.0, particle_volume_ = 0.0;
  std::uint64_t sample_every_ = 1;

  Preparation prep_;
  TimeSeries series_;
  RunObservers observers_;  // snapshots, dissipation map, histogram, profile
  StoppingRule stopping_;
};

template <class Archive>
void ShearRun::checkpoint(Archive& ar) {
  const int version = io_version_since(ar, "run/version", 2, 1);
  sim_->checkpoint(ar);
  auto state = rng_.state();
  std::vector<std::uint64_t> words(state.begin(), state.end());
  for (int k = 0; k < 4; ++k) ar.io("run/rng_" + std::to_string(k), words[k]);
  for (int k = 0; k < 4; ++k) state[k] = words[k];
  rng_.set_state(state);
  io_enum(ar, "run/phase", phase_);
  ar.io("run/gamma_dot", gamma_dot_);
  ar.io("run/dt", dt_);
  ar.io("run/ly_target", ly_target_);
  ar.io("run/l_max", l_max_);
  ar.io("run/particle_volume", particle_volume_);
  ar.io("run/sample_every", sample_every_);
  prep_.checkpoint(ar);
  ar.io("series/names", series_.names);
  ar.io("series/columns", series_.columns);
  if (ar.loading()) adopt_vocabulary();
  observers_.checkpoint_accumulations(ar);
  if (version >= 2) stopping_.checkpoint(ar);  // version 1: the fixed protocol's defaults
  // Only tasks with snapshots have them (their hash differs from every task
  // written before snapshots existed).
  observers_.checkpoint_snapshots(ar);
}

}  // namespace rodflow
