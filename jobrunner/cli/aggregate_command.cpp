#include "cli/aggregate_command.hpp"

#include <memory>

#include "campaign/aggregate.hpp"
#include "cli/checks.hpp"
#include "cli/fit_options.hpp"

namespace rodflow::jobrunner {

void add_aggregate_command(Commands& commands) {
  auto o = std::make_shared<AggregateOptions>();
  CLI::App* app = commands.app().add_subcommand(
      "aggregate", "fit the quasi-static curves per Q into table curves");
  app->add_option("--db", o->db, "SQLite database file")->required()->check(existing_database());
  add_fit_window(*app, o->fit);
  commands.add({app,
                [o, app] {
                  o->fit = command_fit_window(*app, o->fit, o->db);
                  return aggregate(*o);
                },
                &o->db,
                {}});
}

}  // namespace rodflow::jobrunner
