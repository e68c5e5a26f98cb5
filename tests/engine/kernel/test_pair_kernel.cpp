// The production pair kernel (sim/pair_kernel.hpp) against the one-pair-at-
// a-time reference loop: for every backend the CPU has and for 1, 2 and 3
// threads, a sheared trajectory (Lees-Edwards images, stress control, list
// rebuilds and locality sorts included) equals the reference bit for bit:
// the kernel's direct scatter, and on several threads the gather of the
// particles that two threads' pairs reach.
#include <gtest/gtest.h>

#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "kernel/dispatch.hpp"
#include "sim/shear_run.hpp"
#include "support/bit_compare.hpp"
#include "support/prepared_packing.hpp"

namespace rodflow {
namespace {

using testing::pair_damping;
using testing::pair_damping_changes_forces;
using testing::same_bits;

// A dense sheared packing under stress control, prepared once per Q.
const Simulation& sheared(double q) {
  static std::map<double, Simulation> cache;
  if (auto it = cache.find(q); it != cache.end()) return it->second;
  Simulation sim = testing::prepared_packing(q, 300, 0.1, 0.6);
  StepSettings& s = sim.settings_mutable();
  s.control = ShearControl::Stress;
  s.target_pressure = RunParams{}.pressure;
  s.controller_gain = 1.0;
  sim.set_force_backend(ForceBackend::Reference);
  for (int k = 0; k < 500; ++k) sim.step(false);
  return cache.emplace(q, std::move(sim)).first->second;
}

struct Case {
  double q;
  ForceBackend backend;
  int threads;
  bool pair_damping = false;  // each pair's b from its reduced mass (damping_mass = pair)
};

std::string name_of(const ::testing::TestParamInfo<Case>& info) {
  std::string q = info.param.q == 1.0 ? "spheres" : (info.param.q < 1.5 ? "q1_05" : "q2");
  const char* b = info.param.backend == ForceBackend::Scalar ? "scalar" : "avx512";
  return q + "_" + b + "_" + std::to_string(info.param.threads) + "threads" +
         (info.param.pair_damping ? "_pair_damping" : "");
}

class PairKernel : public ::testing::TestWithParam<Case> {};

TEST_P(PairKernel, TrajectoryEqualsTheReferenceBitForBit) {
  const Case c = GetParam();
  if (c.backend == ForceBackend::Avx512 && !kernel::available(kernel::Backend::Avx512))
    GTEST_SKIP() << "this CPU has no AVX-512";
  Simulation ref = sheared(c.q), fast = sheared(c.q);
  fast.set_force_backend(c.backend);
  fast.set_threads(c.threads);
  if (c.pair_damping) {
    EXPECT_TRUE(pair_damping_changes_forces(ref));
    ref.set_pair_damping(pair_damping());
    fast.set_pair_damping(pair_damping());
  }
  const auto builds0 = ref.neighbor_builds();
  for (int k = 0; k < 3000; ++k) {
    const bool sample = k % 500 == 0;
    ref.step(sample);
    fast.step(sample);
  }
  EXPECT_GT(ref.neighbor_builds(), builds0 + 2) << "the run should rebuild its list";
  if (c.threads > 1) {
    // Both kinds of particle occur: scattered at once, and shared (gathered).
    EXPECT_GT(fast.shared_particles(), 0u);
    EXPECT_LT(fast.shared_particles(), fast.particles().size());
  }
  const auto& a = ref.particles();
  const auto& b = fast.particles();
  EXPECT_TRUE(same_bits(a.x, b.x));
  EXPECT_TRUE(same_bits(a.v, b.v));
  EXPECT_TRUE(same_bits(a.f, b.f));
  EXPECT_TRUE(same_bits(a.torque, b.torque));
  EXPECT_TRUE(same_bits(a.ang_mom, b.ang_mom));
  EXPECT_TRUE(same_bits(a.q, b.q));
  // NOLINTNEXTLINE(bugprone-suspicious-memory-comparison): the same bits is the point
  EXPECT_EQ(std::memcmp(&ref.box().ly, &fast.box().ly, sizeof(double)), 0);
  // NOLINTNEXTLINE(bugprone-suspicious-memory-comparison): the same bits is the point
  EXPECT_EQ(std::memcmp(&ref.box().offset, &fast.box().offset, sizeof(double)), 0);
  EXPECT_EQ(ref.neighbor_builds(), fast.neighbor_builds());
}

std::vector<Case> cases() {
  std::vector<Case> out;
  for (double q : {1.0, 1.05, 2.0})
    for (ForceBackend b : {ForceBackend::Scalar, ForceBackend::Avx512})
      for (int t : {1, 2, 3}) out.push_back({q, b, t});
  // Each pair's dashpot from its reduced mass: the masses travel in the
  // velocity records (spheres' slot 3, rods' slot 6).
  for (double q : {1.0, 2.0})
    for (ForceBackend b : {ForceBackend::Scalar, ForceBackend::Avx512})
      for (int t : {1, 2}) out.push_back({q, b, t, true});
  return out;
}
INSTANTIATE_TEST_SUITE_P(Backends, PairKernel, ::testing::ValuesIn(cases()), name_of);

// Gathering every particle's sums from stored per-pair results (the
// benchmarks' comparison, Simulation::set_gather_all) gives the same bits.
TEST(PairKernelThreads, GatheringEveryParticleKeepsTheBits) {
  for (int threads : {1, 2}) {
    Simulation ref = sheared(1.05), fast = sheared(1.05);
    fast.set_force_backend(ForceBackend::Auto);
    fast.set_threads(threads);
    fast.set_gather_all(true);
    for (int k = 0; k < 1500; ++k) {
      ref.step(k % 700 == 0);
      fast.step(k % 700 == 0);
    }
    EXPECT_GT(fast.shared_particles(), fast.particles().size() / 2) << threads << " threads";
    EXPECT_TRUE(same_bits(ref.particles().x, fast.particles().x)) << threads << " threads";
    EXPECT_TRUE(same_bits(ref.particles().ang_mom, fast.particles().ang_mom)) << threads;
  }
}

// The fused step packs the kernel's records during the drift, before the
// list check, on one thread as on several; a rebuild that sorts the
// particles (here every build) must pack them again. The trajectory still
// equals the reference's.
TEST(PairKernelThreads, LocalitySortsInsideTheThreadedStepKeepTheBits) {
  for (int threads : {1, 2}) {
    Simulation ref = sheared(2.0), fast = sheared(2.0);
    ref.settings_mutable().sort_interval = 1;
    fast.settings_mutable().sort_interval = 1;
    fast.set_force_backend(ForceBackend::Auto);
    fast.set_threads(threads);
    const auto builds0 = ref.neighbor_builds();
    for (int k = 0; k < 2000; ++k) {
      ref.step(k % 700 == 0);
      fast.step(k % 700 == 0);
    }
    ASSERT_GT(ref.neighbor_builds(), builds0 + 2) << "the run should rebuild (and sort)";
    EXPECT_TRUE(same_bits(ref.particles().x, fast.particles().x)) << threads << " threads";
    EXPECT_TRUE(same_bits(ref.particles().v, fast.particles().v)) << threads << " threads";
    EXPECT_TRUE(same_bits(ref.particles().ang_mom, fast.particles().ang_mom)) << threads;
    EXPECT_TRUE(same_bits(ref.particles().q, fast.particles().q)) << threads << " threads";
  }
}

// The threads' split of the work follows the measured time (load_balance.hpp);
// any split gives the same bits. Fixed, lopsided shares on 2 and 3 threads.
TEST(PairKernelThreads, AnySplitOfTheWorkKeepsTheBits) {
  for (const std::vector<double>& shares :
       {std::vector<double>{0.2, 0.8}, std::vector<double>{0.85, 0.15},
        std::vector<double>{0.5, 0.1, 0.4}}) {
    for (double q : {1.0, 2.0}) {
      Simulation ref = sheared(q), fast = sheared(q);
      fast.set_force_backend(ForceBackend::Auto);
      fast.set_threads(static_cast<int>(shares.size()));
      fast.set_thread_shares(shares);
      for (int k = 0; k < 1500; ++k) {
        ref.step(k % 700 == 0);
        fast.step(k % 700 == 0);
      }
      const std::string what = std::to_string(shares.size()) + " threads, first share " +
                               std::to_string(shares[0]) + ", Q = " + std::to_string(q);
      EXPECT_GT(fast.shared_particles(), 0u) << what;
      EXPECT_TRUE(same_bits(ref.particles().x, fast.particles().x)) << what;
      EXPECT_TRUE(same_bits(ref.particles().v, fast.particles().v)) << what;
      EXPECT_TRUE(same_bits(ref.particles().ang_mom, fast.particles().ang_mom)) << what;
      // NOLINTNEXTLINE(bugprone-suspicious-memory-comparison): the same bits is the point
      EXPECT_EQ(std::memcmp(&ref.box().ly, &fast.box().ly, sizeof(double)), 0) << what;
    }
  }
}

TEST(PairKernelThreads, BadSharesAreRefusedWithTheValue) {
  Simulation sim = sheared(1.0);
  sim.set_threads(2);
  try {
    sim.set_thread_shares({0.5, -0.1});
    FAIL() << "expected a refusal";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("-0.1"), std::string::npos) << e.what();
  }
  sim.set_threads(3);
  try {
    sim.set_thread_shares({0.5, 0.5});
    FAIL() << "expected a refusal";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("2 thread shares"), std::string::npos) << e.what();
  }
}

TEST(PairKernelChoice, UnavailableBackendIsRefusedWithItsName) {
  Simulation sim = sheared(1.0);
  if (kernel::available(kernel::Backend::Avx512)) {
    EXPECT_NO_THROW(sim.set_force_backend(ForceBackend::Avx512));
  } else {
    try {
      sim.set_force_backend(ForceBackend::Avx512);
      FAIL() << "expected a refusal";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("avx512"), std::string::npos);
    }
  }
  EXPECT_THROW(sim.set_threads(0), std::invalid_argument);
}

}  // namespace
}  // namespace rodflow
