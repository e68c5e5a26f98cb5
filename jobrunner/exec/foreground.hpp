// One task in the foreground (`rodflow run`): no database, no checkpoints;
// progress on stderr, the result on stdout as a table or one JSON object,
// optionally the task's output.h5.
#pragma once

#include <string>

#include "sim/shear_run.hpp"

namespace rodflow::jobrunner {

struct ForegroundOptions {
  bool json = false;        // the result as one JSON object (else a table)
  bool quiet = false;       // no progress on stderr
  int threads = 1;          // cores for one step (results do not depend on it)
  std::string output_file;  // the task's output.h5 (series, final state); "": none
};

// Runs the simulation of p (validated), prints the result; returns the
// process exit code (0 done, 2 bad parameters, 3 blow-up, 1 another failure).
int run_foreground(const RunParams& p, const ForegroundOptions& o);

}  // namespace rodflow::jobrunner
