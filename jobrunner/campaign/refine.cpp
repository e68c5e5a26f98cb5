#include "campaign/refine.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <set>
#include <tuple>

#include "campaign/cost_model.hpp"
#include "campaign/eta.hpp"
#include "campaign/fit_settings.hpp"
#include "campaign/result_grid.hpp"
#include "campaign/vocabulary.hpp"
#include "io/params_codec.hpp"
#include "io/text.hpp"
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
using PointKey = std::tuple<double, double, double>;  // Q, I, mu_p
struct KnownTasks {
  // Done tasks by (Q, I, mu_p): the templates of new seeds, and the seeds in use.
  std::map<PointKey, std::vector<db::Task>> done_at;
  std::map<std::int64_t, db::Task> by_id;
  std::set<std::string> hashes;
};

KnownTasks known_tasks(const db::Store& store,
                       const std::vector<db::Store::ResultRecord>& results) {
  std::map<std::int64_t, double> friction_of;
  for (const auto& r : results) friction_of.emplace(r.task_id, r.friction);
  KnownTasks k;
  for (const auto& t : store.tasks({})) {
    k.hashes.insert(t.hash);
    k.by_id.emplace(t.id, t);
    const auto f = friction_of.find(t.id);
    if (t.state == db::TaskState::Done && f != friction_of.end())
      k.done_at[{t.q, t.inertial, f->second}].push_back(t);
  }
  return k;
}

// CPU seconds the done tasks spent.
double cpu_spent(const std::vector<db::Store::ResultRecord>& results) {
  double spent = 0.0;
  for (const auto& r : results)
    if (std::isfinite(r.value("cpu_seconds"))) spent += r.value("cpu_seconds");
  return spent;
}

// What the plan's curve needs besides the planner's view: per point its I
// and the parameters of a new seed there.
struct CurveInfo {
  std::vector<double> inertial;
  std::vector<RunParams> new_seed;  // per point
};

std::string curve_label(double q, double friction) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "Q = %g", q);
  return friction > 0 ? std::string(buf) + ", mu_p = " + number_text(friction) : buf;
}

// The parameters of one more seed at a point (`tmpl`: a done task there)
// and its expected CPU seconds; infinite cost (a point that gets none) when
// its new seed would be refused (its chain's settings), said in `notes`.
std::pair<RunParams, double> next_seed(const db::Task& tmpl, const RunParams& tmpl_params,
                                       const KnownTasks& known, const CostModel& model,
                                       const RefineOptions& o, const std::string& label,
                                       double inertial, std::vector<std::string>& notes) {
  if (o.strain_steady_min && tmpl_params.target_error <= 0)
    throw ParameterError("--strain-steady-min is not allowed: the tasks at " + label +
                         ", I = " + short_number(inertial) +
                         " use the fixed protocol (strain-equilibrate), not automatic stopping");
  // One more seed: a fresh packing.
  RunParams p;
  double cpu = std::numeric_limits<double>::infinity();
  try {
    p = new_seed_params(tmpl, tmpl_params, known.by_id, o);
    cpu = model.estimate(p, false).cpu_seconds;
  } catch (const ParameterError& e) {
    char buf[64];
    std::snprintf(buf, sizeof buf, ", I = %.3g", inertial);
    notes.push_back(label + buf + ": no new seeds here, they would be refused: " + e.what());
  }
  return {p, cpu};
}

// The curve of (Q, mu_p) in the grid of its mu_p: its points in the window
// (none when the grid has no Q there).
void curve_points(const ResultGrid& grid, const KnownTasks& known, const CostModel& model,
                  const RefineOptions& o, double q, double friction, RefineCurve& c, CurveInfo& ci,
                  std::vector<observe::FitPoint>& fit_points, std::vector<std::string>& notes) {
  const auto by_q = grid.find(q);
  if (by_q == grid.end()) return;
  for (const auto& [inertial, by_name] : by_q->second) {
    if (!in_range(inertial, o)) continue;
    const auto it = by_name.find(o.quantity);
    if (it == by_name.end()) continue;
    const SeedStats& s = it->second;
    const db::Task& tmpl = known.done_at.at({q, inertial, friction}).front();
    const RunParams tmpl_params = params_from_json(tmpl.params_json);
    const auto [p, cpu] =
        next_seed(tmpl, tmpl_params, known, model, o, curve_label(q, friction), inertial, notes);
    c.points.push_back({inertial, s.error(), s.n, cpu});
    ci.inertial.push_back(inertial);
    ci.new_seed.push_back(p);
    fit_points.push_back({inertial, s.mean(), s.error()});
  }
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

}  // namespace

