#include "campaign/aggregate.hpp"

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "campaign/fit_settings.hpp"
#include "campaign/vocabulary.hpp"
#include "store.hpp"

namespace rodflow::jobrunner {

int aggregate(const AggregateOptions& o) {
  check_fit_window(o.fit);
  db::Store store = open_store(o.db);
  std::vector<std::string> excluded;
  SeedCalibrations calibrations;
  const ResultGrid grid = result_grid(store, &excluded, &calibrations);
  require_points_in_window(grid, o.fit);  // a fit of nothing is an error, not a silent 0
  std::printf("fit window: %s\n", fit_window_text(o.fit).c_str());
  for (const auto& e : excluded)
    std::printf(
        "left out: %s never found a steady state (stop_reason max_strain_not_steady); "
        "rerun it with a larger --strain-max\n",
        e.c_str());
  for (const auto& line : seed_calibration_lines(grid, calibrations))
    std::printf("%s\n", line.c_str());
  std::printf("%-6s %-5s %-24s %-10s %-20s %-6s %-3s %-9s %-5s | %-22s %-16s\n", "Q", "qty",
              "value (I->0)", "form sys", "coefficient", "alpha", "n", "chi2/dof", "err x",
              "free alpha", "free value");
  const std::vector<QuantityFit> fits = fit_curves(grid, o.fit);
  int messages = 0, flagged = 0;
  for (const auto& f : fits) {
    if (!f.fixed) {
      std::printf("%-6g %-5s no fit over I in [%g, %g]: %s\n", f.q, f.quantity.c_str(), o.fit.i_min,
                  o.fit.i_max, f.error.c_str());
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
    std::printf("%-6g %-5s %-24s %-10s %-20s %-6g %-3d %-9s %-5.3g | %-22s %-16s\n", f.q,
                f.quantity.c_str(), value, form, coef, f.alpha, fixed.points, chi2,
                fixed.error_scale, free_text.c_str(), free_value.c_str());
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
