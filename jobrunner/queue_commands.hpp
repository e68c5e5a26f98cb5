// The queue subcommands: submit, status, results, cancel, retry.
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>
#include <vector>

#include "run_command.hpp"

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
int status(const QueryOptions& o);
int results(const QueryOptions& o);
int cancel(const QueryOptions& o);
int retry(const QueryOptions& o);

}  // namespace rodflow::jobrunner
