// rodflow: command-line entry point. Subcommands: run (one simulation in the
// foreground), submit / worker / status / results / cancel / retry (the
// SQLite job queue), aggregate / plot / report (the campaign's curves,
// figures and HTML page), the import, export and Slurm tools, and campaign
// (a study stated in a campaign file). Each
// command declares its own options in cli/; here they are only registered,
// in the order `rodflow --help` lists them.
#include <CLI/CLI.hpp>

#include "cli/aggregate_command.hpp"
#include "cli/campaign_commands.hpp"
#include "cli/command.hpp"
#include "cli/exchange_commands.hpp"
#include "cli/fit_options.hpp"
#include "cli/output_commands.hpp"
#include "cli/plot_command.hpp"
#include "cli/queue_commands.hpp"
#include "cli/refine_command.hpp"
#include "cli/report_command.hpp"
#include "cli/run_command.hpp"
#include "cli/slurm_commands.hpp"
#include "cli/vocabulary_commands.hpp"
#include "cli/worker_command.hpp"

// Commands::main turns every error into an exit code; what is left (bad_alloc,
// CLI11's errors of a wrongly declared option) may terminate.
int main(int argc, char** argv) {  // NOLINT(bugprone-exception-escape)
  using namespace rodflow::jobrunner;
  CLI::App app{
      "rodflow: rheology of dense flows of spherocylinders, frictionless or frictional (DEM)"};
  Commands commands(app);
  add_run_command(commands);
  add_submit_command(commands);
  add_worker_command(commands);
  add_status_command(commands);
  add_results_command(commands);
  add_cancel_command(commands);
  add_retry_command(commands);
  add_fit_window_command(commands);
  add_aggregate_command(commands);
  add_plot_command(commands);
  add_quantities_command(commands);
  add_parameters_command(commands);
  add_report_command(commands);
  add_export_results_command(commands);
  add_export_snapshot_command(commands);
  add_error_windows_command(commands);
  add_import_results_command(commands);
  add_refine_command(commands);
  add_run_task_command(commands);
  add_slurm_command(commands);
  add_ingest_command(commands);
  add_campaign_commands(commands);
  return commands.main(argc, argv);
}
