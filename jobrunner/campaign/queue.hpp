// The queue subcommands: submit, status, results, cancel, retry.
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>
#include <vector>

#include "cli/run_options.hpp"

namespace rodflow::db {
class Store;
}

namespace rodflow::jobrunner {

struct SubmitOptions {
  RunOptions run;  // every run option; q / inertial / seed come from the lists
  std::string db;
  // Comma-separated lists, parsed in submit() so that a bad item gets a
  // message naming it.
  std::string q, inertial, log10_inertial, seeds;
  bool warm_start = false;
  double strain_equilibrate_warm = 10.0;  // for the chained tasks of --warm-start
  double strain_max_warm = -1.0;          // the chained tasks' strain_max (< 0: --strain-max)
  bool dry_run = false;  // print the plan and its expected cost; write nothing
};
struct FinishedTask;
// The database's finished tasks as the cost model reads them.
std::vector<FinishedTask> finished_tasks(const db::Store& store);

void add_submit_options(CLI::App& app, SubmitOptions& o);
int submit(const SubmitOptions& o, const CLI::App& app);

struct QueryOptions {
  std::string db;
  std::optional<double> q, inertial;
  std::vector<long long> ids;
  std::string state;
  std::string format = "table";
  bool all = false;
  double watch = 0.0;  // status --watch SECONDS
};
void add_filter_options(CLI::App& app, QueryOptions& o);

// What is left of a campaign by the cost model (calibrated on its finished
// tasks): the queued and running tasks (a running one counts for 1 -
// progress of its cost), their CPU seconds, and how many run now.
struct CampaignEta {
  int tasks = 0, running = 0;
  double cpu_seconds = 0.0;  // one core
  std::size_t calibration_tasks = 0;
};
CampaignEta campaign_eta(const db::Store& store);
// "remaining: 3 task(s), about 0.2 CPU-hours (cost model, ...); ETA 6m at 2
// running task(s)" (the ETA: remaining CPU / running tasks); "" when no task
// is left. As `status` prints it.
std::string eta_text(const CampaignEta& eta);

int status(const QueryOptions& o);
int results(const QueryOptions& o);
int cancel(const QueryOptions& o);
int retry(const QueryOptions& o);

}  // namespace rodflow::jobrunner
