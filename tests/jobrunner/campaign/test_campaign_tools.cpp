// The job runner's campaign tools: the cost model (steps and CPU from the
// parameters and the measured speed), refine's plan and aggregate's seed
// calibration of single-run errors. (The results CSV: io/test_campaign_data.)
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "campaign/cost_model.hpp"
#include "campaign/refine.hpp"
#include "campaign/result_grid.hpp"
#include "campaign/vocabulary.hpp"
#include "io/campaign_data.hpp"
#include "io/params_codec.hpp"
#include "observe/power_law_fit.hpp"
#include "sim/shear_run.hpp"
#include "store.hpp"
#include "support/temp_dir.hpp"

namespace rodflow::jobrunner {
namespace {

RunParams small(double q, double inertial) {
  RunParams p;
  p.q = q;
  p.inertial = inertial;
  p.particles = 60;
  p.strain_equilibrate = 0.02;
  p.strain_average = 0.02;
  p.sample_strain = 0.005;
  return p;
}

// A finished target run at (q, inertial), N = 500: averages from strain
// `steady` over `averaged`, with `error` of the target quantity at the end.
FinishedTask finished_target(double q, double inertial, double steady, double averaged,
                             double error) {
  FinishedTask t;
  t.q = q;
  t.inertial = inertial;
  t.particles = 500;
  t.steps = 1e6;
  t.cpu_seconds = 100;
  t.target = true;
  t.strain_steady = steady;
  t.strain_averaged = averaged;
  t.error_density = error * error * averaged * 500;
  return t;
}

TEST(CostModel, StepsForStrainIsStrainOverShearRateTimesDt) {
  // gamma_dot = I sqrt(p_y) (d = rho = 1), dt = dt_fraction t_c.
  RunParams p = small(1.0, 1e-2);
  const double dt = p.dt_fraction * contact_for(p).collision_time;
  EXPECT_NEAR(CostModel::steps_for_strain(p, 5.0), 5.0 / (1e-2 * std::sqrt(1e-3) * dt), 1e-6);
  // ... and a real run's shear phase takes that many steps.
  ShearRun run(p);
  while (!run.done()) run.advance(100000);
  const auto r = run.result();
  const double predicted = CostModel::steps_for_strain(p, r.strain_total);
  EXPECT_NEAR(static_cast<double>(r.steps - r.preparation_steps), predicted, 2.0);
}

TEST(CostModel, MeasuredSpeedAtTheSameQReplacesTheTable) {
  const RunParams p = small(2.0, 1e-3);
  const CostModel empty;
  const auto builtin = empty.estimate(p, true);
  const double steps = CostModel::steps_for_strain(p, p.strain_equilibrate + p.strain_average);
  EXPECT_NEAR(builtin.steps, steps, 1e-6 * steps);
  EXPECT_NEAR(builtin.cpu_seconds, steps * 60 / builtin_particle_steps_per_second(2.0),
              1e-9 * builtin.cpu_seconds);
  // A finished task at Q = 2 that ran at 1e6 particle-steps per CPU second.
  FinishedTask t;
  t.q = 2.0;
  t.inertial = 1e-2;
  t.particles = 500;
  t.steps = 2e6;
  t.cpu_seconds = 1000.0;
  const CostModel measured({t});
  const auto c = measured.estimate(p, true);
  EXPECT_NEAR(c.cpu_seconds, steps * 60 / 1e6, 1e-9 * c.cpu_seconds);
  EXPECT_NE(c.speed_from.find("measured"), std::string::npos);
  // At another Q: the table, scaled by how much slower this machine was.
  const auto other = measured.estimate(small(3.0, 1e-3), true);
  const double ratio = 1e6 / builtin_particle_steps_per_second(2.0);
  EXPECT_NEAR(other.cpu_seconds,
              CostModel::steps_for_strain(small(3.0, 1e-3), 0.04) * 60 /
                  (builtin_particle_steps_per_second(3.0) * ratio),
              1e-9 * other.cpu_seconds);
  // A cold start adds the preparation.
  EXPECT_GT(measured.estimate(p, false).steps, c.steps);
}

TEST(CostModel, TargetErrorStrainFromTheErrorDensityOfFinishedRuns) {
  RunParams p = small(2.0, 1e-3);
  p.target_error = 0.002;
  p.strain_average = 1.0;
  p.strain_max = 50.0;
  const FinishedTask t = finished_target(2.0, 3e-3, 1.5, 4.0, 0.003);  // 0.003 after strain 4
  const auto c = CostModel({t}).estimate(p, true);
  // error^2 strain N constant (0.018): 0.002 at N = 60 needs 0.018 / (0.002^2 * 60)
  // = 75 strain, capped at strain_max.
  EXPECT_DOUBLE_EQ(c.strain, 50.0);
  p.particles = 2000;  // 2.25 after the steady state at 1.5
  const auto big = CostModel({t}).estimate(p, true);
  EXPECT_NEAR(big.strain, 1.5 + 0.018 / (0.002 * 0.002 * 2000), 1e-9);
  EXPECT_DOUBLE_EQ(big.strain_max, 50.0);
  p.particles = 20000;  // 0.225 < strain_average: at least strain_average
  EXPECT_NEAR(CostModel({t}).estimate(p, true).strain, 1.5 + 1.0, 1e-9);
}

TEST(CostModel, TargetRunsAtLeastAsLongAsTheFinishedOnesTookToFindTheirSteadyState) {
  // Long rods: the finished run's averages began at strain 17, but its steady
  // state was found (and the run stopped) only at strain 58; the error alone
  // would need 2.1 more. A new run of the same point is expected to stop at
  // 58 too, not at 19.
  RunParams p = small(3.0, 1e-2);
  p.particles = 500;
  p.target_error = 0.003;
  p.strain_average = 2.0;
  p.strain_max = 120.0;
  FinishedTask t = finished_target(3.0, 1e-2, 17.0, 41.0, 0.00068);
  t.strain_total = 58.0;
  const auto c = CostModel({t}).estimate(p, false);
  EXPECT_DOUBLE_EQ(c.strain, 58.0);
  EXPECT_NE(c.strain_from.find("their stopping strain"), std::string::npos) << c.strain_from;
  // Capped by the new run's strain_max.
  p.strain_max = 40.0;
  EXPECT_DOUBLE_EQ(CostModel({t}).estimate(p, false).strain, 40.0);
  // A tighter target: the error's strain dominates again (0.0095 / (0.0005^2 500) = 75.8).
  p.strain_max = 120.0;
  p.target_error = 0.0005;
  EXPECT_NEAR(CostModel({t}).estimate(p, false).strain,
              17.0 + t.error_density / (0.0005 * 0.0005 * 500), 1e-9);
  // Rows without a stopping strain (older databases): the error's strain alone.
  t.strain_total = 0.0;
  p.target_error = 0.003;
  EXPECT_NEAR(CostModel({t}).estimate(p, false).strain,
              17.0 + std::max(2.0, t.error_density / (0.003 * 0.003 * 500)), 1e-9);
  // A wait beyond where the finished run's averages began: the averages
  // begin at the wait, and then the error's strain follows.
  p.strain_steady_min = 30.0;
  EXPECT_NEAR(CostModel({t}).estimate(p, false).strain,
              30.0 + std::max(2.0, t.error_density / (0.003 * 0.003 * 500)), 1e-9);
}

// The paper's window: I = 10^-2, 10^-2.5, 10^-3, 10^-3.5, one seed each; the
// low-I points cost 10^0.5 = 3.16x more per step of I, as real runs do.
std::vector<RefinePoint> paper_window(double sigma) {
  std::vector<RefinePoint> p;
  for (int k = 0; k < 4; ++k) {
    const double i = std::pow(10.0, -2.0 - 0.5 * k);
    p.push_back({i, sigma, 1, 100.0 * std::pow(10.0, 0.5 * k)});
  }
  return p;
}

TEST(Refine, PredictedErrorIsTheFitsPropagatedError) {
  const auto pts = paper_window(0.003);
  std::vector<observe::FitPoint> fit;
  for (const auto& p : pts)
    fit.push_back({p.inertial, 0.1 + 0.3 * std::pow(p.inertial, 0.4), p.error});
  EXPECT_NEAR(quasistatic_error(pts, {}, 0.4, 1.0), observe::fit_fixed_alpha(fit, 0.4).c_error,
              1e-12);
  // Four seeds at every point halve it (errors 1 / sqrt(n)).
  EXPECT_NEAR(quasistatic_error(pts, {3, 3, 3, 3}, 0.4, 1.0),
              0.5 * quasistatic_error(pts, {}, 0.4, 1.0), 1e-12);
  EXPECT_NEAR(quasistatic_error(pts, {}, 0.4, 2.0), 2.0 * quasistatic_error(pts, {}, 0.4, 1.0),
              1e-12);
}

TEST(Refine, ReachesTheTargetForLessCpuThanAddingSeedsEverywhere) {
  const auto pts = paper_window(0.004);
  const double target = 0.002;
  const RefinePlan plan = plan_refinement({{pts, 1.0}}, 0.4, target, 0.0, 64);
  EXPECT_GT(plan.error_before[0], target);
  EXPECT_LE(plan.error_after[0], target);
  EXPECT_NEAR(plan.error_after[0], quasistatic_error(pts, plan.new_seeds[0], 0.4, 1.0), 1e-15);
  double cpu = 0.0;
  for (std::size_t k = 0; k < pts.size(); ++k) cpu += plan.new_seeds[0][k] * pts[k].cpu_per_seed;
  EXPECT_NEAR(plan.cpu_seconds, cpu, 1e-9);
  // Uniform: the same number of extra seeds at every point until the target.
  int m = 0;
  while (quasistatic_error(pts, {m, m, m, m}, 0.4, 1.0) > target) ++m;
  double uniform = 0.0;
  for (const auto& p : pts) uniform += m * p.cpu_per_seed;
  EXPECT_LT(plan.cpu_seconds, uniform);
  // The extrapolation leans on the ends of the range: the cheap highest-I point
  // and the lowest-I point get seeds, the inner ones fewer.
  EXPECT_GT(plan.new_seeds[0][0], plan.new_seeds[0][1]);
}

TEST(Refine, StopsAtTheBudgetAndLeavesCurvesAtTheTargetAlone) {
  const auto loose = paper_window(0.004), tight = paper_window(0.0005);
  const RefinePlan plan = plan_refinement({{loose, 1.0}, {tight, 1.0}}, 0.4, 0.002, 450.0, 64);
  EXPECT_LE(plan.cpu_seconds, 450.0);
  for (int k : plan.new_seeds[1]) EXPECT_EQ(k, 0);  // already at the target
  EXPECT_GT(plan.error_after[0], 0.002);            // the budget ran out first
  EXPECT_LT(plan.error_after[0], plan.error_before[0]);
  // At most max_seeds per point.
  const RefinePlan capped = plan_refinement({{loose, 1.0}}, 0.4, 1e-6, 0.0, 3);
  for (int k : capped.new_seeds[0]) EXPECT_LE(k, 2);
}

// A done task at (q, I, mu_p) of mu = 0.3 + 0.5 I^0.4 + shift, error err,
// imported into the store as committed data are.
void import_point(db::Store& store, double q, double inertial, double friction, std::uint64_t seed,
                  double shift, double err) {
  RunParams p = small(q, inertial);
  p.particles = 200;
  p.friction = friction;
  p.seed = seed;
  validate(p);
  const db::TaskSpec spec{q, inertial, seed, to_json(p), params_hash(p), {}};
  db::ResultRow r;
  r.values = {
      {"mu", 0.3 + 0.5 * std::pow(inertial, 0.4) + shift}, {"mu_err", err}, {"cpu_seconds", 10.0}};
  store.import_done(spec, r, "");
}

// Two curves of the same Q, frictionless (errors 0.01) and mu_p = 0.4
// (errors 0.0005), with a third Q that has no data yet.
struct TwoFrictions {
  support::TempDir dir{"rodflow_refine_"};
  db::Store store = open_store(dir / "c.db");
  RefineOptions o;
  RefineScope scope;
  TwoFrictions() {
    const double is[] = {0.01, 0.0316, 0.1};
    const double shifts[] = {1, -1, 1};
    for (int k = 0; k < 3; ++k) {
      import_point(store, 2, is[k], 0.0, 1, 0.5 * shifts[k] * 0.01, 0.01);
      import_point(store, 2, is[k], 0.4, 1, 0.5 * shifts[k] * 0.0005, 0.0005);
    }
    o.target_error_quasistatic = 0.005;
    o.window.i_min = 0.005;
    o.window.i_max = 0.2;
    o.max_seeds_per_point = 4;
    scope.curves = {{2, 0.0}, {2, 0.4}, {3, 0.0}};
  }
};

TEST(RefineRound, FitsEachFrictionOnItsOwnAndItsSeedsKeepIt) {
  TwoFrictions c;
  const RefineRound r = refine_round(c.store, c.o, c.scope, true);
  ASSERT_EQ(r.curves.size(), 3u);
  const RefineCurveState &free = r.curves[0], &rough = r.curves[1], &none = r.curves[2];
  EXPECT_EQ(free.friction, 0.0);
  EXPECT_EQ(rough.friction, 0.4);
  EXPECT_TRUE(free.fittable && rough.fittable);
  EXPECT_FALSE(none.fittable);
  EXPECT_EQ(none.points, 0);
  // Each curve's error from its own points: 20 times apart as their errors.
  EXPECT_GT(free.error_now, c.o.target_error_quasistatic);
  EXPECT_FALSE(free.reached);
  EXPECT_TRUE(rough.reached);
  EXPECT_NEAR(free.error_now / rough.error_now, 20.0, 1e-6);
  EXPECT_TRUE(rough.additions.empty());
  ASSERT_FALSE(free.additions.empty());
  EXPECT_LT(free.error_after, free.error_now);
  EXPECT_EQ(r.reached(), 1);
  // Every planned seed queued: frictionless ones, new seeds, cold starts.
  EXPECT_GT(r.planned, 0);
  EXPECT_EQ(r.added, r.planned);
  int queued = 0;
  for (const auto& t : c.store.tasks({})) {
    if (t.state != db::TaskState::Queued) continue;
    ++queued;
    EXPECT_EQ(params_from_json(t.params_json).friction, 0.0);
    EXPECT_EQ(t.q, 2.0);
    EXPECT_GT(t.seed, 1u);
    EXPECT_FALSE(t.parent_id.has_value());
  }
  EXPECT_EQ(queued, r.added);
  EXPECT_EQ(refine_curve_lines(r, c.o)[1].rfind("Q = 2, mu_p = 0.4: error of mu_c", 0), 0u);
  EXPECT_EQ(refine_curve_lines(r, c.o)[2],
            "Q = 3: 0 point(s) in the I range, a fit needs 3: not yet fittable");
}

TEST(RefineRound, ASpentBudgetPlansNothingAndStillGivesTheErrors) {
  TwoFrictions c;
  c.o.cpu_budget_hours = 1.0;
  c.scope.spent_seconds = 3600.0;  // the refinement's own CPU, not the store's 60 s
  const RefineRound r = refine_round(c.store, c.o, c.scope, true);
  EXPECT_TRUE(r.budget_spent);
  EXPECT_EQ(r.planned, 0);
  EXPECT_EQ(r.added, 0);
  EXPECT_GT(r.curves[0].error_now, c.o.target_error_quasistatic);
  EXPECT_TRUE(r.curves[1].reached);
  EXPECT_EQ(c.store.tasks({}).size(), 6u);
  // Unset, the budget counts every done task's CPU (refine's own budget).
  c.scope.spent_seconds.reset();
  c.o.cpu_budget_hours = 60.0 / 3600.0;
  EXPECT_TRUE(refine_round(c.store, c.o, c.scope, false).budget_spent);
}

TEST(CostModel, DurationsAreReadable) {
  EXPECT_EQ(format_duration(42), "42s");
  EXPECT_EQ(format_duration(600), "10m");
  EXPECT_EQ(format_duration(3 * 3600 + 12 * 60 + 5), "3h12m");
}

// One more seed of a point: its mean and reported error.
void add_seed(SeedStats& s, double value, double error) {
  s.sum += value;
  s.sum2 += value * value;
  s.err2 += error * error;
  ++s.n;
}

// Q = 2: two points of 3 seeds (values 1, 2, 3: sd 1; and 10, 12, 14: sd 2)
// with reported errors 0.5 and 1 (ratio 2 at both), and a single-seed point.
ResultGrid two_calibrating_points() {
  ResultGrid g;
  for (double v : {1.0, 2.0, 3.0}) add_seed(g[2.0][1e-2]["mu"], v, 0.5);
  for (double v : {10.0, 12.0, 14.0}) add_seed(g[2.0][1e-3]["mu"], v, 1.0);
  add_seed(g[2.0][1e-4]["mu"], 5.0, 0.3);
  return g;
}

TEST(SeedCalibration, PooledRatioOfTheSeedsSpreadToTheReportedErrors) {
  ResultGrid g = two_calibrating_points();
  // A second point with half the spread per error: ratio^2 = (2*4 + 2*1) / 4.
  g[2.0][1e-3]["mu"] = {};
  for (double v : {10.0, 11.0, 12.0}) add_seed(g[2.0][1e-3]["mu"], v, 1.0);
  const SeedCalibrations c = seed_calibrations(g);
  const SeedCalibration& m = c.at(2.0).at("mu");
  EXPECT_EQ(m.points, 2);
  EXPECT_EQ(m.dof, 4);
  EXPECT_NEAR(m.ratio, std::sqrt(10.0 / 4.0), 1e-12);
}

TEST(SeedCalibration, ScalesOnlyTheSingleSeedPointsOfItsQ) {
  ResultGrid g = two_calibrating_points();
  add_seed(g[3.0][1e-4]["mu"], 5.0, 0.3);  // another Q: no calibrating points
  apply_seed_calibrations(g, seed_calibrations(g));
  EXPECT_NEAR(g[2.0][1e-4]["mu"].error(), 2.0 * 0.3, 1e-12);
  // The 3-seed points: the larger of the combined reported error and the
  // spread's standard error, as before.
  EXPECT_NEAR(g[2.0][1e-2]["mu"].error(), 1.0 / std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(g[2.0][1e-3]["mu"].error(), 2.0 / std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(g[3.0][1e-4]["mu"].error(), 0.3, 1e-12);
}

TEST(SeedCalibration, NeverMakesAnErrorSmaller) {
  ResultGrid g;
  for (double v : {1.0, 1.1, 1.2}) add_seed(g[1.0][1e-2]["mu"], v, 0.5);
  for (double v : {2.0, 2.1, 2.2}) add_seed(g[1.0][1e-3]["mu"], v, 0.5);
  add_seed(g[1.0][1e-4]["mu"], 5.0, 0.3);
  const SeedCalibrations c = seed_calibrations(g);
  EXPECT_LT(c.at(1.0).at("mu").ratio, 1.0);
  apply_seed_calibrations(g, c);
  EXPECT_NEAR(g[1.0][1e-4]["mu"].error(), 0.3, 1e-12);
}

TEST(SeedCalibration, OnePointOfThreeSeedsIsTooFewToScaleBy) {
  ResultGrid g;
  for (double v : {1.0, 2.0, 3.0}) add_seed(g[2.0][1e-2]["mu"], v, 0.1);  // ratio 10, 2 dof
  add_seed(g[2.0][1e-4]["mu"], 5.0, 0.3);
  add_seed(g[2.0][1e-4]["mu"], 5.5, 0.4);  // two seeds: still below 3
  const SeedCalibrations c = seed_calibrations(g);
  EXPECT_EQ(c.at(2.0).at("mu").dof, 2);
  EXPECT_LT(c.at(2.0).at("mu").dof, kMinCalibrationDof);
  apply_seed_calibrations(g, c);
  EXPECT_NEAR(g[2.0][1e-4]["mu"].error(), 0.5 / 2.0, 1e-12);  // sqrt(0.3^2 + 0.4^2) / 2
}

TEST(SeedCalibration, TwoSeedPointsAreScaledAndPointsWithoutErrorsDoNotCalibrate) {
  ResultGrid g = two_calibrating_points();                                // ratio 2 on 4 dof
  for (double v : {7.0, 8.0, 9.0}) add_seed(g[2.0][3e-2]["mu"], v, 0.0);  // no reported error
  add_seed(g[2.0][3e-4]["mu"], 5.0, 0.3);
  add_seed(g[2.0][3e-4]["mu"], 5.5, 0.4);
  const SeedCalibrations c = seed_calibrations(g);
  EXPECT_EQ(c.at(2.0).at("mu").points, 2);
  EXPECT_NEAR(c.at(2.0).at("mu").ratio, 2.0, 1e-12);
  apply_seed_calibrations(g, c);
  EXPECT_NEAR(g[2.0][3e-4]["mu"].error(), 2.0 * 0.5 / 2.0, 1e-12);
  const auto lines = seed_calibration_lines(g, c);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_NE(lines[0].find("Q = 2: "), std::string::npos) << lines[0];
  EXPECT_NE(lines[0].find("mu x2.00 (4 dof, 2 point(s))"), std::string::npos) << lines[0];
}

TEST(SeedCalibration, TwoSeedsThatDisagreeKeepTheirSpread) {
  // Two seeds 3.5 combined errors apart (as Q = 2 at 10^-3.5 once was): the
  // calibrated error (2 x 0.25) is below their spread's standard error.
  ResultGrid g = two_calibrating_points();  // ratio 2 on 4 dof
  add_seed(g[2.0][3e-4]["mu"], 5.0, 0.3);
  add_seed(g[2.0][3e-4]["mu"], 7.0, 0.4);
  apply_seed_calibrations(g, seed_calibrations(g));
  // sd = sqrt(2), sd / sqrt(2) = 1 > 2 * sqrt(0.3^2 + 0.4^2) / 2 = 0.5.
  EXPECT_NEAR(g[2.0][3e-4]["mu"].error(), 1.0, 1e-12);
  // A single seed has no spread: the calibrated error alone.
  EXPECT_NEAR(g[2.0][1e-4]["mu"].error(), 2.0 * 0.3, 1e-12);
}

// The form systematic of a fit (result_grid.hpp): points that follow
// y = 0.1 + 0.3 I^0.4 exactly have, under alpha 0.3 and 0.5, the values the
// fixed fits at those exponents give; the free fit finds 0.4 again.
TEST(FormSystematic, IsTheLargestShiftUnderTheOtherForms) {
  ResultGrid g;
  std::vector<observe::FitPoint> pts;
  for (double li : {-2.0, -2.5, -3.0, -3.5}) {
    const double i = std::pow(10.0, li), y = 0.1 + 0.3 * std::pow(i, 0.4);
    add_seed(g[1.0][i]["mu"], y, 1e-3);
    pts.push_back({i, y, 1e-3});
  }
  FitWindow w;
  w.i_min = 1e-4;
  w.i_max = 2e-2;
  const std::vector<QuantityFit> fits = fit_curves(g, w);
  const auto f = std::find_if(fits.begin(), fits.end(),
                              [](const QuantityFit& x) { return x.quantity == "mu"; });
  ASSERT_NE(f, fits.end());
  ASSERT_TRUE(f->fixed.has_value());
  EXPECT_NEAR(f->fixed->c, 0.1, 1e-9);
  const double at_03 = std::abs(observe::fit_fixed_alpha(pts, 0.3).c - 0.1);
  const double at_05 = std::abs(observe::fit_fixed_alpha(pts, 0.5).c - 0.1);
  EXPECT_GT(at_03, 1e-3);  // a real shift: the form matters at this I
  EXPECT_NEAR(f->form_systematic, std::max(at_03, at_05), 1e-9);
  EXPECT_EQ(f->form_source, at_03 > at_05 ? "alpha 0.3" : "alpha 0.5");
  // Stored beside the fixed fit only.
  const auto rows = curve_rows(fits, w);
  for (const auto& r : rows)
    if (r.quantity == "mu") EXPECT_EQ(std::isnan(r.form_systematic), r.fit == "free") << r.fit;
}

TEST(FormSystematic, WithoutAFreeFitTheAllowedFixedFormsGiveIt) {
  ResultGrid g;  // three points: no free fit; alpha -+ 0.1 still fit
  for (double li : {-2.0, -2.5, -3.0})
    add_seed(g[2.0][std::pow(10.0, li)]["mu"], 0.1 + li * 0.01, 1e-3);
  FitWindow w;
  w.i_min = 1e-4;
  w.i_max = 2e-2;
  w.alpha = 0.05;  // alpha - 0.1 is not allowed
  const auto fits = fit_curves(g, w);
  const auto f = std::find_if(fits.begin(), fits.end(),
                              [](const QuantityFit& x) { return x.quantity == "mu"; });
  ASSERT_TRUE(f->fixed.has_value());
  EXPECT_FALSE(f->free.has_value());
  EXPECT_EQ(f->form_source, "alpha 0.15");
  EXPECT_TRUE(std::isfinite(f->form_systematic));
}

// The measures of friction (fitted_with_friction) are fitted in a grid of
// mu_p > 0, with alpha as mu's, and not at all in a frictionless one: the
// runs of one (Q, I) with sliding_fraction = 0.2 + 0.5 I^0.4 and
// mobilisation = 0.6 + 0.3 I^0.4 give back 0.2 and 0.6.
TEST(FrictionFits, SlidingFractionAndMobilisationForMuPAboveZeroOnly) {
  std::vector<db::Store::ResultRecord> runs;
  for (const double mu_p : {0.0, 0.5}) {
    for (const double li : {-2.0, -2.5, -3.0, -3.5}) {
      db::Store::ResultRecord r;
      r.task_id = static_cast<std::int64_t>(runs.size()) + 1;
      r.q = 1.0;
      r.inertial = std::pow(10.0, li);
      r.friction = mu_p;
      const double x = std::pow(r.inertial, 0.4);
      r.values = {{"mu", 0.1 + x}, {"mu_err", 1e-3}};
      // A frictionless run's measures of friction are NULL; values here
      // would still be left out of its grid.
      for (const auto& [name, y] : {std::pair{"sliding_fraction", 0.2 + 0.5 * x},
                                    std::pair{"mobilisation", 0.6 + 0.3 * x}}) {
        r.values.emplace_back(name, y);
        r.values.emplace_back(std::string(name) + "_err", 1e-3);
      }
      runs.push_back(r);
    }
  }
  FitWindow w;
  w.i_min = 1e-4;
  w.i_max = 2e-2;
  w.alpha_z = 0.7;  // not theirs
  const auto names = [](const std::vector<QuantityFit>& fits) {
    std::string out;
    for (const auto& f : fits) out += (out.empty() ? "" : " ") + f.quantity;
    return out;
  };
  const std::vector<QuantityFit> plain = fit_curves(result_grid(runs, nullptr, nullptr, 0.0), w);
  EXPECT_EQ(names(plain), "mu n1 n2 phi z");  // n1...z: no points, no fit
  EXPECT_EQ(std::count_if(plain.begin(), plain.end(), [](const auto& f) { return f.fixed; }), 1);
  const std::vector<QuantityFit> fric =
      fit_curves(result_grid(runs, nullptr, nullptr, 0.5), w, 0.5);
  EXPECT_EQ(names(fric), "mu n1 n2 phi z sliding_fraction mobilisation");
  for (const auto& [name, c] :
       {std::pair{"sliding_fraction", 0.2}, std::pair{"mobilisation", 0.6}}) {
    // name copied: clang before 16 cannot capture a structured binding (C++20 can).
    const auto f = std::find_if(fric.begin(), fric.end(),
                                [name = name](const QuantityFit& x) { return x.quantity == name; });
    ASSERT_NE(f, fric.end());
    ASSERT_TRUE(f->fixed.has_value()) << name;
    EXPECT_EQ(f->alpha, w.alpha) << name;
    EXPECT_EQ(f->friction, 0.5) << name;
    EXPECT_NEAR(f->fixed->c, c, 1e-9) << name;
    EXPECT_EQ(f->fixed->points, 4) << name;
  }
}

}  // namespace
}  // namespace rodflow::jobrunner
