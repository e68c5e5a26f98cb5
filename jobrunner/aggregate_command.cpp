#include "aggregate_command.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "json_writer.hpp"
#include "observe/power_law_fit.hpp"
#include "observe/quantities.hpp"
#include "sim/shear_run.hpp"
#include "store.hpp"
#include "vocabulary.hpp"

namespace rodflow::jobrunner {

namespace {

// The quantities with a quasi-static fit, from the vocabulary.
struct Quantity {
  std::string name;  // results column
  bool use_z_alpha;
};
const std::vector<Quantity>& fitted_quantities() {
  static const std::vector<Quantity> list = [] {
    std::vector<Quantity> out;
    for (const auto& q : observe::kQuantities)
      if (q.fit != observe::QuasiStaticFit::None)
        out.push_back({std::string(q.column), q.fit == observe::QuasiStaticFit::AlphaZ});
    return out;
  }();
  return list;
}

}  // namespace

double SeedStats::error() const {
  const double reported = std::sqrt(err2) / n;
  if (n < 3) return reported;
  const double var = std::max(0.0, (sum2 - sum * sum / n) / (n - 1));
  return std::max(reported, std::sqrt(var / n));
}

ResultGrid result_grid(const db::Store& store, std::vector<std::string>* excluded) {
  ResultGrid grid;
  for (const auto& r : store.results({})) {
    bool not_steady = false;
    for (const auto& [k, v] : r.text) not_steady = not_steady || (k == "stop_reason" && v == "max_strain_not_steady");
    if (not_steady) {
      if (excluded != nullptr) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "Q = %g, I = %g, seed %llu (task %lld)", r.q, r.inertial,
                      static_cast<unsigned long long>(r.seed), static_cast<long long>(r.task_id));
        excluded->push_back(buf);
      }
      continue;
    }
    const double cpu = r.value("cpu_seconds");
    for (const auto& q : fitted_quantities()) {
      const double v = r.value(q.name), e = r.value(q.name + "_err");
      if (!std::isfinite(v) || !std::isfinite(e)) continue;
      auto& p = grid[r.q][r.inertial][q.name];
      p.sum += v;
      p.sum2 += v * v;
      p.err2 += e * e;
      p.cpu += std::isfinite(cpu) ? cpu : 0.0;
      ++p.n;
    }
  }
  return grid;
}

int aggregate(const AggregateOptions& o) {
  if (!(o.i_min > 0) || !(o.i_max > o.i_min))
    throw ParameterError("I range [" + std::to_string(o.i_min) + ", " + std::to_string(o.i_max) +
                         "] is not allowed: need 0 < i-min < i-max");
  db::Store store = open_store(o.db);
  std::vector<std::string> excluded;
  const ResultGrid grid = result_grid(store, &excluded);
  for (const auto& e : excluded)
    std::printf("left out: %s never found a steady state (stop_reason max_strain_not_steady); "
                "rerun it with a larger --strain-max\n",
                e.c_str());
  std::vector<db::CurveRow> curves;
  std::printf("%-6s %-5s %-24s %-20s %-6s %-3s %-8s %-5s | %-22s %-16s\n", "Q", "qty",
              "value (I->0)", "coefficient", "alpha", "n", "chi2/dof", "err x", "free alpha",
              "free value");
  int messages = 0;
  for (const auto& [q, by_i] : grid) {
    for (const auto& qty : fitted_quantities()) {
      std::vector<observe::FitPoint> pts;
      for (const auto& [inertial, by_name] : by_i) {
        if (inertial < o.i_min * (1 - 1e-9) || inertial > o.i_max * (1 + 1e-9)) continue;
        auto it = by_name.find(qty.name);
        if (it == by_name.end()) continue;
        const auto& p = it->second;
        pts.push_back({inertial, p.mean(), p.error()});
      }
      const double alpha = qty.use_z_alpha ? o.alpha_z : o.alpha;
      observe::PowerLawFit fixed;
      try {
        fixed = observe::fit_fixed_alpha(pts, alpha);
      } catch (const observe::FitError& e) {
        std::printf("%-6g %-5s no fit over I in [%g, %g]: %s\n", q, qty.name.c_str(), o.i_min, o.i_max,
                    e.what());
        ++messages;
        continue;
      }
      db::CurveRow row{q,        qty.name,     "fixed",       fixed.c,      fixed.c_error,
                       fixed.a,  fixed.a_error, alpha,        0.0,          o.i_min,
                       o.i_max,  fixed.points, fixed.reduced_chi2};
      curves.push_back(row);
      std::string free_text = "(needs 4 points)", free_value;
      try {
        const auto fr = observe::fit_free_alpha(pts);
        curves.push_back({q, qty.name, "free", fr.c, fr.c_error, fr.a, fr.a_error, fr.alpha,
                          fr.alpha_error, o.i_min, o.i_max, fr.points, fr.reduced_chi2});
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.3g +- %.2g", fr.alpha, fr.alpha_error);
        free_text = buf;
        std::snprintf(buf, sizeof buf, "%.4g +- %.2g", fr.c, fr.c_error);
        free_value = buf;
      } catch (const observe::FitError&) {
      }
      char value[64], coef[64];
      std::snprintf(value, sizeof value, "%.5g +- %.2g", fixed.c, fixed.c_error);
      std::snprintf(coef, sizeof coef, "%.4g +- %.2g", fixed.a, fixed.a_error);
      std::printf("%-6g %-5s %-24s %-20s %-6g %-3d %-8.3g %-5.3g | %-22s %-16s\n", q, qty.name.c_str(),
                  value, coef, alpha, fixed.points, fixed.reduced_chi2, fixed.error_scale,
                  free_text.c_str(), free_value.c_str());
    }
  }
  store.replace_curves(curves);
  std::printf("%zu curve value(s) stored in table curves%s\n", curves.size(),
              messages ? " (some quantities had too few points: see above)" : "");
  return 0;
}

}  // namespace rodflow::jobrunner
