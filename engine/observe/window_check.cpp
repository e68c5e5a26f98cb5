#include "observe/window_check.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace rodflow::observe {

WindowCheck window_check(const std::vector<double>& series, std::size_t from,
                         std::size_t window_samples) {
  const std::size_t n = from < series.size() ? series.size() - from : 0;
  if (window_samples < 4)
    throw std::invalid_argument("a window of " + std::to_string(window_samples) +
                                " samples: at least 4 are needed");
  const std::size_t k = n / window_samples;
  if (k < 2)
    throw std::invalid_argument(std::to_string(n) + " averaged samples hold " + std::to_string(k) +
                                " window(s) of " + std::to_string(window_samples) +
                                " samples: at least 2 are needed");
  WindowCheck out;
  const auto begin = series.begin() + static_cast<std::ptrdiff_t>(from);
  out.whole = block_average(std::vector<double>(begin, series.end()));
  out.windows = k;
  out.window_samples = window_samples;
  std::vector<double> means(k);
  double err2 = 0.0, sum = 0.0;
  for (std::size_t w = 0; w < k; ++w) {
    const auto first = begin + static_cast<std::ptrdiff_t>(w * window_samples);
    const Estimate e = block_average(
        std::vector<double>(first, first + static_cast<std::ptrdiff_t>(window_samples)));
    means[w] = e.mean;
    sum += e.mean;
    err2 += e.error * e.error;
  }
  const double mean = sum / static_cast<double>(k);
  double ss = 0.0;
  for (double m : means) ss += (m - mean) * (m - mean);
  out.sd_of_means = std::sqrt(ss / static_cast<double>(k - 1));
  out.rms_error = std::sqrt(err2 / static_cast<double>(k));
  out.ratio = out.rms_error > 0.0 ? out.sd_of_means / out.rms_error
                                  : std::numeric_limits<double>::quiet_NaN();
  return out;
}

}  // namespace rodflow::observe
