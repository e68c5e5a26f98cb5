// Where the transient of a time series ends: the MSER rule (White, 1997;
// MSER-5 of White, Cobb & Spratt, 2000). Over batch means y_1..y_k of m
// samples, truncating the first j batches leaves the mean ybar_j with the
// squared-error proxy
//   MSER(j) = sum_{i > j} (y_i - ybar_j)^2 / (k - j)^2;
// the truncation point is the j that minimises it. A transient inflates
// the sum while it is kept; cutting stationary data only shrinks the
// denominator, so the minimum sits at the end of the transient. The search
// runs over the first half of the series; a minimum on that boundary means
// the series may still be drifting (not yet steady). MSER misses slow
// drifts buried in noise, so the kept part must also pass a drift check
// (Geweke 1992, in spirit): the means of its first and last thirds agree
// within max_z standard errors (block averaged, so correlation counts).
#pragma once

#include <cstddef>
#include <span>

namespace rodflow::observe {

struct Truncation {
  std::size_t index = 0;  // first sample of the steady part
  bool steady = false;    // false: minimum at the boundary, a drift, or too few batches
  double drift_z = 0.0;   // |mean(first third) - mean(last third)| / combined error
};

// series: the samples (a view: a run passes the part of its series after a
// wait without copying it); batch: m (5 in MSER-5); min_batches: fewer batches
// than this give steady = false; max_z: the drift check's threshold.
inline constexpr std::size_t kMserBatch = 5;
inline constexpr std::size_t kMserMinBatches = 20;
Truncation mser_truncation(std::span<const double> series, std::size_t batch = kMserBatch,
                           std::size_t min_batches = kMserMinBatches, double max_z = 3.0);

}  // namespace rodflow::observe
