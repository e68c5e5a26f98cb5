// `rodflow run`: one simulation in the foreground, no database.
#pragma once

#include <CLI/CLI.hpp>
#include <optional>

#include "sim/shear_run.hpp"

namespace rodflow::jobrunner {

// The run options shared by `run` (and later `submit`), bound to params.
struct RunOptions {
  RunParams params;
  std::optional<double> log10_inertial;
  bool json = false;
  bool quiet = false;
  bool force_rod_path = false;
};

// Adds every run option (and --config FILE for a TOML file with the same
// keys; unknown keys are rejected) to the subcommand.
void add_run_options(CLI::App& app, RunOptions& o);

// Applies the derived options (log10 inertial, path) and validates.
RunParams finalize(const RunOptions& o);

// Runs the simulation, prints the result; returns the process exit code.
int run_simulation(const RunOptions& o);

}  // namespace rodflow::jobrunner
