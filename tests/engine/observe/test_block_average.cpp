// Block averaging: the error of the mean of correlated data.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "observe/block_average.hpp"
#include "observe/window_check.hpp"
#include "system/random.hpp"

namespace rodflow::observe {
namespace {

// Standard normal deviate (Box-Muller) from our generator.
double gauss(Random& rng) {
  const double u1 = 1.0 - rng.uniform(), u2 = rng.uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

// n samples of x_k = a x_{k-1} + sqrt(1 - a^2) g_k (unit variance).
std::vector<double> ar1(double a, std::size_t n, Random& rng) {
  std::vector<double> x(n);
  double prev = gauss(rng);
  for (auto& v : x) {
    prev = a * prev + std::sqrt(1.0 - a * a) * gauss(rng);
    v = prev;
  }
  return x;
}

TEST(BlockAverage, MeanIsTheArithmeticMean) {
  const std::vector<double> x = {1.0, 2.0, 3.0, 4.0, 10.0};
  EXPECT_DOUBLE_EQ(block_average(x).mean, (1.0 + 2.0 + 3.0 + 4.0 + 10.0) / 5.0);
}

TEST(BlockAverage, ConstantSeriesHasZeroError) {
  const std::vector<double> x(100, 3.5);
  const auto e = block_average(x);
  EXPECT_DOUBLE_EQ(e.mean, 3.5);
  EXPECT_EQ(e.error, 0.0);
}

TEST(BlockAverage, UncorrelatedDataGivesTheNaiveError) {
  // sigma / sqrt(n) for independent unit-variance samples.
  Random rng(7);
  const std::size_t n = 1 << 14;
  std::vector<double> x(n);
  for (auto& v : x) v = gauss(rng);
  const auto e = block_average(x);
  const double expected = 1.0 / std::sqrt(static_cast<double>(n));
  EXPECT_NEAR(e.error, expected, 0.15 * expected);
  EXPECT_TRUE(e.converged);
}

TEST(BlockAverage, Ar1ProcessGivesTheCorrelatedError) {
  // x_k = a x_{k-1} + sqrt(1 - a^2) g_k has unit variance and integrated
  // autocorrelation time (1 + a) / (1 - a): the error of the mean is
  // sqrt((1 + a) / (1 - a) / n).
  const double a = 0.9;
  const std::size_t n = 1 << 17;
  const double expected = std::sqrt((1.0 + a) / (1.0 - a) / static_cast<double>(n));
  Random rng(11);
  const std::vector<double> x = ar1(a, n, rng);
  const auto e = block_average(x);
  EXPECT_NEAR(e.error, expected, 0.25 * expected);
  EXPECT_GT(e.block_size, 1u);
  // The naive error would be wrong by the factor sqrt(19).
  EXPECT_GT(e.error, 3.0 / std::sqrt(static_cast<double>(n)));
}

TEST(BlockAverage, ErrorsMatchTheSpreadOfMeansOverRepeats) {
  // Over many independent AR(1) series the reported errors agree with the
  // observed spread of the means.
  const double a = 0.8;
  const std::size_t n = 4096, repeats = 200;
  Random rng(3);
  double sum = 0.0, sum2 = 0.0, err2 = 0.0;
  for (std::size_t r = 0; r < repeats; ++r) {
    const std::vector<double> x = ar1(a, n, rng);
    const auto e = block_average(x);
    sum += e.mean;
    sum2 += e.mean * e.mean;
    err2 += e.error * e.error;
  }
  const double spread = std::sqrt(sum2 / repeats - (sum / repeats) * (sum / repeats));
  const double reported = std::sqrt(err2 / repeats);
  EXPECT_NEAR(reported / spread, 1.0, 0.2);
}

// Over `repeats` AR(1) series of n samples with correlation time tau
// (a = exp(-1/tau)): the spread of their means over the rms reported error,
// for the correlation-model error and for the plateau (blocking) error.
std::pair<double, double> spread_over_reported(double tau, std::size_t n, std::size_t repeats,
                                               std::uint64_t seed, int* not_converged) {
  Random rng(seed);
  double sum = 0.0, sum2 = 0.0, err2 = 0.0, blk2 = 0.0;
  for (std::size_t r = 0; r < repeats; ++r) {
    const auto e = block_average(ar1(std::exp(-1.0 / tau), n, rng));
    sum += e.mean;
    sum2 += e.mean * e.mean;
    err2 += e.error * e.error;
    blk2 += e.error_blocking * e.error_blocking;
    if (!e.converged) ++*not_converged;
  }
  const auto reps = static_cast<double>(repeats);
  const double m = sum / reps;
  const double spread = std::sqrt(sum2 / reps - m * m);
  return {spread / std::sqrt(err2 / reps), spread / std::sqrt(blk2 / reps)};
}

TEST(BlockAverage, SlowFluctuationsAreSeenInShortRuns) {
  // A rod run's averaging window: 500 samples, correlation time 50 samples
  // (strain 0.5 at the sampling strain 0.01). The blocking plateau is not
  // reached and its error is far too small; the correlation model fits the
  // curve's approach to the plateau and gets the spread of the means.
  int not_converged = 0;
  const auto [model, blocking] = spread_over_reported(50.0, 500, 300, 17, &not_converged);
  EXPECT_NEAR(model, 1.0, 0.15);
  EXPECT_GT(blocking, 1.35);
  // Fast fluctuations: both agree with the spread.
  int fast_not_converged = 0;
  const auto [fast_model, fast_blocking] =
      spread_over_reported(3.0, 500, 300, 19, &fast_not_converged);
  EXPECT_NEAR(fast_model, 1.0, 0.12);
  EXPECT_NEAR(fast_blocking, 1.0, 0.12);
  EXPECT_LT(fast_not_converged, 15);  // tau = n / 167: converged nearly always
}

TEST(BlockAverage, CorrelationTimeTooLongForTheRunIsFlagged) {
  // tau = 400 samples in a 500-sample run: mostly flagged not converged (tau
  // > n / 10); a run that long cannot always tell (37 of 50 here).
  Random rng(23);
  int flagged = 0;
  for (int r = 0; r < 50; ++r)
    flagged += block_average(ar1(std::exp(-1.0 / 400.0), 500, rng)).converged ? 0 : 1;
  EXPECT_GE(flagged, 30);
}

TEST(BlockAverage, BlockFactorIsTheVarianceOfTheBlockMean) {
  // g(B) = B Var(mean of B samples) for autocorrelation r^k, by direct sum.
  for (double r : {0.0, 0.3, 0.9}) {
    for (int b : {1, 2, 7, 64}) {
      double v = 0.0;
      for (int i = 0; i < b; ++i)
        for (int j = 0; j < b; ++j) v += std::pow(r, std::abs(i - j));
      EXPECT_NEAR(correlated_block_factor(b, r), v / b, 1e-10 * v / b) << r << " " << b;
    }
  }
}

TEST(BlockAverage, FewSamplesAreFlaggedNotConverged) {
  EXPECT_FALSE(block_average({1.0, 2.0}).converged);
  EXPECT_FALSE(block_average({}).converged);
}

TEST(WindowCheck, FastFluctuationsGiveARatioNearOne) {
  // 40 windows of 500 samples of an AR(1) series with tau = 5 samples: the
  // windows' errors are right, the ratio is 1 within 1/sqrt(78) ~ 0.11.
  Random rng(29);
  const std::vector<double> x = ar1(std::exp(-1.0 / 5.0), 40 * 500 + 123, rng);
  const WindowCheck c = window_check(x, 123, 500);
  EXPECT_EQ(c.windows, 40u);
  EXPECT_EQ(c.window_samples, 500u);
  EXPECT_NEAR(c.ratio, 1.0, 0.3);
  // The whole is the estimate of the averaged part.
  const Estimate whole = block_average(std::vector<double>(x.begin() + 123, x.end()));
  EXPECT_EQ(c.whole.mean, whole.mean);
  EXPECT_EQ(c.whole.error, whole.error);
}

TEST(WindowCheck, ASlowComponentTheWindowsCannotSeeShowsAsARatioAboveOne) {
  // A fast unit-variance AR(1) (tau = 5) plus a slow one (tau = 2000 samples,
  // four windows) of a third of the standard deviation: a window's mean moves
  // with the slow part, which no 500-sample window resolves. The spread of
  // the window means is about twice their errors.
  Random rng(31);
  const std::size_t n = std::size_t{40} * 500;
  const std::vector<double> fast = ar1(std::exp(-1.0 / 5.0), n, rng);
  const std::vector<double> slow = ar1(std::exp(-1.0 / 2000.0), n, rng);
  std::vector<double> x(n);
  for (std::size_t i = 0; i < n; ++i) x[i] = fast[i] + 0.33 * slow[i];
  const WindowCheck c = window_check(x, 0, 500);
  EXPECT_GT(c.ratio, 1.5);
  // Without the slow part the same fast series checks out.
  EXPECT_NEAR(window_check(fast, 0, 500).ratio, 1.0, 0.3);
}

TEST(WindowCheck, TooFewWindowsOrSamplesAreRefusedWithTheNumbers) {
  const std::vector<double> x(1000, 1.0);
  try {
    window_check(x, 200, 500);
    FAIL() << "one window accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("800 averaged samples hold 1 window(s) of 500"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(window_check(x, 0, 3), std::invalid_argument);
  EXPECT_THROW(window_check(x, 2000, 10), std::invalid_argument);
  // A constant series: zero errors, no ratio (nothing to compare).
  const WindowCheck c = window_check(x, 0, 100);
  EXPECT_EQ(c.sd_of_means, 0.0);
  EXPECT_TRUE(std::isnan(c.ratio));
}

}  // namespace
}  // namespace rodflow::observe
