#include "campaign/study_refine.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "campaign/fit_settings.hpp"
#include "io/text.hpp"
#include "store.hpp"

namespace rodflow::jobrunner {

RefineOptions study_refine_options(const Study& s, const db::Store* store) {
  const StudyRefine& r = *s.refine;
  RefineOptions o;
  o.quantity = r.quantity;
  o.target_error_quasistatic = r.target_error;
  o.cpu_budget_hours = r.cpu_budget_hours;
  o.max_seeds_per_point = r.max_seeds;
  o.strain_steady_min = r.strain_steady_min;
  o.window = s.fit ? *s.fit : (store ? campaign_fit_window(*store) : FitWindow{});
  return o;
}

std::vector<std::pair<double, double>> study_curves(const std::vector<StudyTask>& tasks) {
  std::set<std::pair<double, double>> by_friction;  // (mu_p, Q)
  for (const auto& t : tasks) by_friction.emplace(t.p.friction, t.p.q);
  std::vector<std::pair<double, double>> out;
  for (const auto& [f, q] : by_friction) out.emplace_back(q, f);
  return out;
}

RefinementTally refinement_tally(const Study& s, const db::Store& store) {
  std::vector<StudyTask> all = study_tasks(s, selected_passes(s, {"all"}));
  for (auto& r : repair_tasks(s, all, store)) all.push_back(r);
  std::set<std::string> study;
  for (const auto& t : all) study.insert(t.hash);
  RefinementTally out;
  std::set<std::int64_t> done;
  for (const auto& t : store.tasks({})) {
    if (study.count(t.hash)) continue;
    ++out.tasks;
    switch (t.state) {
      case db::TaskState::Done:
        ++out.done;
        done.insert(t.id);
        break;
      case db::TaskState::Queued:
        ++out.queued;
        break;
      case db::TaskState::Running:
        ++out.running;
        break;
      default:
        ++out.failed;
        break;
    }
  }
  for (const auto& r : store.results({}))
    if (done.count(r.task_id) && std::isfinite(r.value("cpu_seconds")))
      out.spent_seconds += r.value("cpu_seconds");
  return out;
}

RefineRound study_refine_round(const Study& s, db::Store* store,
                               const std::vector<StudyTask>& tasks, const RefinementTally& tally,
                               bool submit, bool plan) {
  const RefineOptions o = study_refine_options(s, store);
  RefineScope scope;
  scope.plan = plan;
  scope.curves = study_curves(tasks);
  if (store != nullptr) {
    scope.spent_seconds = tally.spent_seconds;
    return refine_round(*store, o, scope, submit);
  }
  RefineRound r;
  r.planned_round = plan;
  r.budget_seconds = o.cpu_budget_hours * 3600.0;
  for (const auto& [q, f] : scope.curves) {
    RefineCurveState c;
    c.q = q;
    c.friction = f;
    r.curves.push_back(c);
  }
  return r;
}

void print_refinement(const Study& s, const RefineOptions& o, const RefineRound& r,
                      const RefinementTally& t, const std::string& next) {
  const StudyRefine& f = *s.refine;
  const auto hours = [](double seconds) { return number_text(seconds / 3600.0, "%.3g"); };
  std::printf(
      "\nrefine: an error of %s_c of at most %s per (Q, mu_p), fits over %s; a CPU budget of %s "
      "CPU-hours for the refinement: %s spent by its %d task(s) (%d done",
      f.quantity.c_str(), number_text(f.target_error).c_str(), fit_window_text(o.window).c_str(),
      number_text(f.cpu_budget_hours).c_str(), hours(r.spent_seconds).c_str(), t.tasks, t.done);
  if (t.queued) std::printf(", %d queued", t.queued);
  if (t.running) std::printf(", %d running", t.running);
  if (t.failed) std::printf(", %d failed or cancelled", t.failed);
  std::printf(")\n");
  for (const auto& line : r.notes) std::printf("  %s\n", line.c_str());
  for (const auto& line : refine_curve_lines(r, o)) std::printf("  %s\n", line.c_str());
  int unfittable = 0;
  for (const auto& c : r.curves) unfittable += c.fittable ? 0 : 1;
  std::printf("refine: %d of %zu curve(s) at the target", r.reached(), r.curves.size());
  if (unfittable) std::printf(" (%d not yet fittable)", unfittable);
  if (r.budget_spent) {
    std::printf("; the budget is spent (%s of %s CPU-hours): no more rounds\n",
                hours(r.spent_seconds).c_str(), number_text(f.cpu_budget_hours).c_str());
    return;
  }
  if (!r.planned_round) {
    std::printf("%s%s\n", next.empty() ? "" : "; ", next.c_str());
    return;
  }
  const std::string left = hours(r.budget_seconds - r.spent_seconds);
  if (r.planned == 0 && r.reached() == static_cast<int>(r.curves.size())) {
    std::printf(
        "; every curve at the target: the refinement is done (%s CPU-hours of the budget "
        "left)\n",
        left.c_str());
  } else if (r.planned == 0 && r.reached() + unfittable < static_cast<int>(r.curves.size())) {
    std::printf(
        "; no seed fits the budget left (%s CPU-hours) or max-seeds (%d): the refinement "
        "ends here\n",
        left.c_str(), f.max_seeds);
  } else {
    std::printf("; the next round: %d new task(s), expected %s CPU-hours of the %s left%s%s\n",
                r.planned, hours(r.planned_seconds).c_str(), left.c_str(), next.empty() ? "" : "; ",
                next.c_str());
  }
}

}  // namespace rodflow::jobrunner
