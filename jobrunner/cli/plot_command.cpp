#include "cli/plot_command.hpp"

#include <algorithm>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "cli/checks.hpp"
#include "exec/plot_script.hpp"

namespace rodflow::jobrunner {

namespace {

// The figures (PNG, SVG) already in the output folder: plot writes over them.
std::vector<std::string> figure_files(const std::string& folder) {
  namespace fs = std::filesystem;
  std::vector<std::string> out;
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) return out;
  for (const auto& e : fs::directory_iterator(folder, ec)) {
    const auto ext = e.path().extension();
    if (e.is_regular_file(ec) && (ext == ".png" || ext == ".svg"))
      out.push_back(e.path().filename().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

void add_plot_command(Commands& commands) {
  auto o = std::make_shared<PlotOptions>();
  CLI::App* app =
      commands.app().add_subcommand("plot", "figures (PNG, SVG) of a campaign, like the paper's");
  app->add_option("--db", o->db, "SQLite database file")->required()->check(existing_database());
  app->add_option("--out", o->out, "output folder")->required()->check(non_empty());
  app->add_option("--workdir", o->workdir,
                  "the workers' --workdir, for the orientation distributions");
  auto force = std::make_shared<bool>(false);
  add_force_flag(*app, *force);
  commands.add({app,
                [o, force] {
                  check_output("--out", o->out, {o->db}, *force, true, figure_files(o->out));
                  return plot(*o);
                },
                &o->db,
                {}});
}

}  // namespace rodflow::jobrunner
