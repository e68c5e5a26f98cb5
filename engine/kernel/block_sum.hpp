// The order of the engine's sums over pairs and particles, shared by the
// reference loop (Simulation::force_kernel) and the threaded pair kernel,
// so that every path and every thread count gives the same bits.
#pragma once

#include <cstddef>

namespace rodflow::kernel {

// Sums over pairs or particles are taken in blocks of this many terms, in
// order, then the block sums in order: the same bits for any thread count.
inline constexpr std::size_t kSumBlock = 512;

// Within a block, term m goes to partial sum m mod 8 (in order), and the
// eight partials are added in a fixed tree: the same bits in the reference
// loop, the SIMD kernel and every thread count, with eight independent
// addition chains instead of one (the serial chain of 512 additions per
// block was 8 % of a sphere step). Blocks start at multiples of 8.
inline double lane_tree(const double (&a)[8]) {
  return ((a[0] + a[1]) + (a[2] + a[3])) + ((a[4] + a[5]) + (a[6] + a[7]));
}

// The block sum of x[m0, m1) (m0 a multiple of 8) in that order.
inline double block_lane_sum(const double* x, std::size_t m0, std::size_t m1) {
  double a[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  std::size_t m = m0;
  for (; m + 8 <= m1; m += 8)
    for (std::size_t l = 0; l < 8; ++l) a[l] += x[m + l];
  for (; m < m1; ++m) a[m & 7] += x[m];
  return lane_tree(a);
}

}  // namespace rodflow::kernel
