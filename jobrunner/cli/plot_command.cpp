#include "cli/plot_command.hpp"

#include <memory>

#include "cli/checks.hpp"
#include "exec/plot_script.hpp"

namespace rodflow::jobrunner {

void add_plot_command(Commands& commands) {
  auto o = std::make_shared<PlotOptions>();
  CLI::App* app =
      commands.app().add_subcommand("plot", "figures (PNG, SVG) of a campaign, like the paper's");
  app->add_option("--db", o->db, "SQLite database file")->required()->check(CLI::ExistingFile);
  app->add_option("--out", o->out, "output folder")->required()->check(non_empty());
  app->add_option("--workdir", o->workdir,
                  "the workers' --workdir, for the orientation distributions");
  commands.add({app, [o] { return plot(*o); }, &o->db, {}});
}

}  // namespace rodflow::jobrunner
