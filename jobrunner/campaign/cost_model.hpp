// What a task will cost before it runs: shear strain -> time steps ->
// particle-steps -> CPU seconds, from the measured speed per Q (a built-in
// table of this project's production kernel, replaced by the speed of
// finished tasks when the database has some) and, for runs with automatic
// stopping, the strain their target error needs (calibrated on finished
// tasks: error^2 x strain x N is about constant at one Q and I).
//
// Pure functions of their inputs: the callers (submit --dry-run, status)
// read the database and print.
#pragma once

#include <string>
#include <vector>

#include "sim/shear_run.hpp"

namespace rodflow::jobrunner {

// One finished task, as the model uses it.
struct FinishedTask {
  double q = 1.0, inertial = 0.0;
  double particles = 0.0;
  double steps = 0.0;              // all steps, preparation included
  double preparation_steps = 0.0;  // 0 for a warm start
  double cpu_seconds = 0.0;        // one core (all threads' CPU time)
  double strain_averaged = 0.0;
  double strain_steady = 0.0;  // where the averages began (target runs)
  // Where the run stopped (0: not known, rows older than the column). For a
  // target run the steady state is only found later than it began: the
  // watched slow quantities (the rods' order) must pass the drift test
  // first, and the averages then start back at strain_steady.
  double strain_total = 0.0;
  bool target = false;  // automatic stopping
  // error^2 x strain_averaged x N of the target quantity: about constant for
  // one (Q, I), so the strain an error E needs is this / (E^2 N).
  double error_density = 0.0;
};

struct TaskCost {
  double strain = 0.0;       // expected shear strain
  double strain_max = 0.0;   // at most (= strain for fixed strains)
  double steps = 0.0;        // expected time steps, preparation included
  double cpu_seconds = 0.0;  // expected, one core
  double cpu_seconds_max = 0.0;
  std::string speed_from;   // "measured (k tasks near Q = ...)" or "built-in table"
  std::string strain_from;  // "fixed strains", "target error, calibrated ..." or "... (no data)"
};

class CostModel {
 public:
  explicit CostModel(std::vector<FinishedTask> finished = {});

  // warm: starts from its parent's final state (no preparation).
  TaskCost estimate(const RunParams& p, bool warm) const;

  // CPU seconds per particle-step at Q (one core), and where it came from.
  std::pair<double, std::string> seconds_per_particle_step(double q) const;

  // Time steps of strain gamma at the parameters' dt and shear rate.
  static double steps_for_strain(const RunParams& p, double strain);

  std::size_t calibration_tasks() const noexcept { return finished_.size(); }

 private:
  std::vector<FinishedTask> finished_;
};

// Built-in speed of the production kernel (particle-steps per CPU second,
// one core of the 2-core VM of docs/notes/performance.md, N = 500-1000, shear
// phase of a steady packing), linear in between, flat beyond the ends.
double builtin_particle_steps_per_second(double q);

// "3h12m", "45m", "12s".
std::string format_duration(double seconds);

}  // namespace rodflow::jobrunner
