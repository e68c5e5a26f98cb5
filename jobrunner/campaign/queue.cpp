#include "campaign/queue.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <thread>

#include "campaign/cost_model.hpp"
#include "campaign/eta.hpp"
#include "campaign/vocabulary.hpp"
#include "io/campaign_data.hpp"
#include "io/json_writer.hpp"
#include "io/params_codec.hpp"
#include "io/text.hpp"
#include "observe/quantities.hpp"
#include "store.hpp"

namespace rodflow::jobrunner {

namespace {

[[noreturn]] void usage(const std::string& msg) { throw ParameterError(msg); }

db::Filter filter_of(const QueryOptions& o) {
  db::Filter f;
  f.q = o.q;
  f.inertial = o.inertial;
  for (auto id : o.ids) f.ids.push_back(id);
  if (!o.state.empty()) {
    auto s = db::parse_task_state(o.state);
    if (!s) usage("--state " + o.state + ": allowed queued, running, done, failed, cancelled");
    f.state = *s;
  }
  return f;
}

}  // namespace

void print_plan_header() {
  std::printf("%-6s %-9s %-5s %-6s %-9s %-12s %-10s %-10s %s\n", "Q", "I", "seed", "N", "strain",
              "steps", "CPU", "CPU max", "speed from");
}

TaskCost print_plan_row(const RunParams& p, bool warm, std::optional<db::TaskState> state,
                        const CostModel& model) {
  // A frictional task says its mu_p at the end of its row.
  const std::string mu_p = p.friction > 0 ? "; mu_p = " + number_text(p.friction) : "";
  if (state == db::TaskState::Done) {
    std::printf("%-6g %-9.3g %-5llu %-6zu (already in the database)%s\n", p.q, p.inertial,
                static_cast<unsigned long long>(p.seed), p.particles, mu_p.c_str());
    return {};
  }
  TaskCost c = model.estimate(p, warm);  // not const: returned, moved
  const std::string where =
      (state ? " [" + std::string(db::state_name(*state)) + " in the database]" : "") + mu_p;
  std::printf("%-6g %-9.3g %-5llu %-6zu %-9.3g %-12.4g %-10s %-10s %s; %s\n", p.q, p.inertial,
              static_cast<unsigned long long>(p.seed), p.particles, c.strain, c.steps,
              format_duration(c.cpu_seconds).c_str(), format_duration(c.cpu_seconds_max).c_str(),
              c.speed_from.c_str(), (c.strain_from + where).c_str());
  return c;
}

namespace {

// The plan of a submission: one line per task with its expected cost.
void print_plan(const std::vector<PlannedTask>& plan,
                const std::map<std::string, db::TaskState>& present, const CostModel& model) {
  print_plan_header();
  double total = 0.0, total_max = 0.0;
  int counted = 0, skipped = 0;
  for (const auto& t : plan) {
    const auto it = present.find(params_hash(t.p));
    const auto state = it == present.end() ? std::nullopt : std::optional(it->second);
    const TaskCost c = print_plan_row(t.p, t.has_parent, state, model);
    if (state == db::TaskState::Done) {
      ++skipped;
      continue;
    }
    total += c.cpu_seconds;
    total_max += c.cpu_seconds_max;
    ++counted;
  }
  std::printf(
      "%d task(s) to run: expected %.3g CPU-hours (at most %.3g), one core each; %d already "
      "done. Nothing written (--dry-run).\n",
      counted, total / 3600.0, total_max / 3600.0, skipped);
}

}  // namespace

std::vector<PlannedTask> expand_submission(const SubmitRequest& o) {
  const std::vector<double>& qs = o.q;
  const std::vector<std::uint64_t>& seeds = o.seeds;
  std::vector<double> is = o.inertial;
  // Highest I first, so that warm-start chains run down in I.
  std::sort(is.begin(), is.end(), std::greater<>());
  const RunParams& base = o.base;
  if (!(o.strain_equilibrate_warm >= 0.0))
    usage("--strain-equilibrate-warm = " + number_text(o.strain_equilibrate_warm) +
          ": must be >= 0");
  if (!(o.strain_steady_min_warm >= 0.0 && std::isfinite(o.strain_steady_min_warm)))
    usage("--strain-steady-min-warm = " + number_text(o.strain_steady_min_warm) +
          ": must be a finite number >= 0");
  if (o.strain_steady_min_warm > 0.0 && !o.warm_start)
    usage("--strain-steady-min-warm = " + number_text(o.strain_steady_min_warm) +
          " needs --warm-start (it applies to the chained tasks)");
  const bool max_warm = o.strain_max_warm >= 0.0;
  if (max_warm && !o.warm_start)
    usage("--strain-max-warm = " + number_text(o.strain_max_warm) +
          " needs --warm-start (it applies to the chained tasks)");
  if (max_warm && o.strain_max_warm < base.strain_average)
    usage("--strain-max-warm = " + number_text(o.strain_max_warm) +
          ": must be >= --strain-average (" + number_text(base.strain_average) + ")");
  const std::vector<double> frictions =
      o.friction.empty() ? std::vector<double>{base.friction} : o.friction;
  std::vector<PlannedTask> plan;
  for (double q : qs)
    for (double mu_p : frictions)
      for (auto seed : seeds)
        for (std::size_t k = 0; k < is.size(); ++k) {
          RunParams p = base;
          p.q = q;
          p.friction = mu_p;
          p.inertial = is[k];
          p.seed = seed;
          const RunParams fresh = p;
          const bool child = o.warm_start && k > 0;
          if (child) p.strain_equilibrate = o.strain_equilibrate_warm;
          if (child && max_warm) p.strain_max = o.strain_max_warm;
          // A chained task starts from its parent's steady state: no fresh
          // packing's transient to wait out, only the response to the step
          // in I (--strain-steady-min-warm, 0 unless given).
          if (child) p.strain_steady_min = o.strain_steady_min_warm;
          validate(p);
          plan.push_back({p, child, fresh});
        }
  return plan;
}

std::pair<int, int> queue_tasks(db::Store& store, const std::vector<PlannedTask>& plan,
                                bool print) {
  int added = 0, present = 0;
  std::optional<std::int64_t> parent;
  for (const auto& t : plan) {
    db::TaskSpec spec;
    spec.q = t.p.q;
    spec.inertial = t.p.inertial;
    spec.seed = t.p.seed;
    spec.params_json = to_json(t.p);
    spec.hash = params_hash(t.p);
    if (t.has_parent) spec.parent_id = parent;
    const auto [id, inserted] = store.submit(spec);
    if (print)
      std::printf("%s task %lld: Q = %g, %sI = %g, seed %llu%s\n", inserted ? "added" : "exists",
                  static_cast<long long>(id), spec.q,
                  t.p.friction > 0 ? ("mu_p = " + number_text(t.p.friction) + ", ").c_str() : "",
                  spec.inertial, static_cast<unsigned long long>(spec.seed),
                  spec.parent_id
                      ? (", warm start from task " + std::to_string(*spec.parent_id)).c_str()
                      : "");
    (inserted ? added : present)++;
    parent = id;
  }
  return {added, present};
}

int submit(const SubmitRequest& o) {
  const std::vector<PlannedTask> plan = expand_submission(o);
  if (o.dry_run) {
    std::map<std::string, db::TaskState> present;
    std::vector<FinishedTask> finished;
    if (std::filesystem::exists(o.db)) {  // never create the file for a dry run
      db::Store store = open_store(o.db);
      for (const auto& t : store.tasks({})) present.emplace(t.hash, t.state);
      finished = finished_tasks(store);
    }
    print_plan(plan, present, CostModel(finished));
    return 0;
  }
  db::Store store = open_store(o.db);
  const auto [added, present] = queue_tasks(store, plan, true);
  std::printf("%d task(s) added, %d already present (same parameters)\n", added, present);
  return 0;
}

int status(const QueryOptions& o) {
  db::Store store = open_store(o.db);
  do {
    if (o.watch > 0) std::printf("\033[H\033[2J");
    const auto counts = store.counts();
    std::printf("tasks:");
    for (const char* s : {"queued", "running", "done", "failed", "cancelled"})
      std::printf("  %s %d", s, counts.count(s) ? counts.at(s) : 0);
    std::printf("\n");
    if (const std::string eta = eta_text(campaign_eta(store)); !eta.empty())
      std::printf("%s\n", eta.c_str());
    db::Filter running = filter_of(o);
    running.state = db::TaskState::Running;
    const auto now = db::unix_now();
    for (const auto& t : store.tasks(running)) {
      std::printf("  running %lld (Q = %g, I = %g, seed %llu) on %s, heartbeat %.0f s ago: %s\n",
                  static_cast<long long>(t.id), t.q, t.inertial,
                  static_cast<unsigned long long>(t.seed), t.lease_owner.c_str(), now - t.heartbeat,
                  t.progress_text.c_str());
    }
    db::Filter failed = filter_of(o);
    failed.state = db::TaskState::Failed;
    for (const auto& t : store.tasks(failed)) {
      std::printf("  failed %lld (Q = %g, I = %g, seed %llu) after %d attempt(s): %s\n",
                  static_cast<long long>(t.id), t.q, t.inertial,
                  static_cast<unsigned long long>(t.seed), t.attempts, t.last_error.c_str());
    }
    std::fflush(stdout);
    if (o.watch > 0) std::this_thread::sleep_for(std::chrono::duration<double>(o.watch));
  } while (o.watch > 0);
  return 0;
}

int results(const QueryOptions& o) {
  db::Store store = open_store(o.db);
  const auto rows = store.results(filter_of(o));
  // Every result quantity of the vocabulary, in the order of the file's
  // columns (older columns first: new quantities are appended).
  std::vector<std::string> cols, names;
  for (const auto& c : store.result_value_columns())
    for (const auto& q : observe::kQuantities)
      if (q.column == c) {
        cols.push_back(c);
        names.emplace_back(q.name);
      }
  // The quantities whose error had not converged in a run (schema 6; ""
  // for older results: not known).
  const auto unconverged = [](const db::Store::ResultRecord& r) {
    for (const auto& [k, v] : r.text)
      if (k == "errors_not_converged") return v;
    return std::string();
  };
  const auto flagged = [&](const db::Store::ResultRecord& r, const std::string& name) {
    return error_not_converged(unconverged(r), name);
  };
  if (o.format == "csv") {
    std::printf("task_id,q,inertial,seed");
    for (const auto& c : cols) std::printf(",%s,%s_err", c.c_str(), c.c_str());
    std::printf(",strain_averaged,steps,wall_seconds,errors_not_converged,friction\n");
    for (const auto& r : rows) {
      std::printf("%lld,%s,%s,%llu", static_cast<long long>(r.task_id),
                  number_text(r.q, "%.17g").c_str(), number_text(r.inertial, "%.17g").c_str(),
                  static_cast<unsigned long long>(r.seed));
      for (const auto& c : cols)
        std::printf(",%s,%s", number_text(r.value(c), "%.17g").c_str(),
                    number_text(r.value(c + "_err"), "%.17g").c_str());
      std::printf(",%s,%s,%s,%s,%s\n", number_text(r.value("strain_averaged"), "%.17g").c_str(),
                  number_text(r.value("steps"), "%.17g").c_str(),
                  number_text(r.value("wall_seconds"), "%.17g").c_str(),
                  csv_field(unconverged(r)).c_str(), number_text(r.friction, "%.17g").c_str());
    }
  } else if (o.format == "json") {
    std::printf("[");
    for (std::size_t k = 0; k < rows.size(); ++k) {
      const auto& r = rows[k];
      JsonObject j;
      j.integer("task_id", r.task_id).number("q", r.q).number("inertial", r.inertial);
      j.integer("seed", static_cast<long long>(r.seed)).number("friction", r.friction);
      for (const auto& [name, v] : r.values) j.number(name, v);
      for (const auto& [name, v] : r.text)
        if (name != "extra_json") j.string(name, v);
      std::printf("%s%s", k ? ",\n" : "\n", j.str().c_str());
    }
    std::printf("\n]\n");
  } else if (o.format == "table") {
    const bool frictional =
        std::any_of(rows.begin(), rows.end(), [](const auto& r) { return r.friction > 0; });
    std::printf("%-5s %-6s %s%-9s %-5s", "task", "Q", frictional ? "mu_p   " : "", "I", "seed");
    for (const auto& c : cols) std::printf(" %-21s", c.c_str());
    std::printf("\n");
    int marks = 0;
    for (const auto& r : rows) {
      std::printf("%-5lld %-6g ", static_cast<long long>(r.task_id), r.q);
      if (frictional) std::printf("%-6g ", r.friction);
      std::printf("%-9.3g %-5llu", r.inertial, static_cast<unsigned long long>(r.seed));
      for (std::size_t k = 0; k < cols.size(); ++k) {
        const std::string& c = cols[k];
        const double v = r.value(c);
        const bool mark = !std::isnan(v) && flagged(r, names[k]);
        marks += mark ? 1 : 0;
        const std::string cell = std::isnan(v) ? "-"
                                               : number_text(v, "%.4g") + " +- " +
                                                     number_text(r.value(c + "_err"), "%.2g") +
                                                     (mark ? " *" : "");
        std::printf(" %-21s", cell.c_str());
      }
      std::printf("\n");
    }
    if (marks > 0)
      std::printf(
          "* error not converged (the run was too short for its correlation time: "
          "average longer)\n");
  } else {
    usage("--format " + o.format + ": allowed table, csv, json");
  }
  return 0;
}

namespace {
void require_selection(const QueryOptions& o) {
  if (!o.all && o.ids.empty() && !o.q && !o.inertial && o.state.empty())
    usage("select tasks: give task ids, --q, --inertial, --state, or --all");
}
}  // namespace

int cancel(const QueryOptions& o) {
  require_selection(o);
  db::Store store = open_store(o.db);
  std::printf("%d task(s) cancelled\n", store.cancel(filter_of(o)));
  return 0;
}

int retry(const QueryOptions& o) {
  require_selection(o);
  db::Store store = open_store(o.db);
  std::printf("%d task(s) queued again\n", store.retry(filter_of(o)));
  return 0;
}

}  // namespace rodflow::jobrunner