bool refine_quantity_allowed(const std::string& name) { return fitted(name); }

std::string refine_quantities() { return observe::joined_names(observe::is_fitted); }

int RefineRound::reached() const {
  int n = 0;
  for (const auto& c : curves) n += c.reached ? 1 : 0;
  return n;
}

RefineRound refine_round(db::Store& store, const RefineOptions& o, const RefineScope& scope,
                         bool submit) {
  check_refine_options(o);
  // The quantity's own exponent (the vocabulary's fit kind), as aggregate.
  const double alpha = observe::find_quantity(o.quantity)->fit == observe::QuasiStaticFit::AlphaZ
                           ? o.window.alpha_z
                           : o.window.alpha;
  RefineRound round;
  const std::vector<db::Store::ResultRecord> results = store.results({});
  // A grid per mu_p: the results' and the scope's.
  std::vector<double> frictions = result_frictions(results);
  for (const auto& [q, f] : scope.curves)
    if (std::find(frictions.begin(), frictions.end(), f) == frictions.end()) frictions.push_back(f);
  std::sort(frictions.begin(), frictions.end());
  std::map<double, ResultGrid> grids;
  ResultGrid all_points;  // every grid's (Q, I), for the window check
  for (double f : frictions) {
    SeedCalibrations calibrations;
    ResultGrid& grid = grids[f] = result_grid(results, nullptr, &calibrations, f);
    for (const auto& line : seed_calibration_lines(grid, calibrations))
      round.notes.push_back(f > 0 ? "mu_p = " + number_text(f) + ": " + line : line);
    for (const auto& [q, by_i] : grid)
      for (const auto& [inertial, stats] : by_i) all_points[q][inertial] = stats;
  }
  std::vector<std::pair<double, double>> curves = scope.curves;
  if (curves.empty()) {
    require_points_in_window(all_points, o.window);
    for (const auto& [f, grid] : grids)
      for (const auto& [q, by_i] : grid) curves.emplace_back(q, f);
  }
  const CostModel model(finished_tasks(store));
  KnownTasks known = known_tasks(store, results);
  round.spent_seconds = scope.spent_seconds.value_or(cpu_spent(results));
  round.budget_seconds = o.cpu_budget_hours * 3600.0;

  // The curves: those with 3 points or more go to the planner.
  std::vector<RefineCurve> to_plan;
  std::vector<CurveInfo> info;
  std::vector<std::size_t> state_of;  // per planned curve, its index in round.curves
  for (const auto& [q, f] : curves) {
    RefineCurveState st;
    st.q = q;
    st.friction = f;
    RefineCurve c;
    CurveInfo ci;
    std::vector<observe::FitPoint> fit_points;
    curve_points(grids.at(f), known, model, o, q, f, c, ci, fit_points, round.notes);
    st.points = static_cast<int>(c.points.size());
    st.fittable = c.points.size() >= 3;
    if (st.fittable) {
      c.error_scale = observe::fit_fixed_alpha(fit_points, alpha).error_scale;
      state_of.push_back(round.curves.size());
      to_plan.push_back(std::move(c));
      info.push_back(std::move(ci));
    }
    round.curves.push_back(st);
  }
  const double left = round.budget_seconds - round.spent_seconds;
  round.budget_spent = round.budget_seconds > 0 && left <= 0;
  round.planned_round = scope.plan && !round.budget_spent;
  // No plan: the errors now, nothing planned (an unlimited plan of no curve).
  const bool no_plan = !round.planned_round;
  const RefinePlan plan = plan_refinement(
      no_plan ? std::vector<RefineCurve>{} : to_plan, alpha, o.target_error_quasistatic,
      round.budget_seconds > 0 ? left : 0.0, o.max_seeds_per_point);
  for (std::size_t c = 0; c < to_plan.size(); ++c) {
    RefineCurveState& st = round.curves[state_of[c]];
    st.error_now = st.error_after =
        no_plan ? quasistatic_error(to_plan[c].points, {}, alpha, to_plan[c].error_scale)
                : plan.error_before[c];
    st.reached = st.error_now <= o.target_error_quasistatic;
    if (no_plan || st.reached) continue;
    st.error_after = plan.error_after[c];
    for (std::size_t p = 0; p < to_plan[c].points.size(); ++p) {
      const int k = plan.new_seeds[c][p];
      if (k == 0) continue;
      st.additions.push_back({info[c].inertial[p], k, to_plan[c].points[p].cpu_per_seed});
      round.planned += k;
      if (submit)
        round.added +=
            submit_seeds(store, known.done_at.at({st.q, info[c].inertial[p], st.friction}),
                         info[c].new_seed[p], k, known.hashes);
    }
  }
  round.planned_seconds = no_plan ? 0.0 : plan.cpu_seconds;
  return round;
}

