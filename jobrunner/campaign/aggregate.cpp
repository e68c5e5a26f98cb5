#include "campaign/aggregate.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "campaign/fit_settings.hpp"
#include "campaign/vocabulary.hpp"
#include "io/text.hpp"
#include "sim/run_parameters.hpp"
#include "store.hpp"

namespace rodflow::jobrunner {

namespace {

// The table of one friction coefficient's fits (all of them when the
// campaign is frictionless); counts its messages and flags. The quantity
// column is 5 wide, wider where a measure of friction's name needs it.
void print_fits(const std::vector<QuantityFit>& fits, const FitWindow& w, int& messages,
                int& flagged) {
  int width = 5;
  for (const auto& f : fits) width = std::max(width, static_cast<int>(f.quantity.size()));
  std::printf("%-6s %-*s %-24s %-10s %-20s %-6s %-3s %-9s %-5s | %-22s %-16s\n", "Q", width, "qty",
              "value (I->0)", "form sys", "coefficient", "alpha", "n", "chi2/dof", "err x",
              "free alpha", "free value");
  for (const auto& f : fits) {
    if (!f.fixed) {
      std::printf("%-6g %-*s no fit over I in [%g, %g]: %s\n", f.q, width, f.quantity.c_str(),
                  w.i_min, w.i_max, f.error.c_str());
      ++messages;
      continue;
    }
    const auto& fixed = *f.fixed;
    std::string free_text = "(needs 4 points)", free_value;
    if (const auto& fr = f.free) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.3g +- %.2g", fr->alpha, fr->alpha_error);
      free_text = buf;
      std::snprintf(buf, sizeof buf, "%.4g +- %.2g", fr->c, fr->c_error);
      free_value = buf;
    }
    char value[64], coef[64];
    std::snprintf(value, sizeof value, "%.5g +- %.2g", fixed.c, fixed.c_error);
    std::snprintf(coef, sizeof coef, "%.4g +- %.2g", fixed.a, fixed.a_error);
    char form[32] = "-", chi2[32];
    if (std::isfinite(f.form_systematic))
      std::snprintf(form, sizeof form, "%.2g", f.form_systematic);
    const bool bad_form = fixed.reduced_chi2 > kFlagReducedChi2;
    flagged += bad_form ? 1 : 0;
    std::snprintf(chi2, sizeof chi2, "%.3g%s", fixed.reduced_chi2, bad_form ? " !" : "");
    std::printf("%-6g %-*s %-24s %-10s %-20s %-6g %-3d %-9s %-5.3g | %-22s %-16s\n", f.q, width,
                f.quantity.c_str(), value, form, coef, f.alpha, fixed.points, chi2,
                fixed.error_scale, free_text.c_str(), free_value.c_str());
  }
}

}  // namespace

int aggregate(const AggregateOptions& o) {
  check_fit_window(o.fit);
  db::Store store = open_store(o.db);
  // Curves per friction coefficient mu_p (one table each when the campaign
  // has friction; the frictionless campaign's output as before).
  const std::vector<db::Store::ResultRecord> results = store.results({});
  const std::vector<double> frictions = result_frictions(results);
  const bool frictional = frictions.size() > 1 || frictions.front() > 0;
  std::vector<ResultGrid> grids;
  std::vector<SeedCalibrations> calibrations(frictions.size());
  std::vector<std::string> excluded;
  int with_points = 0;
  std::string no_points;
  for (std::size_t k = 0; k < frictions.size(); ++k) {
    grids.push_back(result_grid(results, &excluded, &calibrations[k], frictions[k]));
    try {
      require_points_in_window(grids.back(), o.fit);
      ++with_points;
    } catch (const ParameterError& e) {
      if (no_points.empty()) no_points = e.what();
    }
  }
  // A fit of nothing is an error, not a silent 0.
  if (with_points == 0) throw ParameterError(no_points);
  std::printf("fit window: %s\n", fit_window_text(o.fit).c_str());
  for (const auto& e : excluded)
    std::printf(
        "left out: %s never found a steady state (stop_reason max_strain_not_steady); "
        "rerun it with a larger --strain-max\n",
        e.c_str());
  std::vector<QuantityFit> fits;
  int messages = 0, flagged = 0;
  for (std::size_t k = 0; k < frictions.size(); ++k) {
    if (frictional) std::printf("\nfriction mu_p = %s:\n", number_text(frictions[k]).c_str());
    for (const auto& line : seed_calibration_lines(grids[k], calibrations[k]))
      std::printf("%s\n", line.c_str());
    const std::vector<QuantityFit> these = fit_curves(grids[k], o.fit, frictions[k]);
    print_fits(these, o.fit, messages, flagged);
    fits.insert(fits.end(), these.begin(), these.end());
  }
  std::printf(
      "form sys: the largest shift of the value under another form of the fit (free "
      "alpha, alpha -+ %g), beside its statistical error\n",
      kFormAlphaStep);
  if (flagged > 0)
    std::printf(
        "! chi2/dof > %g (%d fit(s)): y_c + y_1 I^alpha does not describe the points; "
        "read the value with its form systematic\n",
        kFlagReducedChi2, flagged);
  const std::vector<db::CurveRow> curves = curve_rows(fits, o.fit);
  store.replace_curves(curves);
  std::printf("%zu curve value(s) stored in table curves%s\n", curves.size(),
              messages ? " (some quantities had too few points: see above)" : "");
  return 0;
}

}  // namespace rodflow::jobrunner
