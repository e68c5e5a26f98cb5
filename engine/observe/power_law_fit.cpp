#include "observe/power_law_fit.hpp"

#include <cmath>
#include <stdexcept>

namespace rodflow::observe {

namespace {
void check(const std::vector<FitPoint>& data, std::size_t needed) {
  if (data.size() < needed) {
    throw FitError("too few points for a fit: " + std::to_string(data.size()) + " given, " +
                   std::to_string(needed) + " needed");
  }
  for (const auto& p : data) {
    if (!(p.sigma > 0.0) || !std::isfinite(p.y) || !(p.x > 0.0)) {
      throw FitError("fit point at I = " + std::to_string(p.x) + " has value " +
                     std::to_string(p.y) + " +- " + std::to_string(p.sigma) +
                     ": need I > 0, a finite value and an error > 0");
    }
  }
}

PowerLawFit linear(const std::vector<FitPoint>& data, double alpha) {
  // Minimise sum w (y - c - a x^alpha)^2, w = 1/sigma^2.
  double s = 0, sx = 0, sxx = 0, sy = 0, sxy = 0;
  for (const auto& p : data) {
    const double w = 1.0 / (p.sigma * p.sigma);
    const double x = std::pow(p.x, alpha);
    s += w;
    sx += w * x;
    sxx += w * x * x;
    sy += w * p.y;
    sxy += w * x * p.y;
  }
  const double det = s * sxx - sx * sx;
  if (!(std::abs(det) > 1e-300)) throw FitError("degenerate fit: all points at the same I");
  PowerLawFit f;
  f.alpha = alpha;
  f.c = (sxx * sy - sx * sxy) / det;
  f.a = (s * sxy - sx * sy) / det;
  f.c_error = std::sqrt(sxx / det);
  f.a_error = std::sqrt(s / det);
  for (const auto& p : data) {
    const double r = (p.y - f.c - f.a * std::pow(p.x, alpha)) / p.sigma;
    f.chi2 += r * r;
  }
  f.points = static_cast<int>(data.size());
  return f;
}
// Multiplies the parameter errors by sqrt(chi^2/dof) where it exceeds 1.
void scale_by_birge_ratio(PowerLawFit& f, int parameters) {
  const int dof = f.points - parameters;
  f.reduced_chi2 = dof > 0 ? f.chi2 / dof : 0.0;
  f.error_scale = f.reduced_chi2 > 1.0 ? std::sqrt(f.reduced_chi2) : 1.0;
  f.c_error *= f.error_scale;
  f.a_error *= f.error_scale;
  f.alpha_error *= f.error_scale;
}
}  // namespace

PowerLawFit fit_fixed_alpha(const std::vector<FitPoint>& data, double alpha) {
  check(data, 3);
  PowerLawFit f = linear(data, alpha);
  scale_by_birge_ratio(f, 2);
  return f;
}

PowerLawFit fit_free_alpha(const std::vector<FitPoint>& data, double alpha_min, double alpha_max) {
  check(data, 4);
  // Coarse scan, then golden-section refinement around the best alpha.
  const int n = 200;
  double best = alpha_min, best_chi2 = INFINITY;
  for (int k = 0; k <= n; ++k) {
    const double al = alpha_min + (alpha_max - alpha_min) * k / n;
    const double c2 = linear(data, al).chi2;
    if (c2 < best_chi2) {
      best_chi2 = c2;
      best = al;
    }
  }
  const double step = (alpha_max - alpha_min) / n;
  double lo = std::max(alpha_min, best - step), hi = std::min(alpha_max, best + step);
  const double g = (std::sqrt(5.0) - 1.0) / 2.0;
  for (int it = 0; it < 100; ++it) {
    const double m1 = hi - g * (hi - lo), m2 = lo + g * (hi - lo);
    if (linear(data, m1).chi2 < linear(data, m2).chi2) {
      hi = m2;
    } else {
      lo = m1;
    }
  }
  PowerLawFit f = linear(data, 0.5 * (lo + hi));
  // alpha error from the chi^2 curvature (the other parameters re-fitted at
  // each alpha, i.e. the profile likelihood): sigma^2 = 2 / chi2''.
  const double h = 1e-3;
  const double c0 = f.chi2, cp = linear(data, f.alpha + h).chi2,
               cm = linear(data, f.alpha - h).chi2;
  const double curv = (cp - 2 * c0 + cm) / (h * h);
  f.alpha_error = curv > 0 ? std::sqrt(2.0 / curv) : INFINITY;
  scale_by_birge_ratio(f, 3);
  return f;
}

}  // namespace rodflow::observe
