#include "campaign/refine.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <set>

#include "campaign/cost_model.hpp"
#include "campaign/eta.hpp"
#include "campaign/fit_settings.hpp"
#include "campaign/result_grid.hpp"
#include "campaign/vocabulary.hpp"
#include "io/params_codec.hpp"
#include "observe/power_law_fit.hpp"
#include "observe/quantities.hpp"
#include "sim/run_parameters.hpp"
#include "store.hpp"

namespace rodflow::jobrunner {

double quasistatic_error(const std::vector<RefinePoint>& points, const std::vector<int>& extra,
                         double alpha, double error_scale) {
  double s = 0, sx = 0, sxx = 0;
  for (std::size_t k = 0; k < points.size(); ++k) {
    const auto& p = points[k];
    const int extra_k = extra.empty() ? 0 : extra[k];
    // sigma_1^2 / (n + extra) with sigma_1^2 = error^2 n.
    const double var = p.error * p.error * p.seeds / (p.seeds + extra_k);
    const double w = 1.0 / var, x = std::pow(p.inertial, alpha);
    s += w;
    sx += w * x;
    sxx += w * x * x;
  }
  const double det = s * sxx - sx * sx;
  if (!(det > 0)) return std::numeric_limits<double>::infinity();
  return error_scale * std::sqrt(sxx / det);
}

RefinePlan plan_refinement(const std::vector<RefineCurve>& curves, double alpha, double target,
                           double cpu_budget, int max_seeds) {
  RefinePlan plan;
  for (const auto& c : curves) {
    plan.new_seeds.emplace_back(c.points.size(), 0);
    const double e = quasistatic_error(c.points, {}, alpha, c.error_scale);
    plan.error_before.push_back(e);
    plan.error_after.push_back(e);
  }
  while (true) {
    double best_gain = 0.0;
    std::size_t best_c = 0, best_p = 0;
    for (std::size_t c = 0; c < curves.size(); ++c) {
      if (plan.error_after[c] <= target) continue;
      const double v0 = plan.error_after[c] * plan.error_after[c];
      for (std::size_t p = 0; p < curves[c].points.size(); ++p) {
        const auto& pt = curves[c].points[p];
        if (pt.seeds + plan.new_seeds[c][p] >= max_seeds) continue;
        if (cpu_budget > 0 && plan.cpu_seconds + pt.cpu_per_seed > cpu_budget) continue;
        auto trial = plan.new_seeds[c];
        ++trial[p];
        const double e = quasistatic_error(curves[c].points, trial, alpha, curves[c].error_scale);
        const double gain = (v0 - e * e) / pt.cpu_per_seed;
        if (gain > best_gain) {
          best_gain = gain;
          best_c = c;
          best_p = p;
        }
      }
    }
    if (best_gain <= 0.0) break;
    ++plan.new_seeds[best_c][best_p];
    plan.cpu_seconds += curves[best_c].points[best_p].cpu_per_seed;
    plan.error_after[best_c] = quasistatic_error(curves[best_c].points, plan.new_seeds[best_c],
                                                 alpha, curves[best_c].error_scale);
  }
  return plan;
}

namespace {

// A quantity of the vocabulary with a quasi-static fit.
bool fitted(const std::string& name) {
  const observe::QuantityInfo* q = observe::find_quantity(name);
  return q != nullptr && observe::is_fitted(*q) && q->column == q->name;
}

bool in_range(double i, const RefineOptions& o) { return in_fit_window(o.window, i); }

// The parameters of a new seed from those of a done task at its point
// (`tmpl`, parameters `p`): a fresh packing, so a warm-started template's
// short equilibration (fixed protocol), or its strain cap and missing wait
// (automatic stopping), give way to those of the chain's first task;
// --strain-steady-min overrides the wait. Throws ParameterError when
// validate() refuses the result.
RunParams new_seed_params(const db::Task& tmpl, RunParams p,
                          const std::map<std::int64_t, db::Task>& by_id, const RefineOptions& o) {
  const db::Task* root = &tmpl;
  while (root->parent_id && by_id.count(*root->parent_id)) root = &by_id.at(*root->parent_id);
  const RunParams root_params = params_from_json(root->params_json);
  if (p.target_error <= 0.0) {
    p.strain_equilibrate = root_params.strain_equilibrate;
  } else {
    p.strain_max = std::max(p.strain_max, root_params.strain_max);
    p.strain_steady_min = o.strain_steady_min.value_or(root_params.strain_steady_min);
  }
  validate(p);
  return p;
}

void check_refine_options(const RefineOptions& o) {
  if (!(o.target_error_quasistatic > 0) || !std::isfinite(o.target_error_quasistatic))
    throw ParameterError(
        "--target-error-quasistatic = " + std::to_string(o.target_error_quasistatic) +
        " is not allowed: the error wanted on the quasi-static value, > 0");
  if (!fitted(o.quantity))
    throw ParameterError("--quantity '" + o.quantity + "' is not allowed: one of " +
                         observe::joined_names(observe::is_fitted));
  if (!(o.cpu_budget_hours >= 0) || !std::isfinite(o.cpu_budget_hours))
    throw ParameterError("--cpu-budget-hours = " + std::to_string(o.cpu_budget_hours) +
                         " is not allowed: >= 0 (0: no limit)");
  check_fit_window(o.window);
  if (o.strain_steady_min && !(*o.strain_steady_min >= 0.0 && std::isfinite(*o.strain_steady_min)))
    throw ParameterError("--strain-steady-min = " + std::to_string(*o.strain_steady_min) +
                         " is not allowed: a shear strain >= 0 (left out: the chain's own)");
}

// The campaign's tasks as refine needs them.
struct KnownTasks {
  // Done tasks by (q, I): the templates of new seeds, and the seeds in use.
  std::map<std::pair<double, double>, std::vector<db::Task>> done_at;
  std::map<std::int64_t, db::Task> by_id;
  std::set<std::string> hashes;
};

KnownTasks known_tasks(const db::Store& store) {
  KnownTasks k;
  for (const auto& t : store.tasks({})) {
    k.hashes.insert(t.hash);
    k.by_id.emplace(t.id, t);
    if (t.state == db::TaskState::Done) k.done_at[{t.q, t.inertial}].push_back(t);
  }
  return k;
}

// CPU seconds the done tasks spent.
double cpu_spent(const db::Store& store) {
  double spent = 0.0;
  for (const auto& r : store.results({}))
    if (std::isfinite(r.value("cpu_seconds"))) spent += r.value("cpu_seconds");
  return spent;
}

// What the plan's curve needs besides the planner's view: its Q, and per
// point its I and the parameters of a new seed there.
struct CurveInfo {
  double q;
  std::vector<double> inertial;
  std::vector<RunParams> new_seed;  // per point
};
struct Curves {
  std::vector<RefineCurve> curves;
  std::vector<CurveInfo> info;
};

// The parameters of one more seed at a point (`tmpl`: a done task there)
// and its expected CPU seconds; infinite cost (a point that gets none) when
// its new seed would be refused (its chain's settings).
std::pair<RunParams, double> next_seed(const db::Task& tmpl, const RunParams& tmpl_params,
                                       const KnownTasks& known, const CostModel& model,
                                       const RefineOptions& o, double q, double inertial) {
  if (o.strain_steady_min && tmpl_params.target_error <= 0)
    throw ParameterError("--strain-steady-min is not allowed: the tasks at Q = " + short_number(q) +
                         ", I = " + short_number(inertial) +
                         " use the fixed protocol (strain-equilibrate), not automatic stopping");
  // One more seed: a fresh packing.
  RunParams p;
  double cpu = std::numeric_limits<double>::infinity();
  try {
    p = new_seed_params(tmpl, tmpl_params, known.by_id, o);
    cpu = model.estimate(p, false).cpu_seconds;
  } catch (const ParameterError& e) {
    std::printf("Q = %g, I = %.3g: no new seeds here, they would be refused: %s\n", q, inertial,
                e.what());
  }
  return {p, cpu};
}

// One curve per Q with at least 3 points of the quantity in the I range.
Curves refine_curves(const ResultGrid& grid, const KnownTasks& known, const CostModel& model,
                     const RefineOptions& o, double alpha) {
  Curves out;
  for (const auto& [q, by_i] : grid) {
    RefineCurve c;
    CurveInfo ci{q, {}, {}};
    std::vector<observe::FitPoint> fit_points;
    for (const auto& [inertial, by_name] : by_i) {
      if (!in_range(inertial, o)) continue;
      const auto it = by_name.find(o.quantity);
      if (it == by_name.end()) continue;
      const SeedStats& s = it->second;
      const db::Task& tmpl = known.done_at.at({q, inertial}).front();
      const RunParams tmpl_params = params_from_json(tmpl.params_json);
      const auto [p, cpu] = next_seed(tmpl, tmpl_params, known, model, o, q, inertial);
      c.points.push_back({inertial, s.error(), s.n, cpu});
      ci.inertial.push_back(inertial);
      ci.new_seed.push_back(p);
      fit_points.push_back({inertial, s.mean(), s.error()});
    }
    if (c.points.size() < 3) {
      std::printf("Q = %g: %zu point(s) in the I range, a fit needs 3: run the first pass there\n",
                  q, c.points.size());
      continue;
    }
    c.error_scale = observe::fit_fixed_alpha(fit_points, alpha).error_scale;
    out.curves.push_back(std::move(c));
    out.info.push_back(std::move(ci));
  }
  return out;
}

// Submits k new seeds of parameters p0 (seeds above those in `existing`,
// each with a hash not yet known); the count inserted.
int submit_seeds(db::Store& store, const std::vector<db::Task>& existing, const RunParams& p0,
                 int k, std::set<std::string>& hashes) {
  int added = 0;
  std::uint64_t seed = 0;
  for (const auto& t : existing) seed = std::max<std::uint64_t>(seed, t.seed);
  for (int n = 0; n < k; ++n) {
    RunParams p = p0;
    do {
      p.seed = ++seed;
    } while (hashes.count(params_hash(p)));
    db::TaskSpec spec;
    spec.q = p.q;
    spec.inertial = p.inertial;
    spec.seed = p.seed;
    spec.params_json = to_json(p);
    spec.hash = params_hash(p);
    hashes.insert(spec.hash);
    if (store.submit(spec).second) ++added;
  }
  return added;
}

// Prints each curve's error now and after the plan, and (unless a dry run)
// submits the plan's new seeds; the tasks added and the curves already at
// the target.
std::pair<int, int> carry_out(db::Store& store, const RefineOptions& o, const RefinePlan& plan,
                              const Curves& cv, KnownTasks& known) {
  int added = 0, reached = 0;
  for (std::size_t c = 0; c < cv.curves.size(); ++c) {
    const bool ok_now = plan.error_before[c] <= o.target_error_quasistatic;
    reached += ok_now ? 1 : 0;
    std::printf("Q = %g: error of %s_c %.3g now (target %.3g)%s", cv.info[c].q, o.quantity.c_str(),
                plan.error_before[c], o.target_error_quasistatic, ok_now ? ": reached\n" : "");
    if (ok_now) continue;
    std::printf(", %.3g predicted after:", plan.error_after[c]);
    for (std::size_t p = 0; p < cv.curves[c].points.size(); ++p) {
      const int k = plan.new_seeds[c][p];
      if (k == 0) continue;
      std::printf(" I = %.3g +%d seed(s) (%s each)", cv.info[c].inertial[p], k,
                  format_duration(cv.curves[c].points[p].cpu_per_seed).c_str());
      if (o.dry_run) continue;
      added += submit_seeds(store, known.done_at.at({cv.info[c].q, cv.info[c].inertial[p]}),
                            cv.info[c].new_seed[p], k, known.hashes);
    }
    std::printf("\n");
  }
  return {added, reached};
}

}  // namespace

int refine(const RefineOptions& o) {
  check_refine_options(o);
  // The quantity's own exponent (the vocabulary's fit kind), as aggregate.
  const double alpha = observe::find_quantity(o.quantity)->fit == observe::QuasiStaticFit::AlphaZ
                           ? o.window.alpha_z
                           : o.window.alpha;

  db::Store store = open_store(o.db);
  const auto counts = store.counts();
  const int pending = counts.at("queued") + counts.at("running");
  if (pending > 0 && !o.dry_run) {
    std::printf(
        "%d task(s) still queued or running: run the workers first (the plan needs their "
        "results); nothing submitted\n",
        pending);
    return 0;
  }
  SeedCalibrations calibrations;
  const ResultGrid grid = result_grid(store, nullptr, &calibrations);
  require_points_in_window(grid, o.window);
  for (const auto& line : seed_calibration_lines(grid, calibrations))
    std::printf("%s\n", line.c_str());
  const CostModel model(finished_tasks(store));
  KnownTasks known = known_tasks(store);
  const double spent = cpu_spent(store);

  const Curves cv = refine_curves(grid, known, model, o, alpha);
  const double budget = o.cpu_budget_hours > 0 ? o.cpu_budget_hours * 3600.0 - spent : 0.0;
  if (o.cpu_budget_hours > 0 && budget <= 0) {
    std::printf("CPU budget spent: %.3g of %.3g CPU-hours; nothing submitted\n", spent / 3600.0,
                o.cpu_budget_hours);
    return 0;
  }
  const RefinePlan plan =
      plan_refinement(cv.curves, alpha, o.target_error_quasistatic,
                      o.cpu_budget_hours > 0 ? budget : 0.0, o.max_seeds_per_point);
  const auto [added, reached] = carry_out(store, o, plan, cv, known);
  int planned = 0;
  for (const auto& v : plan.new_seeds)
    for (int k : v) planned += k;
  std::printf(
      "%s%d new task(s), %.3g CPU-hours planned; %.3g CPU-hours spent so far%s; %d of %zu "
      "Q at the target\n",
      o.dry_run ? "dry run, would submit " : "submitted ", o.dry_run ? planned : added,
      plan.cpu_seconds / 3600.0, spent / 3600.0,
      o.cpu_budget_hours > 0
          ? (" of a budget of " + std::to_string(o.cpu_budget_hours) + " h").c_str()
          : "",
      reached, cv.curves.size());
  return 0;
}

}  // namespace rodflow::jobrunner
