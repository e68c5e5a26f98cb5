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
