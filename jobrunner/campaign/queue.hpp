// The queue's operations on the store: what submit, status, results,
// cancel and retry do (their options are declared in cli/queue_commands.cpp).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "sim/shear_run.hpp"

namespace rodflow::jobrunner {

// A submission: every (Q, I, seed) of the lists, from the parameters `base`
// (finalized, not yet validated: each task is).
struct SubmitRequest {
  std::string db;
  RunParams base;
  std::vector<double> q, inertial;  // inertial: any order (chains run from the highest down)
  std::vector<std::uint64_t> seeds;
  bool warm_start = false;
  double strain_equilibrate_warm = 10.0;  // for the chained tasks of --warm-start
  double strain_max_warm = -1.0;          // the chained tasks' strain_max (< 0: --strain-max)
  bool dry_run = false;                   // print the plan and its expected cost; write nothing
};
// Validates every task before writing any; prints what it added (or, dry
// run, the plan with its expected cost). Exit code.
int submit(const SubmitRequest& r);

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
