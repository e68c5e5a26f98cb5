// `rodflow refine`: spend a campaign's next CPU where it most reduces the
// error of a quasi-static value (mu_c by default) per CPU second.
//
// After a first pass (a sweep with at least 3 I points per Q), the fixed-alpha
// fit of each Q gives the error of y_c. Where it exceeds the target, the
// points are refined by adding seeds (independent runs: the error of a point
// with n seeds is sigma_1 / sqrt(n)); which point gets the next seed is
// chosen greedily by the reduction of Var(y_c) per CPU second of one more
// seed there (the covariance of the weighted least-squares fit; the Birge
// scale of the fit kept), over every Q still above the target, until each Q
// is at the target or the CPU budget (CPU already spent + planned) is used.
// The new tasks copy the parameters of a done task at the same point with a
// new seed, starting cold. Run the workers, then refine again: the next plan
// uses the new errors (scripts/refine_campaign.sh loops).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "campaign/result_grid.hpp"

namespace rodflow::jobrunner {

struct RefineOptions {
  std::string db;
  // --target-error-quasistatic: the error wanted on y_c, > 0 (not a run's
  // RunParams::target_error, the error of its averages).
  double target_error_quasistatic = 0.0;
  std::string quantity = "mu";    // mu, n1, n2, phi, z
  double cpu_budget_hours = 0.0;  // total CPU of the campaign, spent + planned; 0: no limit
  FitWindow window;               // the fits' I range and exponents (aggregate's defaults)
  int max_seeds_per_point = 16;
  // The new seeds' strain_steady_min (automatic stopping); unset: that of
  // the chain's first task (a new seed is a fresh packing).
  std::optional<double> strain_steady_min;
  bool dry_run = false;
};

int refine(const RefineOptions& o);

// Whether refine can target `name` (a quantity of the vocabulary with a
// quasi-static fit: mu, n1, n2, phi, z), and the list of those.
bool refine_quantity_allowed(const std::string& name);
std::string refine_quantities();

// One round of refine on a store, as data: each curve (Q, mu_p) with its
// error of y_c now, and the seeds the plan adds. `refine` prints one and
// submits it; `campaign plan|run|status` (campaign/study_refine.hpp) print
// and run them as part of a study.
struct RefineAddition {
  double inertial = 0.0;
  int seeds = 0;              // new seeds planned at this I
  double cpu_per_seed = 0.0;  // expected CPU seconds of each
};
struct RefineCurveState {
  double q = 0.0, friction = 0.0;
  int points = 0;            // I points of the quantity in the fit window
  bool fittable = false;     // at least 3
  double error_now = 0.0;    // of y_c (fittable curves)
  double error_after = 0.0;  // predicted, with the additions
  bool reached = false;      // error_now <= the target
  std::vector<RefineAddition> additions;
};
struct RefineRound {
  std::vector<std::string> notes;  // seed calibrations, points where no seed can be added
  std::vector<RefineCurveState> curves;
  double spent_seconds = 0.0;   // CPU counted against the budget
  double budget_seconds = 0.0;  // the budget (0: no limit)
  bool budget_spent = false;    // budget given and spent: nothing planned
  bool planned_round = true;    // false: the errors only (RefineScope::plan)
  int planned = 0;              // new tasks of the plan
  double planned_seconds = 0.0;
  int added = 0;        // of them submitted (submit only; the rest had their hash)
  int reached() const;  // curves at the target
};
// Which curves a round looks at and what its budget counts.
struct RefineScope {
  // (Q, mu_p) of the curves, in this order; empty: every curve of the store
  // (per mu_p ascending, then Q), and ParameterError when no result lies in
  // the fit window.
  std::vector<std::pair<double, double>> curves;
  // CPU seconds already counted against cpu_budget_hours; unset: every done
  // task's (refine's budget is that of the whole campaign).
  std::optional<double> spent_seconds;
  // false: the curves' errors only, no plan (while a round's tasks run).
  bool plan = true;
};
// Plans a round from the store's done tasks (o checked first; o.db and
// o.dry_run unused) and, with submit, queues its new seeds. Nothing is
// planned when the budget is spent.
RefineRound refine_round(db::Store& store, const RefineOptions& o, const RefineScope& scope,
                         bool submit);
// The round's line per curve, as `refine` prints them: "Q = 1: error of
// mu_c 0.004 now (target 0.01): reached", ", 0.009 predicted after: I =
// 0.01 +2 seed(s) (5m each)", "... a fit needs 3"; "Q = 1, mu_p = 0.4: ..."
// for a curve with friction.
std::vector<std::string> refine_curve_lines(const RefineRound& r, const RefineOptions& o);

// One I point of one Q, as the planner sees it.
struct RefinePoint {
  double inertial = 0.0;
  double error = 0.0;         // combined error of the point now
  int seeds = 1;              // seeds in it now
  double cpu_per_seed = 0.0;  // expected CPU seconds of one more seed (> 0)
};

// The planner's answer for one Q (or several, refined together).
struct RefineCurve {
  std::vector<RefinePoint> points;
  double error_scale = 1.0;  // the fit's Birge ratio, kept for the prediction
};
struct RefinePlan {
  std::vector<std::vector<int>> new_seeds;        // per curve, per point
  std::vector<double> error_before, error_after;  // predicted error of y_c per curve
  double cpu_seconds = 0.0;                       // of the new seeds
};

// Error of y_c of the weighted least-squares fit y = y_c + a I^alpha with the
// given point errors (times error_scale).
double quasistatic_error(const std::vector<RefinePoint>& points, const std::vector<int>& extra,
                         double alpha, double error_scale);

// Greedy: adds one seed at a time where Var(y_c) falls most per CPU second,
// among curves above the target, within cpu_budget (<= 0: no limit) and
// max_seeds per point.
RefinePlan plan_refinement(const std::vector<RefineCurve>& curves, double alpha, double target,
                           double cpu_budget, int max_seeds);

}  // namespace rodflow::jobrunner
