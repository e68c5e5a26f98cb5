#include "cli/output_commands.hpp"

#include <map>
#include <memory>
#include <string>

#include "campaign/error_windows.hpp"
#include "cli/checks.hpp"
#include "io/snapshot_export.hpp"

namespace rodflow::jobrunner {

void add_export_snapshot_command(Commands& commands) {
  auto o = std::make_shared<ExportSnapshotOptions>();
  CLI::App* app = commands.app().add_subcommand(
      "export-snapshot",
      "write the configurations of a run's output.h5 (--snapshot-strain) as a LAMMPS dump (OVITO) "
      "or an XDMF file (ParaView)");
  auto force = std::make_shared<bool>(false);
  app->add_option("--input", o->output, "the file read: a run's or a task's output.h5")
      ->required()
      ->check(CLI::ExistingFile);
  app->add_option("--format", o->format, "lammps (dump) or xdmf")
      ->required()
      ->transform(CLI::CheckedTransformer(
          std::map<std::string, SnapshotFormat>{{"lammps", SnapshotFormat::Lammps},
                                                {"xdmf", SnapshotFormat::Xdmf}},
          CLI::ignore_case));
  auto* frame = app->add_option("--frame", o->frame,
                                "frame index, 0 = start of the shear (default: the last)")
                    ->check(integer_in(0, 1000000000));
  auto* all = app->add_flag("--all", o->all, "every frame (a trajectory)");
  frame->excludes(all);
  app->add_option("--out", o->out,
                  "the file written (for xdmf best beside output.h5; datasets are referenced "
                  "relative to it)")
      ->required()
      ->check(non_empty());
  add_force_flag(*app, *force);
  commands.add({app,
                [o, force] {
                  check_output("--out", o->out, {o->output}, *force);
                  return export_snapshot(*o);
                },
                nullptr,
                {}});
}

void add_error_windows_command(Commands& commands) {
  auto o = std::make_shared<ErrorWindowsOptions>();
  CLI::App* app = commands.app().add_subcommand(
      "error-windows",
      "check a run's error bars from the run itself: the spread of the means of windows of its "
      "averaged series against the windows' errors (ratio ~ 1: right; > 1: a slower fluctuation)");
  app->add_option("--input", o->output, "the file read: a run's output.h5 (run --out, or a task's)")
      ->required()
      ->check(CLI::ExistingFile)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  app->add_option("--window-strain", o->window_strain, "shear strain of one window")
      ->capture_default_str()
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast)
      ->check(real_in(0, 1e6, true));
  app->add_option("--from-strain", o->from_strain,
                  "start of the averaged part (default: where the run's averages begin)")
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast)
      ->check(real_in(0, 1e9, false));
  app->add_option("--quantities", o->quantities, "series to check (comma-separated)")
      ->delimiter(',')
      ->capture_default_str();
  app->add_option("--format", o->format, "table (Markdown, the default) or csv")
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast)
      ->transform(CLI::CheckedTransformer(
          std::map<std::string, WindowsFormat>{{"table", WindowsFormat::Table},
                                               {"csv", WindowsFormat::Csv}},
          CLI::ignore_case));
  commands.add({app, [o] { return error_windows(*o); }, nullptr, {}});
}

}  // namespace rodflow::jobrunner
