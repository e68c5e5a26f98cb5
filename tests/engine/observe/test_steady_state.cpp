// The MSER truncation rule on series whose transient is known.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "observe/steady_state.hpp"

namespace rodflow::observe {
namespace {

// AR(1) noise of unit variance and correlation time tau samples, plus
// base(i).
template <class F>
std::vector<double> series(std::size_t n, double tau, unsigned seed, F base) {
  std::mt19937_64 gen(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  const double a = std::exp(-1.0 / tau), s = std::sqrt(1.0 - a * a);
  std::vector<double> x(n);
  double e = g(gen);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = base(i) + e;
    e = a * e + s * g(gen);
  }
  return x;
}

TEST(SteadyState, StationaryNoiseIsSteadyWithLittleCut) {
  int steady = 0;
  double cut = 0.0;
  for (unsigned seed = 0; seed < 50; ++seed) {
    const auto x = series(2000, 5.0, seed, [](std::size_t) { return 3.0; });
    const auto t = mser_truncation(x);
    steady += t.steady ? 1 : 0;
    cut += static_cast<double>(t.index) / 50.0;
  }
  EXPECT_GE(steady, 45);       // boundary minima by chance are rare
  EXPECT_LT(cut, 0.1 * 2000);  // on average a small part is cut
}

TEST(SteadyState, FindsTheEndOfAnExponentialTransient) {
  // Relaxation of 8 noise amplitudes with decay length 100 samples: the
  // transient is below the noise after ~200 samples.
  // The drift check may still see the tail of the transient in a few
  // (a later, longer look then passes): most must be steady.
  int steady = 0;
  for (unsigned seed = 0; seed < 20; ++seed) {
    const auto x =
        series(3000, 5.0, seed, [](std::size_t i) { return 8.0 * std::exp(-double(i) / 100.0); });
    const auto t = mser_truncation(x);
    steady += t.steady ? 1 : 0;
    EXPECT_GT(t.index, 120u) << seed;   // the visible part of the transient is cut
    EXPECT_LT(t.index, 1000u) << seed;  // not much stationary data is thrown away
  }
  EXPECT_GE(steady, 17);
}

TEST(SteadyState, ADriftThroughoutIsNotSteady) {
  // 10 noise amplitudes over the series: MSER alone often calls it steady,
  // the drift check must not.
  for (unsigned seed = 0; seed < 20; ++seed) {
    const auto x = series(2000, 5.0, seed, [](std::size_t i) { return 0.005 * double(i); });
    const auto t = mser_truncation(x);
    EXPECT_FALSE(t.steady) << seed << ": drift z " << t.drift_z;
  }
}

TEST(SteadyState, TooFewSamplesAreNotSteady) {
  const std::vector<double> x(99, 1.0);  // 19 batches of 5 < 20
  EXPECT_FALSE(mser_truncation(x).steady);
  EXPECT_FALSE(mser_truncation({}).steady);
}

TEST(SteadyState, ConstantSeriesIsSteadyFromTheStart) {
  const std::vector<double> x(500, 0.6);
  const auto t = mser_truncation(x);
  EXPECT_TRUE(t.steady);
  EXPECT_EQ(t.index, 0u);
}

TEST(SteadyState, LargeOffsetDoesNotLoseThePrecision) {
  // phi-like: a mean of 0.64 with fluctuations of 1e-5 and a step of 6e-5.
  auto x = series(2000, 3.0, 7, [](std::size_t i) { return i < 400 ? 6.0 : 0.0; });
  for (auto& v : x) v = 0.64 + 1e-5 * v;
  const auto t = mser_truncation(x);
  EXPECT_TRUE(t.steady);
  EXPECT_GE(t.index, 400u);
  EXPECT_LT(t.index, 450u);
}

}  // namespace
}  // namespace rodflow::observe
