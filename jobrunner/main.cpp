// rodflow: command-line entry point. Subcommands: run (one simulation in
// the foreground).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <iostream>

#include "run_command.hpp"
#include "version.hpp"

int main(int argc, char** argv) {
  using namespace rodflow;
  CLI::App app{"rodflow: rheology of dense flows of frictionless spherocylinders (DEM)"};
  app.require_subcommand(0, 1);
  bool show_version = false;
  app.add_flag("--version", show_version, "print the version and exit");

  jobrunner::RunOptions run_opts;
  CLI::App* run = app.add_subcommand("run", "run one simulation in the foreground, no database");
  jobrunner::add_run_options(*run, run_opts);
  run->add_flag("--json", run_opts.json, "print the results as one JSON object");
  run->add_flag("--quiet", run_opts.quiet, "no progress on stderr");

  // Expand --config FILE of the subcommand into options before parsing.
  std::vector<std::string> args(argv + 1, argv + argc);
  try {
    if (!args.empty() && args[0] == "run") {
      std::vector<std::string> rest(args.begin() + 1, args.end());
      rest = jobrunner::expand_config(rest, *run);
      args.resize(1);
      args.insert(args.end(), rest.begin(), rest.end());
    }
  } catch (const jobrunner::ConfigError& e) {
    std::fprintf(stderr, "rodflow: %s\n", e.what());
    return 2;
  }
  std::reverse(args.begin(), args.end());  // CLI11 takes a reversed vector
  try {
    app.parse(args);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  if (show_version) {
    std::printf("rodflow %s (git %s, %s, %s)\n", build::version, build::git_hash,
                build::build_type, build::compiler);
    return 0;
  }
  try {
    if (*run) return jobrunner::run_simulation(run_opts);
  } catch (const ParameterError& e) {
    std::fprintf(stderr, "rodflow: invalid parameter: %s\n", e.what());
    return 2;
  } catch (const NumericalBlowUp& e) {
    std::fprintf(stderr, "rodflow: %s\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rodflow: error: %s\n", e.what());
    return 1;
  }
  std::cout << app.help() << std::endl;
  return 0;
}
