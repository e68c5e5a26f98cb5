// A check of the reported error from one long run: the averaged part of a
// series is cut into consecutive windows of equal length, each window's mean
// and error are taken with block_average, and the spread of the window means
// is compared with the windows' rms error. Where the errors are right the
// ratio is 1 (within about 1/sqrt(2 (k - 1)) for k windows); a ratio well
// above 1 says that the estimator misses a fluctuation slower than it can see
// in a window that long (the rods' stresses at Q >= 3: docs/notes/accuracy.md).
// Consecutive windows of one trajectory are correlated by just such slow
// fluctuations, so the spread, and the ratio, are if anything too small.
#pragma once

#include <cstddef>
#include <vector>

#include "observe/block_average.hpp"

namespace rodflow::observe {

struct WindowCheck {
  Estimate whole;           // the whole averaged part
  std::size_t windows = 0;  // k
  std::size_t window_samples = 0;
  double sd_of_means = 0.0;  // standard deviation of the k window means (k - 1)
  double rms_error = 0.0;    // sqrt(mean of the windows' squared errors)
  double ratio = 0.0;        // sd_of_means / rms_error (NaN when rms_error is 0)
};

// series[from...] cut into floor((n - from) / window_samples) windows; the
// tail left over is not used. Throws std::invalid_argument when
// window_samples < 4 or fewer than 2 windows fit (the message names the
// numbers).
WindowCheck window_check(const std::vector<double>& series, std::size_t from,
                         std::size_t window_samples);

}  // namespace rodflow::observe
