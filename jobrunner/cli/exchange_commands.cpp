#include "cli/exchange_commands.hpp"

#include <memory>

#include "campaign/exchange.hpp"
#include "cli/checks.hpp"

namespace rodflow::jobrunner {

void add_export_results_command(Commands& commands) {
  auto o = std::make_shared<ExportOptions>();
  CLI::App* app = commands.app().add_subcommand(
      "export-results",
      "write the done tasks and their results to a CSV file (to commit or share)");
  app->add_option("--db", o->db, "SQLite database file")->required()->check(existing_database());
  app->add_option("--out", o->out, "CSV file to write")->required()->check(non_empty());
  auto force = std::make_shared<bool>(false);
  add_force_flag(*app, *force);
  commands.add({app,
                [o, force] {
                  check_output("--out", o->out, {o->db}, *force);
                  return export_results(*o);
                },
                &o->db,
                {}});
}

void add_import_results_command(Commands& commands) {
  auto o = std::make_shared<ImportOptions>();
  CLI::App* app = commands.app().add_subcommand(
      "import-results", "load exported results into a database as done tasks (skips what is done)");
  app->alias("import");
  app->add_option("--db", o->db, "SQLite database file (created if missing)")->required();
  app->add_option("files", o->files, "CSV files written by export")
      ->required()
      ->check(CLI::ExistingFile);
  commands.add({app, [o] { return import_results(*o); }, &o->db, {}, true});
}

}  // namespace rodflow::jobrunner
