// The run options shared by `run`, `submit` (and, through the tasks they
// write, `worker`): every run parameter of the engine's vocabulary as an
// option, --config FILE for a TOML file of the same keys, and the options
// that derive parameters (--log10-inertial, --rod-path, --dissipation-map).
#pragma once

#include <CLI/CLI.hpp>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/shear_run.hpp"

namespace rodflow::jobrunner {

// A bad or unreadable config file.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The --help group of the options that a config file may set (the run
// parameters, and submit's lists of them); no other key is read from a file.
inline constexpr const char* kRunGroup = "Run parameters";

// For the message of a bad option value that a config file gave (CLI11's
// message names the option): "key 'K' of config file 'F' (value 'V')", or ""
// when no file of the last expand_config set that option.
std::string config_source(const std::string& message);
// The config files that the last expand_config read keys from (inputs a
// command must not write over).
std::vector<std::string> config_files_read();

// The run options, bound to params.
struct RunOptions {
  RunParams params;
  std::optional<double> log10_inertial;
  bool force_rod_path = false;
  bool dissipation_map = false;
  // The Choice parameters set by their own --key option (damping_mass), by
  // key: the name given ("" when not given).
  std::map<std::string, std::string> choices;
  std::string config_file;  // consumed by expand_config before parsing
};

// Adds every run option (and --config FILE for a TOML file with the same
// keys; unknown keys are rejected) to the subcommand. task_keys = false
// leaves out --q, --inertial, --log10-inertial, --seed and --friction (submit
// takes lists).
void add_run_options(CLI::App& app, RunOptions& o, bool task_keys = true);

// Replaces every `--config FILE` in args (the arguments after the
// subcommand) by the file's keys as options, in place, so that options after
// it override the file. Throws ConfigError for an unknown key (naming it and
// the allowed keys) or an unreadable file.
std::vector<std::string> expand_config(const std::vector<std::string>& args, const CLI::App& app);

// Applies the derived options (log10 inertial, path) and validates.
// check = false leaves validation to the caller (submit validates each task).
RunParams finalize(const RunOptions& o, bool check = true);

}  // namespace rodflow::jobrunner
