#include "cli/report_command.hpp"

#include <memory>

#include "cli/checks.hpp"
#include "cli/fit_options.hpp"
#include "exec/report_writer.hpp"

namespace rodflow::jobrunner {

void add_report_command(Commands& commands) {
  auto o = std::make_shared<ReportOptions>();
  CLI::App* app = commands.app().add_subcommand(
      "report",
      "one self-contained HTML page: task states and ETA, results, quasi-static fits, figures");
  app->add_option("--db", o->db, "SQLite database file")->required()->check(existing_database());
  app->add_option("--out", o->out, "HTML file to write (its folder must exist)")
      ->required()
      ->check(non_empty());
  app->add_option("--workdir", o->workdir,
                  "the workers' --workdir, for the orientation distributions and "
                  "dissipation maps")
      ->check(non_empty());
  add_fit_window(*app, o->fit);
  auto force = std::make_shared<bool>(false);
  add_force_flag(*app, *force);
  commands.add({app,
                [o, force, app] {
                  check_output("--out", o->out, {o->db}, *force);
                  o->fit = command_fit_window(*app, o->fit, o->db);
                  return write_report(*o);
                },
                &o->db,
                {}});
}

}  // namespace rodflow::jobrunner
