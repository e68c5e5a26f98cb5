#include "campaign/study.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>

#include "campaign/cost_model.hpp"
#include "campaign/eta.hpp"
#include "campaign/exchange.hpp"
#include "campaign/study_refine.hpp"
#include "campaign/vocabulary.hpp"
#include "io/params_codec.hpp"
#include "io/text.hpp"
#include "store.hpp"

namespace rodflow::jobrunner {

namespace {

std::string pass_title(const Study& s, std::size_t k) {
  if (k >= s.passes.size()) return "repairs";
  const StudyPass& p = s.passes[k];
  return "pass '" + p.name + "'" + (p.optional ? " (optional)" : "");
}

// What the database holds of each task hash.
struct Holdings {
  std::map<std::string, db::Task> by_hash;
  std::map<std::int64_t, const db::Store::ResultRecord*> result_of;
  std::vector<db::Store::ResultRecord> results;
  std::vector<FinishedTask> finished;
};

Holdings holdings(const db::Store& store) {
  Holdings h;
  for (auto& t : store.tasks({})) h.by_hash.emplace(t.hash, t);
  h.results = store.results({});
  for (const auto& r : h.results) h.result_of.emplace(r.task_id, &r);
  h.finished = finished_tasks(store);
  return h;
}

std::string text_of(const db::Store::ResultRecord& r, const std::string& key) {
  for (const auto& [k, v] : r.text)
    if (k == key) return v;
  return "";
}

std::string bar(double fraction, int width = 30) {
  const int full = static_cast<int>(std::lround(std::clamp(fraction, 0.0, 1.0) * width));
  return "[" + std::string(full, '#') + std::string(width - full, '.') + "]";
}

std::string hours(double seconds) { return number_text(seconds / 3600.0, "%.3g") + " CPU-hours"; }

}  // namespace

std::vector<std::size_t> selected_passes(const Study& s, const std::vector<std::string>& names) {
  std::vector<std::size_t> out;
  const bool all = names.size() == 1 && names[0] == "all";
  if (names.empty() || all) {
    for (std::size_t k = 0; k < s.passes.size(); ++k)
      if (all || !s.passes[k].optional) out.push_back(k);
    return out;
  }
  std::string list;
  for (const auto& p : s.passes) list += (list.empty() ? "" : ", ") + p.name;
  for (const auto& n : names) {
    std::size_t k = 0;
    while (k < s.passes.size() && s.passes[k].name != n) ++k;
    if (k == s.passes.size())
      throw ParameterError("--passes: '" + printable(n) + "' is not a pass of campaign file '" +
                           printable(s.file) + "'; its passes: " + list + " (or all)");
    if (std::find(out.begin(), out.end(), k) == out.end()) out.push_back(k);
  }
  std::sort(out.begin(), out.end());  // file order, whatever the order asked
  return out;
}

std::vector<StudyTask> study_tasks(const Study& s, const std::vector<std::size_t>& passes) {
  std::vector<StudyTask> out;
  std::map<std::string, int> index;
  for (std::size_t k : passes)
    for (const SubmitRequest& block : s.passes[k].blocks) {
      int previous = -1;
      for (const PlannedTask& t : expand_submission(block)) {
        const std::string hash = params_hash(t.p);
        const auto it = index.find(hash);
        int at = 0;
        if (it != index.end()) {
          at = it->second;
        } else {
          at = static_cast<int>(out.size());
          index.emplace(hash, at);
          out.push_back({t.p, t.fresh, t.has_parent, t.has_parent ? previous : -1, hash, k});
        }
        previous = at;
      }
    }
  return out;
}

std::vector<StudyTask> repair_tasks(const Study& s, const std::vector<StudyTask>& tasks,
                                    const db::Store& store) {
  std::vector<StudyTask> out;
  if (!s.repair) return out;
  std::map<std::string, std::int64_t> id_of;
  for (const auto& t : store.tasks({})) id_of.emplace(t.hash, t.id);
  std::map<std::int64_t, std::string> stop_of;
  for (const auto& r : store.results({})) stop_of.emplace(r.task_id, text_of(r, "stop_reason"));
  std::map<std::string, bool> seen;
  for (const auto& t : tasks) seen[t.hash] = true;
  for (const auto& t : tasks) {
    const auto id = id_of.find(t.hash);
    if (id == id_of.end()) continue;
    const auto stop = stop_of.find(id->second);
    if (stop == stop_of.end() || stop->second != s.repair->stop_reason) continue;
    if (!(t.p.strain_max < s.repair->strain_max)) continue;
    RunParams p = t.fresh;
    p.strain_max = s.repair->strain_max;
    validate(p);
    const std::string hash = params_hash(p);
    if (seen[hash]) continue;
    seen[hash] = true;
    out.push_back({p, p, false, -1, hash, s.passes.size()});
  }
  return out;
}

double wall_seconds(const std::vector<double>& cpu, const std::vector<int>& parent, int workers) {
  const std::size_t n = cpu.size();
  if (n == 0) return 0.0;
  workers = std::max(workers, 1);
  const double never = std::numeric_limits<double>::infinity();
  std::vector<double> finish(n, never), free_at(static_cast<std::size_t>(workers), 0.0);
  std::vector<bool> started(n, false);
  std::size_t left = n;
  const auto ready_at = [&](std::size_t k) {
    return parent[k] < 0 ? 0.0 : finish[static_cast<std::size_t>(parent[k])];
  };
  while (left > 0) {
    const auto w = static_cast<std::size_t>(std::min_element(free_at.begin(), free_at.end()) -
                                            free_at.begin());
    const double t = free_at[w];
    std::size_t pick = n;
    double next_event = never;
    for (std::size_t k = 0; k < n; ++k) {
      if (started[k]) continue;
      const double r = ready_at(k);
      if (r <= t) {
        pick = k;
        break;
      }
      next_event = std::min(next_event, r);
    }
    if (pick == n) {
      // Nothing is ready: this worker idles until a running parent ends. A
      // parent outside the list (never finishing) would stall it: start
      // such a task at once instead.
      if (next_event == never) {
        for (std::size_t k = 0; k < n && pick == n; ++k)
          if (!started[k]) pick = k;
      } else {
        free_at[w] = next_event;
        continue;
      }
    }
    started[pick] = true;
    finish[pick] = t + cpu[pick];
    free_at[w] = finish[pick];
    --left;
  }
  double end = 0.0;
  for (double f : finish) end = std::max(end, f);
  return end;
}

void import_study_data(const Study& s, const std::string& db) {
  if (s.data.empty()) return;
  if (!std::filesystem::exists(s.data)) {
    std::printf("data %s: not there yet (campaign run and campaign export write it)\n",
                s.data.c_str());
    return;
  }
  std::printf("data %s: ", s.data.c_str());
  import_results({db, {s.data}});
}

void export_study_data(const Study& s, const std::string& db) {
  if (s.data.empty()) return;
  export_results({db, s.data});
}

int plan_study(const Study& s, const StudyOptions& o) {
  import_study_data(s, o.db);
  const auto passes = selected_passes(s, o.passes);
  std::vector<StudyTask> tasks = study_tasks(s, passes);
  Holdings h;
  std::vector<StudyTask> repairs;
  if (std::filesystem::exists(o.db)) {  // never create the file for a plan
    const db::Store store = open_store(o.db);
    h = holdings(store);
    repairs = repair_tasks(s, tasks, store);
  }
  const CostModel model(h.finished);
  std::printf("campaign '%s' (%s)%s%s\n", s.name.c_str(), s.file.c_str(),
              s.description.empty() ? "" : ": ", s.description.c_str());
  for (auto& r : repairs) tasks.push_back(r);
  std::vector<double> cpu;
  std::vector<int> parent;
  std::map<int, int> index_to_run;  // index in tasks -> index in cpu
  double total = 0.0, total_max = 0.0;
  int done = 0, to_run = 0;
  for (std::size_t k = 0; k <= s.passes.size(); ++k) {
    const bool is_repair = k == s.passes.size();
    if (!is_repair && std::find(passes.begin(), passes.end(), k) == passes.end()) continue;
    int pass_done = 0, pass_run = 0, pass_tasks = 0;
    double pass_cpu = 0.0;
    for (std::size_t j = 0; j < tasks.size(); ++j) {
      const StudyTask& t = tasks[j];
      if (t.pass != k) continue;
      if (pass_tasks == 0) {
        std::printf("\n%s%s%s\n", pass_title(s, k).c_str(),
                    is_repair || s.passes[k].description.empty() ? "" : ": ",
                    is_repair ? "" : s.passes[k].description.c_str());
        print_plan_header();
      }
      ++pass_tasks;
      const auto it = h.by_hash.find(t.hash);
      const auto state = it == h.by_hash.end() ? std::nullopt : std::optional(it->second.state);
      const TaskCost c = print_plan_row(t.p, t.has_parent, state, model);
      if (state == db::TaskState::Done) {
        ++pass_done;
        continue;
      }
      ++pass_run;
      pass_cpu += c.cpu_seconds;
      total_max += c.cpu_seconds_max;
      index_to_run[static_cast<int>(j)] = static_cast<int>(cpu.size());
      cpu.push_back(c.cpu_seconds);
      const auto p = index_to_run.find(t.parent);
      parent.push_back(p == index_to_run.end() ? -1 : p->second);
    }
    if (pass_tasks == 0 && is_repair) continue;
    std::printf("%s: %d task(s), %d done, %d to run (expected %s)\n", pass_title(s, k).c_str(),
                pass_tasks, pass_done, pass_run, hours(pass_cpu).c_str());
    done += pass_done;
    to_run += pass_run;
    total += pass_cpu;
  }
  if (s.repair)
    std::printf(
        "repairs: a result that stopped with %s is run again from a fresh packing with "
        "strain-max %s (%zu called for by the results so far)\n",
        s.repair->stop_reason.c_str(), number_text(s.repair->strain_max).c_str(), repairs.size());
  // What the database holds beyond the selected passes (optional passes,
  // other studies).
  std::map<std::string, bool> planned;
  for (const auto& t : tasks) planned[t.hash] = true;
  int other_done = 0, other = 0;
  for (const auto& [hash, t] : h.by_hash) {
    if (planned.count(hash)) continue;
    ++other;
    other_done += t.state == db::TaskState::Done ? 1 : 0;
  }
  if (other > 0)
    std::printf("the database holds %d other task(s) (%d done), not in the selected passes%s%s\n",
                other, other_done,
                passes.size() < s.passes.size() ? " (--passes all plans the optional ones)" : "",
                s.refine ? " (the refine rounds' seeds among them)" : "");
  std::printf(
      "\n%zu task(s) in the plan: %d done, %d to run: expected %.3g CPU-hours (at most %.3g), "
      "wall time about %s on %d worker(s) (cost model, %zu finished task(s) calibrating it). "
      "Nothing queued.\n",
      tasks.size(), done, to_run, total / 3600.0, total_max / 3600.0,
      format_duration(wall_seconds(cpu, parent, o.workers)).c_str(), o.workers,
      model.calibration_tasks());
  if (s.refine) {
    std::optional<db::Store> store;
    if (std::filesystem::exists(o.db)) store.emplace(open_store(o.db));
    db::Store* at = store ? &*store : nullptr;
    const RefinementTally t = at ? refinement_tally(s, *at) : RefinementTally{};
    print_refinement(s, study_refine_options(s, at), study_refine_round(s, at, tasks, t, false), t,
                     to_run > 0 ? "planned from the tasks done so far; campaign run runs the "
                                  "rounds once the passes' tasks are done"
                                : "campaign run submits and runs it");
  }
  return 0;
}

int submit_study(const Study& s, const StudyOptions& o) {
  const auto passes = selected_passes(s, o.passes);
  // Every block expanded (so validated) before anything is written.
  std::vector<std::vector<PlannedTask>> blocks;
  for (std::size_t k : passes)
    for (const SubmitRequest& b : s.passes[k].blocks) blocks.push_back(expand_submission(b));
  db::Store store = open_store(o.db);
  int added = 0, present = 0;
  for (const auto& b : blocks) {
    const auto [a, p] = queue_tasks(store, b, o.list_tasks);
    added += a;
    present += p;
  }
  for (const auto& r : repair_tasks(s, study_tasks(s, passes), store)) {
    const auto [a, p] = queue_tasks(store, {{r.p, false, r.fresh}}, o.list_tasks);
    if (a > 0)
      std::printf("repair: Q = %g, I = %g, seed %llu again from a fresh packing, strain-max %s\n",
                  r.p.q, r.p.inertial, static_cast<unsigned long long>(r.p.seed),
                  number_text(r.p.strain_max).c_str());
    added += a;
    present += p;
  }
  if (o.summary)
    std::printf("campaign '%s': %d task(s) added, %d already present (same parameters)\n",
                s.name.c_str(), added, present);
  return added;
}

int study_status(const Study& s, const StudyOptions& o) {
  const auto passes = selected_passes(s, o.passes);
  const db::Store store = open_store(o.db);
  std::vector<StudyTask> tasks = study_tasks(s, passes);
  for (auto& r : repair_tasks(s, tasks, store)) tasks.push_back(r);
  const Holdings h = holdings(store);
  const CostModel model(h.finished);
  struct Tally {
    int tasks = 0, done = 0, running = 0, queued = 0, failed = 0, missing = 0;
    double spent = 0.0, left = 0.0;
  };
  std::vector<Tally> per(s.passes.size() + 1);
  Tally all;
  std::vector<double> cpu;
  std::vector<int> parent;
  std::map<int, int> index_to_run;
  for (std::size_t j = 0; j < tasks.size(); ++j) {
    const StudyTask& t = tasks[j];
    Tally& p = per[t.pass];
    ++p.tasks;
    const auto it = h.by_hash.find(t.hash);
    double left = model.estimate(t.p, t.has_parent).cpu_seconds;
    if (it == h.by_hash.end()) {
      ++p.missing;
    } else {
      const db::Task& task = it->second;
      switch (task.state) {
        case db::TaskState::Done: {
          ++p.done;
          const auto r = h.result_of.find(task.id);
          const double c = r == h.result_of.end() ? 0.0 : r->second->value("cpu_seconds");
          p.spent += std::isfinite(c) ? c : 0.0;
          left = -1.0;
          break;
        }
        case db::TaskState::Running:
          ++p.running;
          left *= std::clamp(1.0 - task.progress, 0.0, 1.0);
          break;
        case db::TaskState::Queued:
          ++p.queued;
          break;
        default:
          ++p.failed;
          left = -1.0;  // not run again unless retried
          break;
      }
    }
    if (left >= 0.0) {
      p.left += left;
      index_to_run[static_cast<int>(j)] = static_cast<int>(cpu.size());
      cpu.push_back(left);
      const auto q = index_to_run.find(t.parent);
      parent.push_back(q == index_to_run.end() ? -1 : q->second);
    }
  }
  for (const Tally& p : per) {
    all.tasks += p.tasks;
    all.done += p.done;
    all.running += p.running;
    all.queued += p.queued;
    all.failed += p.failed;
    all.missing += p.missing;
    all.spent += p.spent;
    all.left += p.left;
  }
  const auto line = [](const std::string& title, const Tally& t) {
    std::printf("%-28s %s %4d/%-4d done", title.c_str(),
                bar(t.tasks ? static_cast<double>(t.done) / t.tasks : 1.0).c_str(), t.done,
                t.tasks);
    if (t.running) std::printf(", %d running", t.running);
    if (t.queued) std::printf(", %d queued", t.queued);
    if (t.missing) std::printf(", %d not submitted", t.missing);
    if (t.failed) std::printf(", %d failed or cancelled", t.failed);
    std::printf("\n");
  };
  std::printf("campaign '%s' (%s)\n", s.name.c_str(), s.file.c_str());
  for (std::size_t k = 0; k < per.size(); ++k)
    if (per[k].tasks > 0) line(pass_title(s, k), per[k]);
  line("all", all);
  const double planned = all.spent + all.left;
  std::printf(
      "CPU: %s spent of %s planned %s (spent + %s expected for the %d task(s) left, cost "
      "model)\n",
      hours(all.spent).c_str(), number_text(planned / 3600.0, "%.3g").c_str(),
      bar(planned > 0 ? all.spent / planned : 1.0).c_str(), hours(all.left).c_str(),
      all.running + all.queued + all.missing);
  if (all.running + all.queued + all.missing == 0) {
    std::printf("ETA: nothing left%s\n",
                all.failed ? " (failed or cancelled tasks: rodflow retry, then campaign run)" : "");
  } else if (all.running > 0) {
    std::printf("ETA: %s at the %d running worker(s)\n",
                format_duration(wall_seconds(cpu, parent, all.running)).c_str(), all.running);
  } else {
    std::printf("ETA: no worker is running; %s on %d worker(s) (campaign run --workers %d)\n",
                format_duration(wall_seconds(cpu, parent, o.workers)).c_str(), o.workers,
                o.workers);
  }
  for (const auto& [hash, t] : h.by_hash)
    if (t.state == db::TaskState::Failed)
      for (const auto& st : tasks)
        if (st.hash == hash)
          std::printf("  failed %lld (Q = %g, I = %g, seed %llu): %s\n",
                      static_cast<long long>(t.id), t.q, t.inertial,
                      static_cast<unsigned long long>(t.seed), t.last_error.c_str());
  if (s.refine) {
    db::Store rw = open_store(o.db);
    const RefinementTally t = refinement_tally(s, rw);
    const bool running = t.queued + t.running > 0;
    print_refinement(s, study_refine_options(s, &rw),
                     study_refine_round(s, &rw, tasks, t, false, !running), t,
                     running ? "a round's tasks are queued or running: the next round is planned "
                               "once they are done"
                     : all.done < all.tasks ? "campaign run runs the rounds once the passes' "
                                              "tasks are done"
                                            : "campaign run submits and runs it");
  }
  return 0;
}

}  // namespace rodflow::jobrunner
