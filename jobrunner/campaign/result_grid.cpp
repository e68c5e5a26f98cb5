#include "campaign/result_grid.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "io/text.hpp"
#include "observe/quantities.hpp"
#include "sim/shear_run.hpp"
#include "store.hpp"

namespace rodflow::jobrunner {

namespace {

// The quantities fitted in a grid of friction coefficient mu_p, from the
// vocabulary: those with a QuasiStaticFit, then (mu_p > 0) the measures of
// friction (fitted_with_friction).
struct Quantity {
  std::string name;  // results column
  bool use_z_alpha;
};
const std::vector<Quantity>& fitted_quantities(double friction) {
  static const auto list = [](bool frictional) {
    std::vector<Quantity> out;
    for (const auto& q : observe::kQuantities)
      if (observe::is_fitted(q))
        out.push_back({std::string(q.column), q.fit == observe::QuasiStaticFit::AlphaZ});
    if (frictional)
      for (const auto& q : observe::kQuantities)
        if (fitted_with_friction(q)) out.push_back({std::string(q.column), false});
    return out;
  };
  static const std::vector<Quantity> frictionless = list(false), frictional = list(true);
  return friction > 0 ? frictional : frictionless;
}

// The seeds' sample variance, (sum x^2 - (sum x)^2 / n) / (n - 1); n >= 2.
double seed_variance(const SeedStats& s) {
  return std::max(0.0, (s.sum2 - s.sum * s.sum / s.n) / (s.n - 1));
}

}  // namespace

std::vector<std::string> seed_calibration_lines(const ResultGrid& grid,
                                                const SeedCalibrations& calibrations) {
  std::vector<std::string> lines;
  for (const auto& [q, by_name] : calibrations) {
    std::string scaled;
    for (const auto& [name, c] : by_name) {
      const double scale = single_run_scale(c);
      if (scale <= 1.0) continue;
      int points = 0;
      for (const auto& [inertial, stats] : grid.at(q)) {
        const auto it = stats.find(name);
        points += it != stats.end() && it->second.n < kMinSeedsForSpread ? 1 : 0;
      }
      if (points == 0) continue;
      char buf[96];
      std::snprintf(buf, sizeof buf, "%s%s x%.2f (%d dof, %d point(s))", scaled.empty() ? "" : ", ",
                    name.c_str(), scale, c.dof, points);
      scaled += buf;
    }
    if (scaled.empty()) continue;
    char head[160];
    std::snprintf(head, sizeof head,
                  "Q = %g: errors of points with fewer than %d seeds scaled by the seeds' spread "
                  "over their reported errors at the points with more: ",
                  q, kMinSeedsForSpread);
    lines.push_back(head + scaled);
  }
  return lines;
}

double SeedStats::error() const {
  const double reported = std::sqrt(err2) / n;
  const double spread = n >= 2 ? std::sqrt(seed_variance(*this) / n) : 0.0;
  if (n < kMinSeedsForSpread) return std::max(reported * single_run_scale, spread);
  return std::max(reported, spread);
}

SeedCalibrations seed_calibrations(const ResultGrid& grid) {
  SeedCalibrations out;
  for (const auto& [q, by_i] : grid) {
    std::map<std::string, double> pooled;  // sum (n - 1) sd^2 / rms^2
    for (const auto& [inertial, by_name] : by_i) {
      for (const auto& [name, s] : by_name) {
        const double rms2 = s.err2 / s.n;
        if (s.n < kMinSeedsForSpread || !(rms2 > 0.0) || !std::isfinite(rms2)) continue;
        pooled[name] += (s.n - 1) * seed_variance(s) / rms2;
        auto& c = out[q][name];
        c.dof += s.n - 1;
        ++c.points;
      }
    }
    for (auto& [name, c] : out[q]) c.ratio = std::sqrt(pooled[name] / c.dof);
  }
  return out;
}

double single_run_scale(const SeedCalibration& c) {
  return c.dof >= kMinCalibrationDof && std::isfinite(c.ratio) ? std::max(1.0, c.ratio) : 1.0;
}

void apply_seed_calibrations(ResultGrid& grid, const SeedCalibrations& c) {
  for (auto& [q, by_i] : grid) {
    const auto by_q = c.find(q);
    if (by_q == c.end()) continue;
    for (auto& [inertial, by_name] : by_i) {
      for (auto& [name, s] : by_name) {
        const auto it = by_q->second.find(name);
        s.single_run_scale = it == by_q->second.end() ? 1.0 : single_run_scale(it->second);
      }
    }
  }
}

std::vector<double> result_frictions(const std::vector<db::Store::ResultRecord>& results) {
  std::vector<double> out;
  for (const auto& r : results)
    if (std::find(out.begin(), out.end(), r.friction) == out.end()) out.push_back(r.friction);
  std::sort(out.begin(), out.end());
  if (out.empty()) out.push_back(0.0);
  return out;
}

ResultGrid result_grid(const db::Store& store, std::vector<std::string>* excluded,
                       SeedCalibrations* calibrations, double friction) {
  return result_grid(store.results({}), excluded, calibrations, friction);
}

ResultGrid result_grid(const std::vector<db::Store::ResultRecord>& results,
                       std::vector<std::string>* excluded, SeedCalibrations* calibrations,
                       double friction) {
  ResultGrid grid;
  for (const auto& r : results) {
    if (r.friction != friction) continue;
    bool not_steady = false;
    for (const auto& [k, v] : r.text)
      not_steady = not_steady || (k == "stop_reason" && v == "max_strain_not_steady");
    if (not_steady) {
      if (excluded != nullptr) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "Q = %g, %sI = %g, seed %llu (task %lld)", r.q,
                      friction > 0 ? ("mu_p = " + number_text(friction) + ", ").c_str() : "",
                      r.inertial, static_cast<unsigned long long>(r.seed),
                      static_cast<long long>(r.task_id));
        excluded->push_back(buf);
      }
      continue;
    }
    for (const auto& q : fitted_quantities(friction)) {
      const double v = r.value(q.name), e = r.value(q.name + "_err");
      if (!std::isfinite(v) || !std::isfinite(e)) continue;
      auto& p = grid[r.q][r.inertial][q.name];
      p.sum += v;
      p.sum2 += v * v;
      p.err2 += e * e;
      ++p.n;
    }
  }
  const SeedCalibrations c = seed_calibrations(grid);
  apply_seed_calibrations(grid, c);
  if (calibrations != nullptr) *calibrations = c;
  return grid;
}

