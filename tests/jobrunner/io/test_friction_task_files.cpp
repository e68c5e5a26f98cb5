// A frictional run's checkpoint through the task's real HDF5 files
// (jobrunner/io/task_files.hpp): saved during averaging, restored into a
// fresh object from the same parameters and finished, it equals the
// uninterrupted run bit for bit, the contact history included
// (docs/physics.md#friction), for spinning spheres and for Q = 2 rods (with
// the dissipation map, whose tangential part is checkpointed too).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "io/task_files.hpp"
#include "sim/shear_run.hpp"

namespace rodflow::jobrunner {
namespace {

namespace fs = std::filesystem;

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

void finish(ShearRun& run) {
  while (!run.done()) run.advance(100000);
}

class FrictionTaskFiles : public ::testing::TestWithParam<double> {
 protected:
  void SetUp() override {
    dir_ =
        fs::temp_directory_path() / ("rodflow_friction_task_files_" + std::to_string(::getpid()) +
                                     "_" + std::to_string(static_cast<int>(10 * GetParam())));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_P(FrictionTaskFiles, ResumeThroughHdf5IsBitIdentical) {
  RunParams p;
  p.q = GetParam();
  p.inertial = 0.1;
  p.particles = 150;
  p.strain_equilibrate = 0.3;
  p.strain_average = 0.3;
  p.sample_strain = 0.02;
  p.friction = 0.4;
  p.tangential_stiffness = 0.3;  // not the defaults: they must come back too
  p.tangential_damping = 0.7;
  if (p.q > 1.0) p.dissipation_map = DissipationMapMode::On;
  ShearRun whole(p);
  finish(whole);

  ShearRun first(p);
  while (first.phase() != Phase::Average) first.advance(1000);
  first.advance(1234);
  ASSERT_FALSE(first.done());
  const CheckpointPaths paths(dir_.string());
  save_checkpoint(paths, first);
  Restored restored = load_checkpoint(paths, p);
  ASSERT_TRUE(restored.run) << restored.problems;
  ShearRun& resumed = *restored.run;
  EXPECT_TRUE(resumed.simulation().frictional());
  EXPECT_EQ(resumed.simulation().friction_params().stiffness,
            first.simulation().friction_params().stiffness);
  EXPECT_TRUE(
      same_bits(resumed.simulation().contact_history().x, first.simulation().contact_history().x));
  finish(resumed);

  ASSERT_EQ(whole.total_steps(), resumed.total_steps());
  const Simulation& a = whole.simulation();
  const Simulation& b = resumed.simulation();
  EXPECT_TRUE(same_bits(a.particles().x, b.particles().x));
  EXPECT_TRUE(same_bits(a.particles().v, b.particles().v));
  EXPECT_TRUE(same_bits(a.particles().ang_mom, b.particles().ang_mom));
  EXPECT_TRUE(same_bits(a.contact_history().x, b.contact_history().x));
  EXPECT_TRUE(same_bits(a.contact_history().y, b.contact_history().y));
  EXPECT_TRUE(same_bits(a.contact_history().z, b.contact_history().z));
  EXPECT_EQ(whole.series().columns, resumed.series().columns);
  const RunResult ra = whole.result(), rb = resumed.result();
  for (std::size_t k = 0; k < ra.estimates.size(); ++k)
    EXPECT_EQ(ra.estimates[k].value.mean, rb.estimates[k].value.mean) << ra.estimates[k].name;
  EXPECT_GT(ra.get("mobilisation").mean, 0.0);
  if (p.q > 1.0) {
    ASSERT_TRUE(whole.dissipation_map().tangential());
    EXPECT_TRUE(same_bits(whole.dissipation_map().normal_power_density(),
                          resumed.dissipation_map().normal_power_density()));
    EXPECT_TRUE(same_bits(whole.dissipation_map().tangential_power_density(),
                          resumed.dissipation_map().tangential_power_density()));
    double tangential = 0.0;
    for (double x : whole.dissipation_map().tangential_power_density()) tangential += x;
    EXPECT_GT(tangential, 0.0);
  }
}

INSTANTIATE_TEST_SUITE_P(SpheresAndRods, FrictionTaskFiles, ::testing::Values(1.0, 2.0),
                         [](const ::testing::TestParamInfo<double>& info) {
                           return info.param == 1.0 ? std::string("spheres") : std::string("q2");
                         });

}  // namespace
}  // namespace rodflow::jobrunner
