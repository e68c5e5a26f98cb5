// The threads' load balance (sim/load_balance.hpp): shares follow measured
// speeds, damped and bounded, and the cuts of uniform and weighted work land
// on multiples of 8 at the shares.
#include <gtest/gtest.h>

#include <numeric>
#include <vector>

#include "kernel/load_balance.hpp"

namespace rodflow::balance {
namespace {

double sum(const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0); }

TEST(LoadBalance, SharesMoveHalfwayToTheMeasuredSpeeds) {
  // Thread 1 took twice as long for the same share: speeds 1 : 0.5, so the
  // balanced shares are 2/3 : 1/3; halfway from 1/2 : 1/2 is 7/12 : 5/12.
  std::vector<double> share = equal_shares(2);
  rebalance(share, {1.0, 2.0});
  EXPECT_NEAR(share[0], 7.0 / 12.0, 1e-15);
  EXPECT_NEAR(share[1], 5.0 / 12.0, 1e-15);
  EXPECT_NEAR(sum(share), 1.0, 1e-15);
  // Repeated with times that follow the work, the shares converge to the
  // speeds (thread 1 half as fast).
  for (int k = 0; k < 60; ++k) rebalance(share, {share[0] / 1.0, share[1] / 0.5});
  EXPECT_NEAR(share[0], 2.0 / 3.0, 1e-9);
  EXPECT_NEAR(share[1], 1.0 / 3.0, 1e-9);
}

TEST(LoadBalance, OneUpdateMovesAShareByAtMostTheLimit) {
  // A thread that was descheduled (a hundred times slower once) keeps at
  // least share / kMaxChange before the shares are normalised again.
  std::vector<double> share = equal_shares(3);
  rebalance(share, {1.0, 1.0, 100.0});
  EXPECT_NEAR(sum(share), 1.0, 1e-15);
  const double lowest = (1.0 / 3.0) / kMaxChange;
  const double norm = 2.0 * 0.5 * (1.0 / 3.0 + 100.0 / 201.0) + lowest;
  EXPECT_NEAR(share[2], lowest / norm, 1e-12);
  EXPECT_GT(share[2], 0.2);
}

TEST(LoadBalance, NothingMeasuredLeavesTheShares) {
  std::vector<double> share{0.3, 0.7};
  rebalance(share, {0.0, 1.0});
  EXPECT_EQ(share, (std::vector<double>{0.3, 0.7}));
  rebalance(share, {1.0});  // wrong size
  EXPECT_EQ(share, (std::vector<double>{0.3, 0.7}));
  std::vector<double> one{1.0};
  rebalance(one, {2.0});
  EXPECT_EQ(one, std::vector<double>{1.0});
}

TEST(LoadBalance, UniformCutsAreMultiplesOfEightAtTheShares) {
  const std::vector<double> share{0.25, 0.5, 0.25};
  EXPECT_EQ(cut(1000, share, 0), 0u);
  EXPECT_EQ(cut(1000, share, 1), 248u);  // 250 rounded down to a multiple of 8
  EXPECT_EQ(cut(1000, share, 2), 744u);  // 750
  EXPECT_EQ(cut(1000, share, 3), 1000u);
  EXPECT_EQ(cut(5, share, 1), 0u);  // fewer particles than a SIMD group
  EXPECT_EQ(cut(5, share, 3), 5u);
}

TEST(LoadBalance, WeightedCutsFollowTheCumulativeCost) {
  // 64 items: the first 32 cost 3 each, the rest 1: total 128; half of the
  // cost is reached at item 22 (66 >= 64), rounded down to 16.
  std::vector<double> cumulative(65, 0.0);
  for (std::size_t i = 0; i < 64; ++i) cumulative[i + 1] = cumulative[i] + (i < 32 ? 3.0 : 1.0);
  const std::vector<double> half{0.5, 0.5};
  EXPECT_EQ(weighted_cut(cumulative, half, 0), 0u);
  EXPECT_EQ(weighted_cut(cumulative, half, 1), 16u);
  EXPECT_EQ(weighted_cut(cumulative, half, 2), 64u);
  // Cuts never decrease with t.
  const std::vector<double> uneven{0.1, 0.1, 0.7, 0.1};
  std::size_t last = 0;
  for (std::size_t t = 0; t <= uneven.size(); ++t) {
    const std::size_t c = weighted_cut(cumulative, uneven, t);
    EXPECT_GE(c, last);
    last = c;
  }
  EXPECT_EQ(last, 64u);
}

}  // namespace
}  // namespace rodflow::balance
