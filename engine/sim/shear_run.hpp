// One simulation of the study: preparation (random placement, overdamped
// compression to p_y or to a volume fraction), shear at constant gamma_dot
// until the steady state, then time averages with block-averaged errors.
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
#include "sim/run_parameters.hpp"
#include "sim/simulation.hpp"
#include "system/random.hpp"

namespace rodflow {

// Raised when the overdamped compression does not reach the target.
class PreparationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// How the shear phase ended. FixedStrain: the paper's protocol
// (strain_equilibrate, then strain_average). The others need target_error > 0:
// the steady state was detected from the time series and averaging stopped
// when the error of target_quantity fell below target_error (TargetError),
// or strain_max was reached first, in the steady state (MaxStrain) or
// without ever detecting one (MaxStrainNotSteady: averages over the second
// half, not to be trusted).
enum class StopReason { FixedStrain, TargetError, MaxStrain, MaxStrainNotSteady };
const char* stop_reason_name(StopReason r) noexcept;

enum class Phase { Prepare, Equilibrate, Average, Done };
const char* phase_name(Phase ph) noexcept;

struct NamedEstimate {
  std::string name;
  observe::Estimate value;
};

// Time series of the sampled quantities, one column per name.
struct TimeSeries {
  std::vector<std::string> names;
  std::vector<std::vector<double>> columns;
  const std::vector<double>& column(const std::string& name) const;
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

// Configurations of the shear phase, one frame every RunParams::snapshot_strain
// of shear strain from strain 0 (the first frame is the start of the shear).
// Frame k is kept at the end of the first step whose strain is >= k S (one
// frame per step at most). Per frame: the shear strain of the shear phase,
// the simulation time (from the start of the preparation, sqrt(rho d^3 / k)),
// the box (L_x, L_y, L_z, Lees-Edwards offset; d), and per particle, in index
// order (particles keep their index for the whole run), the centre position
// (d, in [0, L) per axis), the orientation quaternion (w, x, y, z: body z ->
// axis) and the axis unit vector. Radius and half length (d) are constant in
// a run and stored once.
struct Snapshots {
  std::vector<double> strain, time;
  std::vector<std::vector<double>> box;           // 4 per frame
  std::vector<std::vector<double>> positions;     // 3 N per frame: x0 y0 z0 x1 ...
  std::vector<std::vector<double>> orientations;  // 4 N per frame: w0 x0 y0 z0 w1 ...
  std::vector<std::vector<double>> axes;          // 3 N per frame
  std::vector<double> radius, half_length;        // N
  std::size_t frames() const noexcept { return strain.size(); }

  template <class Archive>
  void checkpoint(Archive& ar) {
    io_version(ar, "snapshots/version", 1);
    ar.io("snapshots/strain", strain);
    ar.io("snapshots/time", time);
    ar.io("snapshots/box", box);
    ar.io("snapshots/positions", positions);
    ar.io("snapshots/orientations", orientations);
    ar.io("snapshots/axes", axes);
    ar.io("snapshots/radius", radius);
    ar.io("snapshots/half_length", half_length);
  }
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
  double total_strain() const noexcept;
  std::uint64_t total_steps() const noexcept { return sim_->steps(); }
  std::uint64_t preparation_steps() const noexcept { return prep_steps_; }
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
  const observe::DissipationMap& dissipation_map() const noexcept { return map_; }
  // Shear strain spanned by the samples in the histograms, the velocity
  // profile and the dissipation map (0 before the first sample after a reset).
  double strain_accumulated() const {
    const auto& strain = series_.columns[0];
    return accumulated_from_ < strain.size() ? strain.back() - strain[accumulated_from_] : 0.0;
  }
  // Empty unless params().snapshot_strain > 0.
  const Snapshots& snapshots() const noexcept { return snapshots_; }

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
  void check_steady_state();
  void reset_accumulators();
  void prepare_steps(std::uint64_t n);
  // Keeps a frame when the shear strain has reached the next multiple of
  // snapshot_strain (call only with snapshots on).
  void maybe_snapshot();
  // After loading a checkpoint: its series must be the vocabulary's
  // (observe/quantities.hpp) or a prefix of it, written by a build with
  // fewer quantities (new ones are appended); the missing columns get NaN
  // for the samples taken (their averages are NaN: NULL in the results).
  // Throws CheckpointError for any other list.
  void adopt_vocabulary();
  // The dissipation map's parts: with friction, the tangential one apart.
  observe::DissipationParts map_parts() const noexcept;

  RunParams params_;
  int threads_ = 1;
  Random rng_;
  std::optional<Simulation> sim_;
  Phase phase_ = Phase::Prepare;
  double gamma_dot_ = 0.0, dt_ = 0.0, ly_target_ = 0.0, l_max_ = 0.0, particle_volume_ = 0.0;
  std::uint64_t sample_every_ = 1, prep_steps_ = 0;

  // Preparation state.
  int prep_stage_ = 0;  // 0 compress, 1 settle under feedback (or at fixed L_y)
  std::uint64_t window_steps_ = 0, window_count_ = 0, windows_ = 0;
  double window_pressure_ = 0.0;

  // Averaging accumulators.
  TimeSeries series_;
  std::vector<double> theta_hist_;
  std::vector<double> profile_sum_, profile_count_;
  observe::DissipationMap map_;

  // Automatic stopping state: samples before steady_index_ are the
  // transient; the histograms, profile and map hold samples from
  // accumulated_from_ on (>= steady_index_ once steady).
  std::uint64_t check_every_ = 50, steady_index_ = 0, accumulated_from_ = 0;
  int steady_found_ = 0;
  double last_error_ = 0.0;
  StopReason stop_reason_ = StopReason::FixedStrain;
  Snapshots snapshots_;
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
  ar.io("run/preparation_steps", prep_steps_);
  ar.io("run/preparation_stage", prep_stage_);
  ar.io("run/window_steps", window_steps_);
  ar.io("run/window_count", window_count_);
  ar.io("run/windows", windows_);
  ar.io("run/window_pressure", window_pressure_);
  ar.io("series/names", series_.names);
  ar.io("series/columns", series_.columns);
  if (ar.loading()) adopt_vocabulary();
  ar.io("run/theta_histogram", theta_hist_);
  ar.io("run/profile_sum", profile_sum_);
  ar.io("run/profile_count", profile_count_);
  if (params_.dissipation_map == DissipationMapMode::On) map_.checkpoint(ar);
  if (version >= 2) {
    ar.io("run/check_every", check_every_);
    ar.io("run/steady_index", steady_index_);
    ar.io("run/accumulated_from", accumulated_from_);
    ar.io("run/steady_found", steady_found_);
    ar.io("run/last_error", last_error_);
    io_enum(ar, "run/stop_reason", stop_reason_);
  }  // version 1: the fixed protocol, whose defaults these are
  // Only tasks with snapshots have them (their hash differs from every task
  // written before snapshots existed).
  if (params_.snapshot_strain > 0.0) snapshots_.checkpoint(ar);
}

}  // namespace rodflow
