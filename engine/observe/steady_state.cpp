#include "observe/steady_state.hpp"

#include <cmath>
#include <limits>
#include <vector>

#include "observe/block_average.hpp"

namespace rodflow::observe {

Truncation mser_truncation(std::span<const double> series, std::size_t batch,
                           std::size_t min_batches, double max_z) {
  Truncation out;
  if (batch == 0) batch = 1;
  const std::size_t k = series.size() / batch;
  if (k < min_batches || k < 2) return out;
  // Batch means over the last k * batch samples (the leftover is at the
  // start: the transient end is what we look for, so keep the newest data).
  const std::size_t skip = series.size() - k * batch;
  std::vector<double> y(k, 0.0);
  for (std::size_t b = 0; b < k; ++b) {
    double s = 0.0;
    for (std::size_t i = 0; i < batch; ++i) s += series[skip + b * batch + i];
    y[b] = s / static_cast<double>(batch);
  }
  // Shifted by the last batch mean against cancellation in sum2 - sum^2/n.
  const double shift = y[k - 1];
  for (double& v : y) v -= shift;
  // Suffix sums give every MSER(j) in one backward pass.
  const std::size_t j_max = k / 2;
  double sum = 0.0, sum2 = 0.0;
  std::vector<double> mser(j_max + 1, std::numeric_limits<double>::infinity());
  for (std::size_t j = k; j-- > 0;) {
    sum += y[j];
    sum2 += y[j] * y[j];
    if (j <= j_max) {
      const double n = static_cast<double>(k - j);
      const double ss = sum2 - sum * sum / n;  // sum of squared deviations
      mser[j] = (ss > 0 ? ss : 0.0) / (n * n);
    }
  }
  std::size_t best = 0;
  for (std::size_t j = 1; j <= j_max; ++j)
    if (mser[j] < mser[best]) best = j;
  out.index = skip + best * batch;
  out.steady = best < j_max;
  if (!out.steady) return out;
  // MSER cannot see a slow drift whose noise makes the minimum interior:
  // the kept part must also pass a Geweke-style check, its first and last
  // thirds agreeing within max_z combined (correlated) standard errors.
  const std::size_t kept = series.size() - out.index, third = kept / 3;
  const auto part = [&](std::size_t from) {
    return block_average(
        std::vector<double>(series.begin() + static_cast<std::ptrdiff_t>(from),
                            series.begin() + static_cast<std::ptrdiff_t>(from + third)));
  };
  const Estimate a = part(out.index), b = part(series.size() - third);
  const double spread = std::sqrt(a.error * a.error + b.error * b.error);
  out.drift_z =
      spread > 0 ? std::abs(a.mean - b.mean) / spread : (a.mean == b.mean ? 0.0 : INFINITY);
  out.steady = out.drift_z <= max_z;
  return out;
}

}  // namespace rodflow::observe
