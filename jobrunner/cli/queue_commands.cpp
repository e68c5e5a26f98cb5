#include "cli/queue_commands.hpp"

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "campaign/queue.hpp"
#include "cli/checks.hpp"
#include "cli/run_options.hpp"
#include "io/text.hpp"

namespace rodflow::jobrunner {

namespace {

struct SubmitOptions {
  RunOptions run;  // every run option; q / inertial / seed come from the lists
  std::string db;
  // Comma-separated lists, parsed in submit_command() so that a bad item
  // gets a message naming it.
  std::string q, inertial, log10_inertial, seeds, friction;
  bool warm_start = false;
  double strain_equilibrate_warm = 10.0;  // for the chained tasks of --warm-start
  double strain_max_warm = -1.0;          // the chained tasks' strain_max (< 0: --strain-max)
  double strain_steady_min_warm = 0.0;    // the chained tasks' strain_steady_min
  bool dry_run = false;                   // print the plan and its expected cost; write nothing
};

[[noreturn]] void usage(const std::string& msg) { throw ParameterError(msg); }

// "1,1.05, 2" -> {1, 1.05, 2}; names the option and the bad item.
std::vector<double> parse_list(const std::string& option, const std::string& text) {
  std::vector<double> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t end = text.find(',', start);
    std::string item = text.substr(start, end == std::string::npos ? end : end - start);
    item.erase(0, item.find_first_not_of(" \t"));
    item.erase(item.find_last_not_of(" \t") + 1);
    if (item.empty()) {
      usage(option + " '" + text + "': empty list or empty item; give comma-separated numbers");
    }
    char* stop = nullptr;
    const double v = std::strtod(item.c_str(), &stop);
    if (*stop != '\0') usage(option + ": '" + item + "' is not a number");
    out.push_back(v);
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return out;
}

int submit_command(const SubmitOptions& o, const CLI::App& app) {
  // Validate everything before writing anything.
  SubmitRequest r;
  r.q = app.count("--q") ? parse_list("--q", o.q) : std::vector<double>{o.run.params.q};
  std::vector<double>& is = r.inertial;
  if (app.count("--inertial")) is = parse_list("--inertial", o.inertial);
  if (app.count("--log10-inertial"))
    for (double l : parse_list("--log10-inertial", o.log10_inertial))
      is.push_back(std::pow(10.0, l));
  if (is.empty()) is.push_back(o.run.params.inertial);
  if (app.count("--seeds")) {
    for (double s : parse_list("--seeds", o.seeds)) {
      if (s < 0 || s != std::floor(s) || s > 9e15)
        usage("--seeds: " + number_text(s) + " is not allowed: seeds are integers >= 0");
      r.seeds.push_back(static_cast<std::uint64_t>(s));
    }
  } else {
    r.seeds.push_back(o.run.params.seed);
  }
  if (app.count("--friction")) r.friction = parse_list("--friction", o.friction);
  r.db = o.db;
  r.base = finalize(o.run, false);  // each task is validated by submit()
  r.warm_start = o.warm_start;
  r.strain_equilibrate_warm = o.strain_equilibrate_warm;
  r.strain_max_warm = o.strain_max_warm;
  r.strain_steady_min_warm = o.strain_steady_min_warm;
  r.dry_run = o.dry_run;
  return submit(r);
}

// --db, --q, --inertial of the commands that select tasks.
void add_filter_options(CLI::App& app, QueryOptions& o) {
  app.add_option("--db", o.db, "SQLite database file")->required()->check(existing_database());
  app.add_option("--q", o.q, "only this aspect ratio");
  app.add_option("--inertial", o.inertial, "only this inertial number");
}

// The task selection of cancel and retry, after the filter options.
void add_selection_options(CLI::App& app, QueryOptions& o) {
  app.add_option("ids", o.ids, "task ids");
  app.add_option("--state", o.state, "only tasks in this state");
  app.add_flag("--all", o.all, "every task");
}

}  // namespace

void add_submit_command(Commands& commands) {
  auto o = std::make_shared<SubmitOptions>();
  CLI::App* app =
      commands.app().add_subcommand("submit", "add (Q, I, seed) tasks or sweeps to the queue");
  add_run_options(*app, o->run, false);
  app->add_option("--db", o->db, "SQLite database file (created if missing)")->required();
  // The lists of task keys, and the chain's options: config keys too.
  app->option_defaults()->group(kRunGroup);
  app->add_option("--q", o->q, "aspect ratios, comma separated");
  auto* in = app->add_option("--inertial", o->inertial, "inertial numbers, comma separated");
  auto* li = app->add_option("--log10-inertial", o->log10_inertial,
                             "log10 of the inertial numbers, comma separated");
  in->excludes(li);
  app->add_option("--seeds,--seed", o->seeds, "random seeds, comma separated (--seed: one)");
  app->add_option("--friction", o->friction,
                  "interparticle friction coefficients mu_p, comma separated (swept like --q; "
                  "default 0: frictionless)");
  app->add_flag("--warm-start", o->warm_start,
                "chain each (Q, seed)'s rates from the highest I down: each task starts from the "
                "final state of the previous one");
  app->add_option("--strain-equilibrate-warm", o->strain_equilibrate_warm,
                  "with --warm-start: shear strain before averaging for the chained tasks")
      ->capture_default_str()
      ->check(range_of("strain_equilibrate"));
  app->add_option("--strain-max-warm", o->strain_max_warm,
                  "with --warm-start and --target-error: the chained tasks' --strain-max (they "
                  "start from a steady state; default: --strain-max)")
      ->check(range_of("strain_max"));
  app->add_option("--strain-steady-min-warm", o->strain_steady_min_warm,
                  "with --warm-start and --target-error: the chained tasks' averages never "
                  "begin before this strain after the step in I (the response to the step, "
                  "docs/step-response.md)")
      ->capture_default_str()
      ->check(range_of("strain_steady_min"));
  app->option_defaults()->group("Options");
  app->add_flag("--dry-run", o->dry_run,
                "print the tasks and their expected CPU time (cost model calibrated on the "
                "database's finished tasks); write nothing");
  commands.add({app, [o, app] { return submit_command(*o, *app); }, &o->db,
                [app](const std::vector<std::string>& args) { return expand_config(args, *app); },
                true});
}

void add_status_command(Commands& commands) {
  auto o = std::make_shared<QueryOptions>();
  CLI::App* app = commands.app().add_subcommand("status", "task counts, running tasks, failures");
  add_filter_options(*app, *o);
  app->add_option("--watch", o->watch, "refresh every SECONDS")->check(real_in(0, 86400));
  commands.add({app, [o] { return status(*o); }, &o->db, {}});
}

void add_results_command(Commands& commands) {
  auto o = std::make_shared<QueryOptions>();
  CLI::App* app = commands.app().add_subcommand("results", "steady-state averages with errors");
  add_filter_options(*app, *o);
  app->add_option("--format", o->format, "table, csv or json")->capture_default_str();
  commands.add({app, [o] { return results(*o); }, &o->db, {}});
}

void add_cancel_command(Commands& commands) {
  auto o = std::make_shared<QueryOptions>();
  CLI::App* app = commands.app().add_subcommand("cancel", "cancel queued or running tasks");
  add_filter_options(*app, *o);
  add_selection_options(*app, *o);
  commands.add({app, [o] { return cancel(*o); }, &o->db, {}});
}

void add_retry_command(Commands& commands) {
  auto o = std::make_shared<QueryOptions>();
  CLI::App* app = commands.app().add_subcommand("retry", "queue failed or cancelled tasks again");
  add_filter_options(*app, *o);
  add_selection_options(*app, *o);
  commands.add({app, [o] { return retry(*o); }, &o->db, {}});
}

}  // namespace rodflow::jobrunner
