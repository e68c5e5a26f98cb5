// Mean and statistical error of a correlated time series by blocking
// (Flyvbjerg & Petersen, J. Chem. Phys. 91, 461 (1989)): the series is
// repeatedly halved by averaging neighbouring pairs; the standard error of
// the mean at block size B grows until B exceeds the correlation time and
// then stays flat. The block size is chosen by the criterion of Lee et al.
// (Phys. Rev. E 83, 066706 (2011)): the smallest B with
//   B^3 > 2 n (s_B / s_1)^4,
// n the number of samples, s_B the standard error at block size B.
#pragma once

#include <cstddef>
#include <vector>

namespace rodflow::observe {

struct Estimate {
  double mean = 0.0;
  double error = 0.0;          // standard error of the mean, correlation included
  std::size_t samples = 0;
  std::size_t block_size = 1;  // chosen block size, in samples
  bool converged = true;       // false when no block size met the criterion
};

// Requires at least one sample; with fewer than 4 samples the error is the
// naive standard error (or 0 for one sample) and converged is false.
Estimate block_average(const std::vector<double>& series);

}  // namespace rodflow::observe