std::vector<std::string> refine_curve_lines(const RefineRound& r, const RefineOptions& o) {
  std::vector<std::string> out;
  char buf[256];
  for (const auto& c : r.curves) {
    const std::string label = curve_label(c.q, c.friction);
    if (!c.fittable) {
      std::snprintf(buf, sizeof buf,
                    ": %d point(s) in the I range, a fit needs 3: not yet fittable", c.points);
      out.push_back(label + buf);
      continue;
    }
    std::snprintf(buf, sizeof buf, ": error of %s_c %.3g now (target %.3g)", o.quantity.c_str(),
                  c.error_now, o.target_error_quasistatic);
    std::string line = label + buf;
    if (c.reached) {
      out.push_back(line + ": reached");
      continue;
    }
    if (!r.planned_round) {
      out.push_back(line + (r.budget_spent ? ": the CPU budget is spent" : ": above it"));
      continue;
    }
    std::snprintf(buf, sizeof buf, ", %.3g predicted after:", c.error_after);
    line += buf;
    for (const auto& a : c.additions) {
      std::snprintf(buf, sizeof buf, " I = %.3g +%d seed(s) (%s each)", a.inertial, a.seeds,
                    format_duration(a.cpu_per_seed).c_str());
      line += buf;
    }
    if (c.additions.empty()) line += " no seed within the CPU budget and the seeds per point";
    out.push_back(line);
  }
  return out;
}

int refine(const RefineOptions& o) {
  check_refine_options(o);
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
  const RefineRound r = refine_round(store, o, {}, !o.dry_run);
  for (const auto& line : r.notes) std::printf("%s\n", line.c_str());
  if (r.budget_spent) {
    std::printf("CPU budget spent: %.3g of %.3g CPU-hours; nothing submitted\n",
                r.spent_seconds / 3600.0, o.cpu_budget_hours);
    return 0;
  }
  for (const auto& line : refine_curve_lines(r, o)) std::printf("%s\n", line.c_str());
  int fittable = 0;
  for (const auto& c : r.curves) fittable += c.fittable ? 1 : 0;
  std::printf(
      "%s%d new task(s), %.3g CPU-hours planned; %.3g CPU-hours spent so far%s; %d of %d "
      "Q at the target\n",
      o.dry_run ? "dry run, would submit " : "submitted ", o.dry_run ? r.planned : r.added,
      r.planned_seconds / 3600.0, r.spent_seconds / 3600.0,
      o.cpu_budget_hours > 0
          ? (" of a budget of " + std::to_string(o.cpu_budget_hours) + " h").c_str()
          : "",
      r.reached(), fittable);
  return 0;
}

}  // namespace rodflow::jobrunner
