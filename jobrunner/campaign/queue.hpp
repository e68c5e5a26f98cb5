// The queue's operations on the store: what submit, status, results,
// cancel and retry do (their options are declared in cli/queue_commands.cpp).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "campaign/cost_model.hpp"
#include "sim/shear_run.hpp"
#include "store.hpp"

namespace rodflow::jobrunner {

// A submission: every (Q, I, seed) of the lists, from the parameters `base`
// (finalized, not yet validated: each task is).
struct SubmitRequest {
  std::string db;
  RunParams base;
  std::vector<double> q, inertial;  // inertial: any order (chains run from the highest down)
  std::vector<std::uint64_t> seeds;
  // Interparticle friction coefficients mu_p swept like Q (empty: base's).
  std::vector<double> friction;
  bool warm_start = false;
  double strain_equilibrate_warm = 10.0;  // for the chained tasks of --warm-start
  double strain_max_warm = -1.0;          // the chained tasks' strain_max (< 0: --strain-max)
  // The chained tasks' strain_steady_min: their averages begin no earlier
  // than this strain after the step in I (0: as soon as the steady state
  // is found; docs/step-response.md measures the relaxation).
  double strain_steady_min_warm = 0.0;
  bool dry_run = false;  // print the plan and its expected cost; write nothing
};
// Validates every task before writing any; prints what it added (or, dry
// run, the plan with its expected cost). Exit code.
int submit(const SubmitRequest& r);

// One task of a submission: its parameters, whether it starts from the task
// before it (a warm-start chain), and the parameters it would have as the
// first task of a chain (a fresh packing: what a repair reruns).
struct PlannedTask {
  RunParams p;
  bool has_parent = false;
  RunParams fresh;
};
// The tasks of a submission in the order submit queues them (per Q, per
// seed, I from the highest down), each validated: ParameterError at the
// first bad one, before anything is written.
std::vector<PlannedTask> expand_submission(const SubmitRequest& r);
// Queues `tasks` (a task with has_parent starts from the one before it);
// prints one line per task when `print`. Returns {added, already present}.
std::pair<int, int> queue_tasks(db::Store& store, const std::vector<PlannedTask>& tasks,
                                bool print);
// The lines of `submit --dry-run`: the header, then one row per task (its
// state in the database when it has one; a done task gets no cost). The
// row returns the task's expected cost (zero for a done task).
void print_plan_header();
TaskCost print_plan_row(const RunParams& p, bool warm, std::optional<db::TaskState> state,
                        const CostModel& model);

struct QueryOptions {
  std::string db;
  std::optional<double> q, inertial;
  std::vector<long long> ids;
  std::string state;
  std::string format = "table";
  bool all = false;
  double watch = 0.0;  // status --watch SECONDS
};

int status(const QueryOptions& o);
int results(const QueryOptions& o);
int cancel(const QueryOptions& o);
int retry(const QueryOptions& o);

}  // namespace rodflow::jobrunner
