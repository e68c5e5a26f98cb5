#include "cli/run_command.hpp"

#include <memory>

#include "cli/checks.hpp"
#include "cli/run_options.hpp"
#include "exec/foreground.hpp"

namespace rodflow::jobrunner {

void add_run_command(Commands& commands) {
  struct Options {
    RunOptions run;
    ForegroundOptions foreground;
  };
  auto o = std::make_shared<Options>();
  CLI::App* app =
      commands.app().add_subcommand("run", "run one simulation in the foreground, no database");
  add_run_options(*app, o->run);
  app->add_flag("--json", o->foreground.json, "print the results as one JSON object");
  app->add_option("--threads", o->foreground.threads,
                  "cores for the run (results are bit-identical for any number)")
      ->capture_default_str()
      ->check(thread_count());
  app->add_flag("--quiet", o->foreground.quiet, "no progress on stderr");
  app->add_option("--out", o->foreground.output_file,
                  "also write the HDF5 output (time series, averages, final configuration)")
      ->check(non_empty());
  auto force = std::make_shared<bool>(false);
  add_force_flag(*app, *force);
  commands.add({app,
                [o, force] {
                  const RunParams p = finalize(o->run);
                  if (!o->foreground.output_file.empty())
                    check_output("--out", o->foreground.output_file, config_files_read(), *force);
                  return run_foreground(p, o->foreground);
                },
                nullptr,
                [app](const std::vector<std::string>& args) { return expand_config(args, *app); }});
}

}  // namespace rodflow::jobrunner
