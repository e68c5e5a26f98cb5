// `rodflow run`: one simulation in the foreground, no database.
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/shear_run.hpp"

namespace rodflow::jobrunner {

// The run options shared by `run` (and later `submit`), bound to params.
// A bad or unreadable config file.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct RunOptions {
  RunParams params;
  std::optional<double> log10_inertial;
  bool json = false;
  bool quiet = false;
  bool force_rod_path = false;
  bool dissipation_map = false;
  int threads = 1;          // cores for one step (results do not depend on it)
  std::string output_file;  // `run --output`: the task's output.h5 (series, final state)
  std::string config_file;  // consumed by expand_config before parsing
};

// Adds every run option (and --config FILE for a TOML file with the same
// keys; unknown keys are rejected) to the subcommand. task_keys = false
// leaves out --q, --inertial, --log10-inertial, --seed (submit takes lists).
void add_run_options(CLI::App& app, RunOptions& o, bool task_keys = true);

// Replaces every `--config FILE` in args (the arguments after the
// subcommand) by the file's keys as options, in place, so that options after
// it override the file. Throws ConfigError for an unknown key (naming it and
// the allowed keys) or an unreadable file.
std::vector<std::string> expand_config(const std::vector<std::string>& args, const CLI::App& app);

// Applies the derived options (log10 inertial, path) and validates.
// check = false leaves validation to the caller (submit validates each task).
RunParams finalize(const RunOptions& o, bool check = true);

// Settings outside the validated range (see scripts/stress_test.sh).
std::vector<std::string> stability_warnings(const RunParams& p);

// Runs the simulation, prints the result; returns the process exit code.
int run_simulation(const RunOptions& o);

}  // namespace rodflow::jobrunner
