// rodflow: command-line entry point. Subcommands: run (one simulation in the
// foreground), submit / worker / status / results / cancel / retry (the
// SQLite job queue), aggregate / plot / report (the campaign's curves,
// figures and HTML page), and the import, export and Slurm tools.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <map>

#include "campaign/result_grid.hpp"
#include "io/campaign_data.hpp"
#include "cli/checks.hpp"
#include "campaign/error_windows.hpp"
#include "io/snapshot_export.hpp"
#include "campaign/refine.hpp"
#include "cli/report_command.hpp"
#include "io/network_fs.hpp"
#include "observe/quantities.hpp"
#include "exec/run_task.hpp"
#include "exec/slurm.hpp"
#include "exec/plot_script.hpp"
#include "campaign/queue.hpp"
#include "cli/run_options.hpp"
#include "store.hpp"
#include "version.hpp"
#include "campaign/vocabulary.hpp"
#include "exec/worker.hpp"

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
  run->add_option("--threads", run_opts.threads,
                  "cores for the run (results are bit-identical for any number)")
      ->capture_default_str();
  run->add_flag("--quiet", run_opts.quiet, "no progress on stderr");
  run->add_option("--output", run_opts.output_file,
                  "also write the HDF5 output (time series, averages, final configuration)");

  jobrunner::SubmitOptions submit_opts;
  CLI::App* submit = app.add_subcommand("submit", "add (Q, I, seed) tasks or sweeps to the queue");
  jobrunner::add_submit_options(*submit, submit_opts);

  jobrunner::WorkerOptions worker_opts;
  CLI::App* worker = app.add_subcommand("worker", "run queued tasks");
  worker->add_option("--db", worker_opts.db, "SQLite database file")
      ->required()
      ->check(CLI::ExistingFile);
  worker->add_option("--workdir", worker_opts.workdir, "checkpoints, task files and logs")
      ->capture_default_str();
  worker->add_flag("--until-empty", worker_opts.until_empty, "stop when the queue is empty");
  worker->add_option("--max-tasks", worker_opts.max_tasks, "stop after N tasks (0: no limit)");
  worker->add_option("--checkpoint-minutes", worker_opts.checkpoint_minutes,
                     "wall time between checkpoints, minutes (fractions allowed)")
      ->capture_default_str();
  worker->add_option("--lease-seconds", worker_opts.lease_seconds, "lease duration")
      ->capture_default_str();
  worker->add_option("--heartbeat-seconds", worker_opts.heartbeat_seconds, "heartbeat interval")
      ->capture_default_str();
  worker->add_option("--max-attempts", worker_opts.max_attempts, "attempts before a task fails")
      ->capture_default_str();
  worker->add_option("--db-wait-seconds", worker_opts.db_wait_seconds,
                     "a database locked by another process: retry with backoff this long at most")
      ->capture_default_str();
  worker->add_option("--poll-seconds", worker_opts.poll_seconds,
                     "wait between two looks at an empty queue")
      ->capture_default_str();
  worker->add_flag("--quiet", worker_opts.quiet, "log to the log file only");
  worker->add_option("--threads", worker_opts.threads,
                     "cores for each task (results are bit-identical for any number)")
      ->capture_default_str();

  jobrunner::QueryOptions status_opts, results_opts, cancel_opts, retry_opts;
  CLI::App* status = app.add_subcommand("status", "task counts, running tasks, failures");
  jobrunner::add_filter_options(*status, status_opts);
  status->add_option("--watch", status_opts.watch, "refresh every SECONDS");
  CLI::App* results = app.add_subcommand("results", "steady-state averages with errors");
  jobrunner::add_filter_options(*results, results_opts);
  results->add_option("--format", results_opts.format, "table, csv or json")
      ->capture_default_str();
  CLI::App* cancel = app.add_subcommand("cancel", "cancel queued or running tasks");
  jobrunner::add_filter_options(*cancel, cancel_opts);
  CLI::App* retry = app.add_subcommand("retry", "queue failed or cancelled tasks again");
  jobrunner::add_filter_options(*retry, retry_opts);
  for (auto [cmd, o] : {std::pair{cancel, &cancel_opts}, std::pair{retry, &retry_opts}}) {
    cmd->add_option("ids", o->ids, "task ids");
    cmd->add_option("--state", o->state, "only tasks in this state");
    cmd->add_flag("--all", o->all, "every task");
  }

  jobrunner::AggregateOptions agg_opts;
  CLI::App* aggregate =
      app.add_subcommand("aggregate", "fit the quasi-static curves per Q into table curves");
  aggregate->add_option("--db", agg_opts.db, "SQLite database file")
      ->required()
      ->check(CLI::ExistingFile);
  // The fit window: the same options and defaults for aggregate and report.
  auto add_fit_window = [](CLI::App& cmd, jobrunner::FitWindow& w) {
    cmd.add_option("--i-min", w.i_min, "smallest I of the fits")->capture_default_str();
    cmd.add_option("--i-max", w.i_max, "largest I of the fits")->capture_default_str();
    cmd.add_option("--alpha", w.alpha, "fixed exponent for mu, N1, N2, phi")->capture_default_str();
    cmd.add_option("--alpha-z", w.alpha_z, "fixed exponent for Z")->capture_default_str();
  };
  add_fit_window(*aggregate, agg_opts.fit);

  jobrunner::PlotOptions plot_opts;
  CLI::App* plot = app.add_subcommand("plot", "figures (PNG, SVG) of a campaign, like the paper's");
  plot->add_option("--db", plot_opts.db, "SQLite database file")
      ->required()
      ->check(CLI::ExistingFile);
  plot->add_option("--out", plot_opts.out, "output folder")->required();
  plot->add_option("--workdir", plot_opts.workdir,
                   "the workers' --workdir, for the orientation distributions");

  std::string quantities_format = "table";
  CLI::App* quantities_cmd = app.add_subcommand(
      "quantities", "the output quantities: name, unit, meaning, results column, roles");
  quantities_cmd->add_option("--format", quantities_format, "table, markdown or json")
      ->capture_default_str();

  std::string parameters_format = "table";
  CLI::App* parameters_cmd = app.add_subcommand(
      "parameters", "the run parameters: key, option, unit, default, range, hash rule");
  parameters_cmd->add_option("--format", parameters_format, "table, markdown or json")
      ->capture_default_str();

  jobrunner::ReportOptions report_opts;
  CLI::App* report_cmd = app.add_subcommand(
      "report",
      "one self-contained HTML page: task states and ETA, results, quasi-static fits, figures");
  report_cmd->add_option("--db", report_opts.db, "SQLite database file")
      ->required()
      ->check(CLI::ExistingFile);
  report_cmd->add_option("--out", report_opts.out, "HTML file to write (its folder must exist)")
      ->required();
  report_cmd->add_option("--workdir", report_opts.workdir,
                         "the workers' --workdir, for the orientation distributions and "
                         "dissipation maps");
  add_fit_window(*report_cmd, report_opts.fit);

  jobrunner::ExportOptions export_opts;
  CLI::App* export_cmd = app.add_subcommand(
      "export-results", "write the done tasks and their results to a CSV file (to commit or share)");
  export_cmd->add_option("--db", export_opts.db, "SQLite database file")
      ->required()
      ->check(CLI::ExistingFile);
  export_cmd->add_option("--out", export_opts.out, "CSV file to write")->required();
  jobrunner::ExportSnapshotOptions snap_opts;
  CLI::App* snap_cmd = app.add_subcommand(
      "export-snapshot",
      "write the configurations of a run's output.h5 (--snapshot-strain) as a LAMMPS dump (OVITO) "
      "or an XDMF file (ParaView)");
  snap_cmd->add_option("--output", snap_opts.output, "a task's output.h5")
      ->required()
      ->check(CLI::ExistingFile);
  snap_cmd->add_option("--format", snap_opts.format, "lammps (dump) or xdmf")
      ->required()
      ->transform(CLI::CheckedTransformer(
          std::map<std::string, jobrunner::SnapshotFormat>{
              {"lammps", jobrunner::SnapshotFormat::Lammps},
              {"xdmf", jobrunner::SnapshotFormat::Xdmf}},
          CLI::ignore_case));
  auto* snap_frame = snap_cmd->add_option("--frame", snap_opts.frame,
                                          "frame index, 0 = start of the shear (default: the last)");
  auto* snap_all = snap_cmd->add_flag("--all", snap_opts.all, "every frame (a trajectory)");
  snap_frame->excludes(snap_all);
  snap_cmd->add_option("--out", snap_opts.out,
                       "file to write (for xdmf best beside output.h5; datasets are referenced "
                       "relative to it)")
      ->required();
  jobrunner::ErrorWindowsOptions win_opts;
  CLI::App* win_cmd = app.add_subcommand(
      "error-windows",
      "check a run's error bars from the run itself: the spread of the means of windows of its "
      "averaged series against the windows' errors (ratio ~ 1: right; > 1: a slower fluctuation)");
  win_cmd->add_option("--output", win_opts.output, "a run's output.h5 (run --output, or a task's)")
      ->required()
      ->check(CLI::ExistingFile)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  win_cmd->add_option("--window-strain", win_opts.window_strain, "shear strain of one window")
      ->capture_default_str()
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  win_cmd->add_option("--from-strain", win_opts.from_strain,
                      "start of the averaged part (default: where the run's averages begin)")
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  win_cmd->add_option("--quantities", win_opts.quantities, "series to check (comma-separated)")
      ->delimiter(',')
      ->capture_default_str();
  win_cmd->add_option("--format", win_opts.format, "table (Markdown, the default) or csv")
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast)
      ->transform(CLI::CheckedTransformer(
          std::map<std::string, jobrunner::WindowsFormat>{
              {"table", jobrunner::WindowsFormat::Table}, {"csv", jobrunner::WindowsFormat::Csv}},
          CLI::ignore_case));
  jobrunner::ImportOptions import_opts;
  CLI::App* import_cmd = app.add_subcommand(
      "import-results", "load exported results into a database as done tasks (skips what is done)");
  import_cmd->alias("import");
  import_cmd->add_option("--db", import_opts.db, "SQLite database file (created if missing)")
      ->required();
  import_cmd->add_option("files", import_opts.files, "CSV files written by export")
      ->required()
      ->check(CLI::ExistingFile);

  jobrunner::RefineOptions refine_opts;
  CLI::App* refine_cmd = app.add_subcommand(
      "refine", "add seeds where they most reduce the error of a quasi-static value per CPU second");
  refine_cmd->add_option("--db", refine_opts.db, "SQLite database file")
      ->required()
      ->check(CLI::ExistingFile);
  refine_cmd->add_option("--target-error-quasistatic", refine_opts.target_error,
                         "error wanted on the quasi-static value (I -> 0) of every Q")
      ->required();
  refine_cmd->add_option("--quantity", refine_opts.quantity,
                         "quantity whose quasi-static error is the target: " +
                             observe::joined_names(observe::is_fitted))
      ->capture_default_str();
  refine_cmd->add_option("--cpu-budget-hours", refine_opts.cpu_budget_hours,
                         "CPU-hours of the whole campaign, spent and planned (0: no limit)")
      ->capture_default_str();
  refine_cmd->add_option("--i-min", refine_opts.i_min, "smallest I of the fits")->capture_default_str();
  refine_cmd->add_option("--i-max", refine_opts.i_max, "largest I of the fits")->capture_default_str();
  refine_cmd->add_option("--alpha", refine_opts.alpha, "fixed exponent (0.5 for z)")
      ->capture_default_str();
  refine_cmd->add_option("--max-seeds", refine_opts.max_seeds_per_point, "seeds per point at most")
      ->capture_default_str();
  refine_cmd->add_option("--strain-steady-min", refine_opts.strain_steady_min,
                         "the new seeds' averages never begin before this shear strain (fresh "
                         "packings of rods: 5); default: that of the point's chain's first task");
  refine_cmd->add_flag("--dry-run", refine_opts.dry_run, "print the plan, submit nothing");
  jobrunner::RunTaskOptions task_opts;
  CLI::App* run_task = app.add_subcommand(
      "run-task", "run task directories written by `slurm submit` (what a Slurm array element runs)");
  run_task->add_option("--task-dir", task_opts.dirs,
                       "task directory (repeat for a warm-start chain, in order)")
      ->required()
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->check(CLI::ExistingDirectory);
  run_task->add_option("--checkpoint-minutes", task_opts.checkpoint_minutes,
                       "wall time between checkpoints, minutes")
      ->capture_default_str();
  run_task->add_option("--heartbeat-seconds", task_opts.heartbeat_seconds,
                       "wall time between two updates of state.json")
      ->capture_default_str();
  run_task->add_option("--threads", task_opts.threads, "cores for each task")
      ->capture_default_str();
  run_task->add_flag("--no-requeue", task_opts.no_requeue,
                     "on USR1 checkpoint and stop without `scontrol requeue`");

  CLI::App* slurm = app.add_subcommand("slurm", "run a campaign's tasks as Slurm array jobs");
  slurm->require_subcommand(1);
  jobrunner::SlurmSubmitOptions ssub;
  CLI::App* slurm_submit = slurm->add_subcommand(
      "submit", "write a directory per queued task and submit sbatch array jobs for them");
  slurm_submit->add_option("--db", ssub.db, "SQLite database file")
      ->required()
      ->check(CLI::ExistingFile);
  slurm_submit->add_option("--dir", ssub.dir,
                           "campaign directory, on a file system the compute nodes see")
      ->required();
  slurm_submit->add_option("--partition", ssub.partition, "sbatch --partition");
  slurm_submit->add_option("--time", ssub.time, "sbatch --time of each element (e.g. 12:00:00)");
  slurm_submit->add_option("--max-parallel", ssub.max_parallel,
                           "at most this many elements at once (%M of --array; 0: no limit)")
      ->capture_default_str();
  slurm_submit->add_option("--cpus-per-task", ssub.cpus_per_task,
                           "sbatch --cpus-per-task, also the threads of each task")
      ->capture_default_str();
  slurm_submit->add_option("--sbatch-arg", ssub.sbatch_args,
                           "one more sbatch option, as an #SBATCH line (repeatable)")
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->allow_extra_args(false);
  slurm_submit->add_flag("--dry-run", ssub.dry_run, "print the scripts; write and submit nothing");
  slurm_submit->add_option("--grace-seconds", ssub.grace_seconds,
                           "USR1 this long before the time limit: checkpoint and requeue")
      ->capture_default_str();
  slurm_submit->add_option("--max-array-size", ssub.max_array_size,
                           "elements per array job (0: the cluster's MaxArraySize)")
      ->capture_default_str();
  slurm_submit->add_option("--checkpoint-minutes", ssub.checkpoint_minutes,
                           "wall time between checkpoints of a task")
      ->capture_default_str();
  slurm_submit->add_option("--heartbeat-seconds", ssub.heartbeat_seconds,
                           "wall time between two updates of a task's state.json")
      ->capture_default_str();
  jobrunner::SlurmStatusOptions sstat;
  CLI::App* slurm_status = slurm->add_subcommand(
      "status", "each task of a campaign directory: done, running, pending, failed, missing");
  slurm_status->add_option("--dir", sstat.dir, "campaign directory of `slurm submit`")
      ->required()
      ->check(CLI::ExistingDirectory);

  jobrunner::IngestOptions ing;
  CLI::App* ingest = app.add_subcommand(
      "ingest", "load the finished results of a Slurm campaign directory (twice = once)");
  ingest->add_option("--db", ing.db, "SQLite database file")->required()->check(CLI::ExistingFile);
  ingest->add_option("--dir", ing.dir, "campaign directory of `slurm submit`")
      ->required()
      ->check(CLI::ExistingDirectory);
  ingest->add_option("--max-attempts", ing.max_attempts,
                     "a retryable element failure queues the task again below this")
      ->capture_default_str();

  // Every numeric option checked at the boundary: finite, digits for
  // integers, in range, the value and the range in the message
  // (cli_checks.hpp).
  {
    using jobrunner::integer_in;
    using jobrunner::real_in;
    struct Check {
      CLI::App* cmd;
      const char* name;
      CLI::Validator v;
    };
    const double year_minutes = 525600, day = 86400;
    const Check checks[] = {
        {run, "--threads", integer_in(1, 1024)},
        {run, "--output", jobrunner::non_empty()},
        {worker, "--workdir", jobrunner::non_empty()},
        {worker, "--max-tasks", integer_in(0, 1000000000)},
        {worker, "--checkpoint-minutes", real_in(0, year_minutes, true)},
        {worker, "--lease-seconds", real_in(0, 7 * day, true)},
        {worker, "--heartbeat-seconds", real_in(0, day, true)},
        {worker, "--max-attempts", integer_in(1, 1000)},
        {worker, "--poll-seconds", real_in(0, 3600, true)},
        {worker, "--db-wait-seconds", real_in(0, 7 * day)},
        {worker, "--threads", integer_in(1, 1024)},
        {submit, "--strain-equilibrate-warm", real_in(0, 1e6)},
        {submit, "--strain-max-warm", real_in(0, 1e6)},
        {status, "--watch", real_in(0, day)},
        {aggregate, "--i-min", real_in(0, 10, true)},
        {aggregate, "--i-max", real_in(0, 10, true)},
        {aggregate, "--alpha", real_in(0, 5, true)},
        {aggregate, "--alpha-z", real_in(0, 5, true)},
        {plot, "--out", jobrunner::non_empty()},
        {report_cmd, "--out", jobrunner::non_empty()},
        {report_cmd, "--workdir", jobrunner::non_empty()},
        {report_cmd, "--i-min", real_in(0, 10, true)},
        {report_cmd, "--i-max", real_in(0, 10, true)},
        {report_cmd, "--alpha", real_in(0, 5, true)},
        {report_cmd, "--alpha-z", real_in(0, 5, true)},
        {export_cmd, "--out", jobrunner::non_empty()},
        {snap_cmd, "--out", jobrunner::non_empty()},
        {snap_cmd, "--frame", integer_in(0, 1000000000)},
        {win_cmd, "--window-strain", real_in(0, 1e6, true)},
        {win_cmd, "--from-strain", real_in(0, 1e9, false)},
        {refine_cmd, "--target-error-quasistatic", real_in(0, 1e6, true)},
        {refine_cmd, "--cpu-budget-hours", real_in(0, 1e9)},
        {refine_cmd, "--i-min", real_in(0, 10, true)},
        {refine_cmd, "--i-max", real_in(0, 10, true)},
        {refine_cmd, "--alpha", real_in(0, 5, true)},
        {refine_cmd, "--max-seeds", integer_in(1, 1000)},
        {run_task, "--checkpoint-minutes", real_in(0, year_minutes, true)},
        {run_task, "--heartbeat-seconds", real_in(0, day, true)},
        {run_task, "--threads", integer_in(1, 1024)},
        {slurm_submit, "--dir", jobrunner::non_empty()},
        {slurm_submit, "--max-parallel", integer_in(0, 1000000)},
        {slurm_submit, "--cpus-per-task", integer_in(1, 1024)},
        {slurm_submit, "--grace-seconds", integer_in(1, 86400)},
        {slurm_submit, "--max-array-size", integer_in(0, 100000000)},
        {slurm_submit, "--checkpoint-minutes", real_in(0, year_minutes, true)},
        {slurm_submit, "--heartbeat-seconds", real_in(0, day, true)},
        {ingest, "--max-attempts", integer_in(1, 1000)},
    };
    for (const auto& c : checks) c.cmd->get_option(c.name)->check(c.v);
  }

  // Every command that opens a database refuses a network file system.
  bool allow_network_fs = false;
  std::vector<std::pair<CLI::App*, const std::string*>> db_commands = {
      {submit, &submit_opts.db},   {worker, &worker_opts.db},   {status, &status_opts.db},
      {results, &results_opts.db}, {cancel, &cancel_opts.db},   {retry, &retry_opts.db},
      {aggregate, &agg_opts.db},   {plot, &plot_opts.db},       {slurm_submit, &ssub.db},
      {ingest, &ing.db},           {refine_cmd, &refine_opts.db}, {export_cmd, &export_opts.db},
      {import_cmd, &import_opts.db}, {report_cmd, &report_opts.db}};
  for (auto& [cmd, path] : db_commands) {
    cmd->get_option("--db")->check(jobrunner::non_empty());
    cmd->add_flag("--allow-network-fs", allow_network_fs,
                  "open the database even on a network file system (NFS, Lustre, GPFS, ...), "
                  "where SQLite's locks are unreliable");
  }

  // Expand --config FILE of run / submit into options before parsing.
  std::vector<std::string> args(argv + 1, argv + argc);
  try {
    if (!args.empty() && (args[0] == "run" || args[0] == "submit")) {
      std::vector<std::string> rest(args.begin() + 1, args.end());
      rest = jobrunner::expand_config(rest, args[0] == "run" ? *run : *submit);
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
    // An unknown word where a subcommand belongs: name it and the
    // subcommands (CLI11 says only "argument was not expected").
    const bool any_subcommand = !app.get_subcommands().empty();
    if (dynamic_cast<const CLI::ExtrasError*>(&e) != nullptr && !any_subcommand && !args.empty()) {
      std::string names;
      for (const CLI::App* sub : app.get_subcommands({}))
        names += (names.empty() ? "" : ", ") + sub->get_name();
      std::fprintf(stderr, "rodflow: unknown subcommand '%s'; the subcommands are: %s (rodflow --help)\n",
                   jobrunner::printable(args.back()).c_str(), names.c_str());
      return 2;
    }
    // Help and version exit 0; a bad option is a bad parameter: exit 2
    // (README), whatever CLI11's own code for it.
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  if (show_version) {
    std::printf("rodflow %s (git %s, %s, %s)\n", build::version, build::git_hash,
                build::build_type, build::compiler);
    return 0;
  }
  try {
    for (const auto& [cmd, path] : db_commands)
      if (*cmd) jobrunner::check_local_database(*path, allow_network_fs);
    if (*run) return jobrunner::run_simulation(run_opts);
    if (*run_task) return jobrunner::run_task_command(task_opts);
    if (*slurm_submit) return jobrunner::slurm_submit(ssub);
    if (*slurm_status) return jobrunner::slurm_status(sstat);
    if (*ingest) return jobrunner::ingest(ing);
    if (*submit) return jobrunner::submit(submit_opts, *submit);
    if (*worker) return jobrunner::run_worker(worker_opts);
    if (*status) return jobrunner::status(status_opts);
    if (*results) return jobrunner::results(results_opts);
    if (*cancel) return jobrunner::cancel(cancel_opts);
    if (*retry) return jobrunner::retry(retry_opts);
    if (*aggregate) return jobrunner::aggregate(agg_opts);
    if (*plot) return jobrunner::plot(plot_opts);
    if (*report_cmd) return jobrunner::report(report_opts);
    if (*refine_cmd) return jobrunner::refine(refine_opts);
    if (*export_cmd) return jobrunner::export_results(export_opts);
    if (*import_cmd) return jobrunner::import_results(import_opts);
    if (*snap_cmd) return jobrunner::export_snapshot(snap_opts);
    if (*win_cmd) return jobrunner::error_windows(win_opts);
    if (*quantities_cmd) return jobrunner::print_quantities(quantities_format);
    if (*parameters_cmd) return jobrunner::print_parameters(parameters_format);
  } catch (const ParameterError& e) {
    std::fprintf(stderr, "rodflow: invalid parameter: %s\n", e.what());
    return 2;
  } catch (const jobrunner::NetworkFsError& e) {
    std::fprintf(stderr, "rodflow: %s\n", e.what());
    return 2;
  } catch (const NumericalBlowUp& e) {
    std::fprintf(stderr, "rodflow: %s\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rodflow: error: %s\n", e.what());
    return 1;
  }
  // No subcommand: the help, and an error (a script that forgot the
  // subcommand must not pass).
  std::cerr << app.help() << std::endl;
  std::fprintf(stderr, "rodflow: a subcommand is required (above)\n");
  return 2;
}
