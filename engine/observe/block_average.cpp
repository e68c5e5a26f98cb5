#include "observe/block_average.hpp"

#include <cmath>

namespace rodflow::observe {

namespace {
// Standard error of the mean of the values, assuming independence.
double naive_error(const std::vector<double>& v, double mean) {
  const std::size_t n = v.size();
  if (n < 2) return 0.0;
  double ss = 0.0;
  for (double x : v) ss += (x - mean) * (x - mean);
  return std::sqrt(ss / (static_cast<double>(n) * static_cast<double>(n - 1)));
}
}  // namespace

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
  out.error = s1;
  if (series.size() < 4 || s1 == 0.0) {
    out.converged = series.size() >= 4;
    return out;
  }
  std::size_t block = 1;
  double last = s1;
  bool found = false;
  while (level.size() >= 4) {
    const double sb = naive_error(level, out.mean);
    last = sb;
    const double b = static_cast<double>(block);
    const double ratio = sb / s1;
    if (b * b * b > 2.0 * n * ratio * ratio * ratio * ratio) {
      out.error = sb;
      out.block_size = block;
      found = true;
      break;
    }
    std::vector<double> next(level.size() / 2);
    for (std::size_t k = 0; k < next.size(); ++k) next[k] = 0.5 * (level[2 * k] + level[2 * k + 1]);
    // The mean of the truncated series differs slightly; the blocks are
    // compared with the overall mean, which is what the error refers to.
    level.swap(next);
    block *= 2;
  }
  if (!found) {
    // Correlation time comparable to the run: report the largest-block error
    // and flag it, so that callers can ask for a longer average.
    out.error = last;
    out.block_size = block;
    out.converged = false;
  }
  return out;
}

}  // namespace rodflow::observe
