#include "cli/campaign_commands.hpp"

#include <cstdio>
#include <filesystem>
#include <memory>

#include "campaign/aggregate.hpp"
#include "campaign/exchange.hpp"
#include "campaign/fit_settings.hpp"
#include "campaign/study.hpp"
#include "campaign/vocabulary.hpp"
#include "cli/campaign_file.hpp"
#include "cli/checks.hpp"
#include "exec/report_writer.hpp"
#include "exec/slurm.hpp"
#include "exec/study_runner.hpp"
#include "io/text.hpp"
#include "store.hpp"

namespace rodflow::jobrunner {

namespace fs = std::filesystem;

namespace {

struct CampaignOptions {
  std::string file;
  std::string db;
  std::string passes;  // comma-separated pass names, or "all"
  int workers = 1;
  std::string workdir;
  double checkpoint_minutes = 10;
  int threads = 1;
  std::string out;
  bool force = false;
  std::vector<std::string> csv;  // import: files beside the campaign's data
  bool slurm = false;
  SlurmSubmitOptions slurm_options;
  double poll_seconds = 30;
  std::string after_task;
  bool stop_on_failure = false;
};

std::vector<std::string> pass_names(const std::string& text) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (!text.empty()) {
    const std::size_t end = text.find(',', start);
    std::string item = text.substr(start, end == std::string::npos ? end : end - start);
    item.erase(0, item.find_first_not_of(" \t"));
    item.erase(item.find_last_not_of(" \t") + 1);
    if (item.empty())
      throw ParameterError("--passes '" + printable(text) +
                           "': an empty name; give pass names separated by commas, or all");
    out.push_back(item);
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return out;
}

StudyOptions study_options(const CampaignOptions& o) {
  StudyOptions s;
  s.db = o.db;
  s.passes = pass_names(o.passes);
  s.workers = o.workers;
  return s;
}

// The workers' folder of a database: beside it, named after it
// (paper.db -> paper-work/).
std::string default_workdir(const std::string& db) {
  const fs::path p(db);
  return (p.parent_path() / (p.stem().string() + "-work")).string();
}

CLI::App* add_sub(CLI::App& family, const char* name, const char* help, CampaignOptions& o,
                  bool creates) {
  CLI::App* app = family.add_subcommand(name, help);
  app->add_option("file", o.file, "the campaign file (TOML; docs/reference/campaign-file.md)")
      ->required()
      ->check(CLI::ExistingFile);
  auto* db = app->add_option("--db", o.db,
                             creates ? "SQLite database file of the campaign (created if missing)"
                                     : "SQLite database file of the campaign");
  db->required();
  if (!creates) db->check(existing_database());
  return app;
}

void add_passes(CLI::App& app, CampaignOptions& o) {
  app.add_option("--passes", o.passes,
                 "the passes to work on, by name, comma separated, or all (default: every pass "
                 "that is not optional)");
}

void add_workers(CLI::App& app, CampaignOptions& o, const char* help) {
  app.add_option("--workers", o.workers, help)->capture_default_str()->check(integer_in(1, 4096));
}

// campaign plan: each pass's tasks and the expected CPU and wall time.
void add_campaign_plan(Commands& commands, CLI::App* family) {
  auto o = std::make_shared<CampaignOptions>();
  CLI::App* app = add_sub(*family, "plan",
                          "each pass's tasks, which are done, and the expected CPU and wall "
                          "time (imports the file's data first; queues nothing)",
                          *o, true);
  add_passes(*app, *o);
  add_workers(*app, *o, "workers of the wall-time estimate");
  commands.add({app,
                [o] { return plan_study(read_campaign_file(o->file), study_options(*o)); },
                &o->db,
                {},
                true});
}

// campaign submit: queue the passes' tasks.
void add_campaign_submit(Commands& commands, CLI::App* family) {
  auto o = std::make_shared<CampaignOptions>();
  CLI::App* app = add_sub(*family, "submit",
                          "queue the passes' tasks and the repairs the results call for "
                          "(same parameters: nothing new)",
                          *o, true);
  add_passes(*app, *o);
  commands.add({app,
                [o] {
                  const Study s = read_campaign_file(o->file);
                  import_study_data(s, o->db);
                  submit_study(s, study_options(*o));
                  return 0;
                },
                &o->db,
                {},
                true});
}

// campaign run's --slurm and the options that need it.
void add_run_slurm_options(CLI::App& app, CampaignOptions& o) {
  auto* slurm = app.add_flag("--slurm", o.slurm,
                             "run the tasks as Slurm array jobs (slurm submit, then ingest "
                             "every --poll-seconds) instead of local workers");
  auto* dir = app.add_option("--slurm-dir", o.slurm_options.dir,
                             "with --slurm: the campaign directory of slurm submit, on a file "
                             "system the compute nodes see")
                  ->check(non_empty());
  slurm->needs(dir);
  dir->needs(slurm);
  for (auto* opt :
       {app.add_option("--partition", o.slurm_options.partition,
                       "with --slurm: sbatch --partition"),
        app.add_option("--time", o.slurm_options.time,
                       "with --slurm: sbatch --time of each element (e.g. 12:00:00)"),
        app.add_option("--max-parallel", o.slurm_options.max_parallel,
                       "with --slurm: at most this many elements at once (0: no limit)")
            ->check(integer_in(0, 1000000)),
        app.add_option("--sbatch-arg", o.slurm_options.sbatch_args,
                       "with --slurm: one more sbatch option, as an #SBATCH line (repeatable)")
            ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
            ->allow_extra_args(false),
        app.add_option("--poll-seconds", o.poll_seconds,
                       "with --slurm: wall time between two ingests")
            ->capture_default_str()
            ->check(real_in(0, 86400, true))})
    opt->needs(slurm);
}

// campaign run: import, submit and run the queue (local workers or Slurm).
void add_campaign_run(Commands& commands, CLI::App* family) {
  auto o = std::make_shared<CampaignOptions>();
  CLI::App* app = add_sub(*family, "run",
                          "import the data, submit, and run the queue with local workers until "
                          "it is empty, exporting the data after each task (resumable)",
                          *o, true);
  add_passes(*app, *o);
  add_workers(*app, *o, "worker processes, one task each at a time");
  app->add_option("--workdir", o->workdir,
                  "the workers' checkpoints, task files and logs (default: DB's name + -work, "
                  "beside it)")
      ->check(non_empty());
  app->add_option("--checkpoint-minutes", o->checkpoint_minutes,
                  "wall time between checkpoints, minutes")
      ->capture_default_str()
      ->check(checkpoint_minutes());
  app->add_option("--threads", o->threads,
                  "cores for each task (with --slurm: its --cpus-per-task)")
      ->capture_default_str()
      ->check(thread_count());
  add_run_slurm_options(*app, *o);
  auto* slurm = app->get_option("--slurm");
  app->add_option("--after-task", o->after_task,
                  "a shell command run after each finished task, once the data are exported "
                  "(environment: RODFLOW_CAMPAIGN, RODFLOW_DB, RODFLOW_WORKDIR, RODFLOW_DATA, "
                  "RODFLOW_DONE, RODFLOW_FAILED); a failure is reported and the run goes on")
      ->check(non_empty())
      ->excludes(slurm);
  app->add_flag("--stop-on-failure", o->stop_on_failure,
                "stop at the first task that fails in this run: the other workers checkpoint "
                "and hand their tasks back, the data are exported, exit code 1")
      ->excludes(slurm);
  commands.add({app,
                [o] {
                  const Study s = read_campaign_file(o->file);
                  StudyRunOptions r;
                  r.study = study_options(*o);
                  r.workdir = o->workdir.empty() ? default_workdir(o->db) : o->workdir;
                  r.checkpoint_minutes = o->checkpoint_minutes;
                  r.threads = o->threads;
                  if (o->slurm) r.slurm = o->slurm_options;
                  r.poll_seconds = o->poll_seconds;
                  r.after_task = o->after_task;
                  r.stop_on_failure = o->stop_on_failure;
                  return run_study(s, r);
                },
                &o->db,
                {},
                true});
}

// campaign status: the study's progress.
void add_campaign_status(Commands& commands, CLI::App* family) {
  auto o = std::make_shared<CampaignOptions>();
  CLI::App* app = add_sub(*family, "status",
                          "the study's progress: tasks done of the plan, CPU spent against "
                          "planned, ETA",
                          *o, false);
  add_passes(*app, *o);
  add_workers(*app, *o, "workers of the ETA when none is running");
  commands.add({app,
                [o] { return study_status(read_campaign_file(o->file), study_options(*o)); },
                &o->db,
                {}});
}

// campaign report: aggregate over the file's fit window, then the page.
void add_campaign_report(Commands& commands, CLI::App* family) {
  auto o = std::make_shared<CampaignOptions>();
  CLI::App* app = add_sub(*family, "report",
                          "aggregate over the file's fit window (stored as the campaign's "
                          "fit-window), then write the report page",
                          *o, false);
  app->add_option("--out", o->out, "HTML file to write (its folder must exist)")
      ->required()
      ->check(non_empty());
  app->add_option("--workdir", o->workdir,
                  "the workers' --workdir, for the orientation distributions and dissipation "
                  "maps (default: that of campaign run, when it exists)")
      ->check(non_empty());
  add_force_flag(*app, o->force);
  commands.add({app,
                [o] {
                  const Study s = read_campaign_file(o->file);
                  check_output("--out", o->out, {o->db}, o->force);
                  import_study_data(s, o->db);
                  FitWindow w;
                  {
                    db::Store store = open_store(o->db);
                    if (s.fit) store_fit_window(store, *s.fit);
                    w = campaign_fit_window(store);
                  }
                  std::printf("fit window: %s%s\n", fit_window_text(w).c_str(),
                              s.fit ? " (the campaign file's)" : " (the campaign's)");
                  aggregate({o->db, w});
                  ReportOptions r;
                  r.db = o->db;
                  r.out = o->out;
                  r.fit = w;
                  r.workdir = o->workdir;
                  r.campaign = study_summary(s);
                  if (r.workdir.empty() && fs::is_directory(default_workdir(o->db)))
                    r.workdir = default_workdir(o->db);
                  return write_report(r);
                },
                &o->db,
                {}});
}

// campaign export: the done tasks' results CSV.
void add_campaign_export(Commands& commands, CLI::App* family) {
  auto o = std::make_shared<CampaignOptions>();
  CLI::App* app = add_sub(*family, "export",
                          "write the done tasks' results CSV (export-results) to the file's "
                          "data, or to --out",
                          *o, false);
  app->add_option("--out", o->out, "CSV file to write instead of the campaign file's data")
      ->check(non_empty());
  add_force_flag(*app, o->force);
  commands.add({app,
                [o] {
                  const Study s = read_campaign_file(o->file);
                  if (o->out.empty() && s.data.empty())
                    throw ParameterError("campaign file '" + printable(o->file) +
                                         "' names no data file: give --out FILE");
                  // The study's own data file is its to rewrite; another needs --force.
                  if (!o->out.empty()) check_output("--out", o->out, {o->db}, o->force);
                  return export_results({o->db, o->out.empty() ? s.data : o->out});
                },
                &o->db,
                {}});
}

// campaign import: the file's data (and more CSV) as done tasks.
void add_campaign_import(Commands& commands, CLI::App* family) {
  auto o = std::make_shared<CampaignOptions>();
  CLI::App* app = add_sub(*family, "import",
                          "load the file's data (and any other results CSV given) into the "
                          "database as done tasks (import-results; twice = once)",
                          *o, true);
  app->add_option("csv", o->csv, "more results CSV files (written by export)")
      ->check(CLI::ExistingFile);
  commands.add({app,
                [o] {
                  const Study s = read_campaign_file(o->file);
                  std::vector<std::string> files = o->csv;
                  if (!s.data.empty() && fs::exists(s.data)) files.insert(files.begin(), s.data);
                  if (files.empty())
                    throw ParameterError(
                        "campaign file '" + printable(o->file) +
                        "': no data file to import (its data key names " +
                        (s.data.empty() ? std::string("none") : "'" + s.data + "', not there yet") +
                        "); give CSV files after FILE");
                  return import_results({o->db, files});
                },
                &o->db,
                {},
                true});
}

// campaign schema: the keys of a campaign file.
void add_campaign_schema(Commands& commands, CLI::App* family) {
  auto format = std::make_shared<std::string>("markdown");
  CLI::App* app = family->add_subcommand(
      "schema", "the keys of a campaign file (docs/reference/campaign-file.md)");
  app->add_option("--format", *format, "markdown")->capture_default_str();
  commands.add({app,
                [format] {
                  if (*format != "markdown")
                    throw ParameterError("--format '" + printable(*format) +
                                         "' is not allowed: markdown");
                  std::printf("%s", campaign_schema_markdown().c_str());
                  return 0;
                },
                nullptr,
                {}});
}

}  // namespace

void add_campaign_commands(Commands& commands) {
  CLI::App* family = commands.app().add_subcommand(
      "campaign",
      "a study in one file: plan, submit, run, status, report, export, import FILE --db DB");
  family->require_subcommand(1);
  add_campaign_plan(commands, family);
  add_campaign_submit(commands, family);
  add_campaign_run(commands, family);
  add_campaign_status(commands, family);
  add_campaign_report(commands, family);
  add_campaign_export(commands, family);
  add_campaign_import(commands, family);
  add_campaign_schema(commands, family);
}

}  // namespace rodflow::jobrunner
