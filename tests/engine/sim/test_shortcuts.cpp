// Every shortcut of the engine gives the result of its full path:
// observables only on sample steps, the neighbour list rebuilt only when
// needed, the locality sort. (The sphere path against the rod path at
// Q = 1 is in test_collisions and test_conservation; the dissipation map
// on/off in test_dissipation_map.) Speed-ups: rodflow_bench --shortcuts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "sim/shear_run.hpp"
#include "support/prepared_packing.hpp"

namespace rodflow {
namespace {

// A dense sheared packing (volume control, I = 0.1), a few thousand steps
// in; prepared once per Q.
const Simulation& sheared(double q) {
  static std::map<double, Simulation> cache;
  if (auto it = cache.find(q); it != cache.end()) return it->second;
  Simulation sim = testing::prepared_packing(q, 250, 0.1, 0.6);
  for (int k = 0; k < 2000; ++k) sim.step(false);
  return cache.emplace(q, std::move(sim)).first->second;
}

// Largest position difference between two runs of the same particles,
// matched by their (unique, random) radii: the sort permutes the store.
double max_difference(const Simulation& a, const Simulation& b) {
  std::map<double, std::size_t> index_b;
  const auto& pa = a.particles();
  const auto& pb = b.particles();
  for (std::size_t i = 0; i < pb.size(); ++i) index_b[pb.radius[i]] = i;
  EXPECT_EQ(index_b.size(), pb.size()) << "radii not unique";
  double worst = 0.0;
  for (std::size_t i = 0; i < pa.size(); ++i) {
    const std::size_t j = index_b.at(pa.radius[i]);
    worst = std::max(worst, (pa.x[i] - pb.x[j]).norm());
    worst = std::max(worst, (pa.v[i] - pb.v[j]).norm());
  }
  return worst;
}

class Shortcuts : public ::testing::TestWithParam<double> {};

TEST_P(Shortcuts, SampleStepsDoNotChangeTheTrajectory) {
  const Simulation& start = sheared(GetParam());
  Simulation every = start, never = start;
  for (int k = 0; k < 500; ++k) {
    every.step(true);
    never.step(false);
  }
  const auto& a = every.particles();
  const auto& b = never.particles();
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a.x[i], b.x[i]) << i;
    ASSERT_EQ(a.v[i], b.v[i]) << i;
    ASSERT_EQ(a.ang_mom[i], b.ang_mom[i]) << i;
  }
  EXPECT_EQ(every.box().ly, never.box().ly);
}

TEST_P(Shortcuts, OnDemandRebuildEqualsRebuildingEveryStep) {
  const Simulation& start = sheared(GetParam());
  Simulation on_demand = start, every = start;
  every.settings_mutable().rebuild_interval = 1;
  const auto builds0 = on_demand.neighbor_builds();
  for (int k = 0; k < 500; ++k) {
    on_demand.step(false);
    every.step(false);
  }
  EXPECT_LT(on_demand.neighbor_builds() - builds0, 100u) << "the skin should save rebuilds";
  EXPECT_GE(every.neighbor_builds() - builds0, 500u);
  // The same pairs in another order: sums differ in the last bits only.
  EXPECT_LT(max_difference(on_demand, every), 1e-9);
}

TEST_P(Shortcuts, LocalitySortDoesNotChangeThePhysics) {
  const Simulation& start = sheared(GetParam());
  Simulation sorted = start, unsorted = start;
  sorted.settings_mutable().sort_interval = 1;  // sort at every list build
  unsorted.settings_mutable().sort_interval = 0;
  for (int k = 0; k < 500; ++k) {
    sorted.step(false);
    unsorted.step(false);
  }
  EXPECT_LT(max_difference(sorted, unsorted), 1e-9);
}

INSTANTIATE_TEST_SUITE_P(SpheresAndRods, Shortcuts, ::testing::Values(1.0, 2.0));

}  // namespace
}  // namespace rodflow
