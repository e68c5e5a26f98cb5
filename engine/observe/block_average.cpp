#include "observe/block_average.hpp"

#include <cmath>
#include <limits>

namespace rodflow::observe {

namespace {
// Standard error of the mean of the values, assuming independence, about
// the given mean.
double naive_error(const std::vector<double>& v, double mean) {
  const std::size_t n = v.size();
  if (n < 2) return 0.0;
  double ss = 0.0;
  for (double x : v) ss += (x - mean) * (x - mean);
  return std::sqrt(ss / (static_cast<double>(n) * static_cast<double>(n - 1)));
}

struct Level {
  double block;   // samples per block
  double blocks;  // number of blocks
  double s2;      // naive squared standard error at this block size
};

constexpr double kTauMin = 0.05;         // samples
constexpr double kTauMaxFraction = 0.2;  // of the run
constexpr double kConvergedFraction = 0.1;
constexpr int kTauGrid = 240;

// Least-squares fit of the levels' log s_B^2 by the exponential model; returns
// {tau, error of the mean}.
std::pair<double, double> fit_correlation_model(const std::vector<Level>& levels, double n) {
  double best_chi = std::numeric_limits<double>::infinity(), best_tau = 0.0, best_err = 0.0;
  const double lo = std::log(kTauMin), hi = std::log(kTauMaxFraction * n);
  for (int k = 0; k <= kTauGrid; ++k) {
    const double tau = std::exp(lo + (hi - lo) * k / kTauGrid);
    const double r = std::exp(-1.0 / tau);
    const double vn = correlated_block_factor(n, r) / n;  // V_n / sigma^2
    double sw = 0.0, swl = 0.0, swll = 0.0;
    bool usable = true;
    for (const auto& l : levels) {
      const double predicted =
          (correlated_block_factor(l.block, r) / l.block - vn) / (l.blocks - 1.0);
      if (!(predicted > 0.0)) {
        usable = false;
        break;
      }
      const double w = 0.5 * (l.blocks - 1.0);
      const double lr = std::log(l.s2 / predicted);
      sw += w;
      swl += w * lr;
      swll += w * lr * lr;
    }
    if (!usable) continue;
    const double log_sigma2 = swl / sw;
    const double chi = swll - sw * log_sigma2 * log_sigma2;
    if (chi < best_chi) {
      best_chi = chi;
      best_tau = tau;
      best_err = std::sqrt(std::exp(log_sigma2) * vn);
    }
  }
  return {best_tau, best_err};
}
}  // namespace

double correlated_block_factor(double block, double r) {
  if (r <= 0.0) return 1.0;
  const double one_minus = 1.0 - r;
  return (1.0 + r) / one_minus -
         2.0 * r * (1.0 - std::pow(r, block)) / (block * one_minus * one_minus);
}

Estimate block_average(const std::vector<double>& series) {
  Estimate out;
  out.samples = series.size();
  if (series.empty()) {
    out.converged = false;
    return out;
  }
  double sum = 0.0;
  for (double x : series) sum += x;
  out.mean = sum / static_cast<double>(series.size());

  const double n = static_cast<double>(series.size());
  std::vector<double> level = series;
  const double s1 = naive_error(level, out.mean);
  out.error = out.error_blocking = s1;
  if (series.size() < 4 || s1 == 0.0) {
    out.converged = series.size() >= 4;
    return out;
  }
  // The blocking curve: the blocks are compared with the overall mean, which
  // is what the error refers to (the truncated tail of an odd level is left
  // out of the next).
  std::vector<Level> levels;
  std::size_t block = 1;
  bool plateau = false;
  while (level.size() >= 4) {
    const double sb = naive_error(level, out.mean);
    levels.push_back({static_cast<double>(block), static_cast<double>(level.size()), sb * sb});
    const double b = static_cast<double>(block);
    const double ratio = sb / s1;
    if (!plateau) {
      out.error_blocking = sb;
      out.block_size = block;
      plateau = b * b * b > 2.0 * n * ratio * ratio * ratio * ratio;
    }
    std::vector<double> next(level.size() / 2);
    for (std::size_t k = 0; k < next.size(); ++k) next[k] = 0.5 * (level[2 * k] + level[2 * k + 1]);
    level.swap(next);
    block *= 2;
  }
  for (const auto& l : levels) {
    if (!(l.s2 > 0.0)) return out;  // blocks all equal to the mean: keep the plateau value
  }
  const auto [tau, error] = fit_correlation_model(levels, n);
  if (error > 0.0) {
    out.error = error;
    out.correlation_time = tau;
  }
  out.converged = out.correlation_time <= kConvergedFraction * n;
  return out;
}

}  // namespace rodflow::observe
