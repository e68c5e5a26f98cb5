// Mean and statistical error of a correlated time series.
//
// Two estimates from the same blocking curve (Flyvbjerg & Petersen,
// J. Chem. Phys. 91, 461 (1989)): the series is repeatedly halved by
// averaging neighbouring pairs, and the naive standard error s_B at block
// size B is recorded while at least 4 blocks remain.
//
// 1. The plateau (blocking) estimate: s_B at the smallest B with
//    B^3 > 2 n (s_B / s_1)^4 (Lee et al., Phys. Rev. E 83, 066706 (2011)).
//    It is right when the correlation time is much shorter than the run, and
//    too small when it is not: s_B is still rising at the largest blocks,
//    and it is biased low by the blocks' own deviation from the run's mean.
// 2. The correlation-model estimate, which is what `error` reports: the
//    whole curve is fitted by its exact expectation for an exponentially
//    correlated series (autocorrelation exp(-k / tau)),
//      E[s_B^2] = (V_B - V_n) / (m_B - 1),  V_B = sigma^2 g(B) / B,
//      g(B) = (1 + r) / (1 - r) - 2 r (1 - r^B) / (B (1 - r)^2),  r = exp(-1/tau),
//    m_B = n / B blocks, by least squares in log s_B^2 (weights (m_B - 1) / 2,
//    the inverse variance of log s_B^2), tau searched over
//    [0.05, n / 5]; the error is sqrt(V_n). It sees fluctuations with
//    correlation times up to about a fifth of the run (the slow orientational
//    fluctuations of rods) and corrects the low bias of short runs. On AR(1)
//    series of 500 samples the rms error it reports matches the spread of the
//    means within 8 % for tau <= 100 samples, where the plateau estimate is
//    1.3x to 1.9x too small for tau = 20 to 100 (tests/engine/observe/test_block_average).
//
// `converged` is false when the fitted tau exceeds n / 10 (fewer than about
// 5 independent samples: the error itself is then uncertain, and at the
// search limit it is a lower bound): average longer.
#pragma once

#include <cstddef>
#include <vector>

namespace rodflow::observe {

struct Estimate {
  double mean = 0.0;
  double error = 0.0;  // standard error of the mean (correlation model)
  std::size_t samples = 0;
  std::size_t block_size = 1;     // block size of the plateau estimate, in samples
  double error_blocking = 0.0;    // the plateau (Flyvbjerg-Petersen / Lee) estimate
  double correlation_time = 0.0;  // fitted tau, in samples (0: uncorrelated or too short)
  bool converged = true;          // false: correlation time too long for the run
};

// Requires at least one sample; with fewer than 4 samples the error is the
// naive standard error (or 0 for one sample) and converged is false.
Estimate block_average(const std::vector<double>& series);

// g(B) of the header comment: B times the variance of the mean of B samples
// of a unit-variance series with autocorrelation r^k, 0 <= r < 1.
double correlated_block_factor(double block, double r);

}  // namespace rodflow::observe