void check_fit_window(const FitWindow& w) {
  if (!(w.i_min > 0) || !(w.i_max > w.i_min))
    throw ParameterError("I range [" + std::to_string(w.i_min) + ", " + std::to_string(w.i_max) +
                         "] is not allowed: need 0 < i-min < i-max");
}

std::vector<QuantityFit> fit_curves(const ResultGrid& grid, const FitWindow& w, double friction) {
  std::vector<QuantityFit> out;
  for (const auto& [q, by_i] : grid) {
    for (const auto& qty : fitted_quantities(friction)) {
      std::vector<observe::FitPoint> pts;
      for (const auto& [inertial, by_name] : by_i) {
        if (!in_fit_window(w, inertial)) continue;
        auto it = by_name.find(qty.name);
        if (it == by_name.end()) continue;
        const auto& p = it->second;
        pts.push_back({inertial, p.mean(), p.error()});
      }
      QuantityFit f;
      f.q = q;
      f.friction = friction;
      f.quantity = qty.name;
      f.alpha = qty.use_z_alpha ? w.alpha_z : w.alpha;
      try {
        f.fixed = observe::fit_fixed_alpha(pts, f.alpha);
      } catch (const observe::FitError& e) {
        f.error = e.what();
        out.push_back(std::move(f));
        continue;
      }
      try {
        f.free = observe::fit_free_alpha(pts);
      } catch (const observe::FitError&) {
      }
      // The form systematic: the value under the other forms of the fit.
      const auto consider = [&](double c, const std::string& source) {
        const double shift = std::abs(c - f.fixed->c);
        if (std::isfinite(shift) && !(shift <= f.form_systematic)) {
          f.form_systematic = shift;
          f.form_source = source;
        }
      };
      if (f.free) consider(f.free->c, "free alpha");
      for (const double a : {f.alpha - kFormAlphaStep, f.alpha + kFormAlphaStep}) {
        if (!(a > 0)) continue;
        try {
          consider(observe::fit_fixed_alpha(pts, a).c, "alpha " + number_text(a));
        } catch (const observe::FitError&) {
        }
      }
      out.push_back(std::move(f));
    }
  }
  return out;
}

std::vector<db::CurveRow> curve_rows(const std::vector<QuantityFit>& fits, const FitWindow& w) {
  std::vector<db::CurveRow> rows;
  for (const auto& f : fits) {
    if (!f.fixed) continue;
    const auto& x = *f.fixed;
    rows.push_back({f.q, f.quantity, "fixed", x.c, x.c_error, x.a, x.a_error, f.alpha, 0.0, w.i_min,
                    w.i_max, x.points, x.reduced_chi2, f.form_systematic, f.friction});
    if (const auto& fr = f.free)
      rows.push_back({f.q, f.quantity, "free", fr->c, fr->c_error, fr->a, fr->a_error, fr->alpha,
                      fr->alpha_error, w.i_min, w.i_max, fr->points, fr->reduced_chi2,
                      std::numeric_limits<double>::quiet_NaN(), f.friction});
  }
  return rows;
}

}  // namespace rodflow::jobrunner
