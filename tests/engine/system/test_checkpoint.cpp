// Exact continuation: a run of 2N steps equals N steps, checkpoint, restore
// into a fresh object, N steps, bit for bit. Uses an in-memory archive with
// the same contract as the HDF5 one (system/archive.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <map>
#include <string>
#include <type_traits>
#include <vector>

#include "sim/shear_run.hpp"
#include "support/memory_archive.hpp"

namespace rodflow {
namespace {

using testing::MemoryArchive;

RunParams params(double q) {
  RunParams p;
  p.q = q;
  p.inertial = 0.1;
  p.particles = 150;
  p.strain_equilibrate = 0.3;
  p.strain_average = 0.4;
  p.sample_strain = 0.02;
  return p;
}

void expect_same(const ShearRun& a, const ShearRun& b) {
  ASSERT_EQ(a.total_steps(), b.total_steps());
  const auto& pa = a.simulation().particles();
  const auto& pb = b.simulation().particles();
  for (std::size_t i = 0; i < pa.size(); ++i) {
    ASSERT_EQ(pa.x[i], pb.x[i]) << i;
    ASSERT_EQ(pa.v[i], pb.v[i]) << i;
    ASSERT_EQ(pa.ang_mom[i], pb.ang_mom[i]) << i;
    ASSERT_EQ(pa.q[i].coeffs(), pb.q[i].coeffs()) << i;
  }
  EXPECT_EQ(a.simulation().box().ly, b.simulation().box().ly);
  EXPECT_EQ(a.simulation().box().offset, b.simulation().box().offset);
  ASSERT_EQ(a.series().columns, b.series().columns);
}

// Split the run at `split` steps (in some phase), restore, finish; compare
// with the uninterrupted run.
void check_split(const RunParams& p, std::uint64_t split) {
  ShearRun whole(p);
  while (!whole.done()) whole.advance(100000);

  ShearRun first(p);
  first.advance(split);
  MemoryArchive ar;
  first.checkpoint(ar);
  ShearRun resumed(p);  // fresh object from the same parameters
  ar.start_loading();
  resumed.checkpoint(ar);
  while (!resumed.done()) resumed.advance(100000);
  expect_same(whole, resumed);
  const auto ra = whole.result(), rb = resumed.result();
  for (std::size_t k = 0; k < ra.estimates.size(); ++k) {
    EXPECT_EQ(ra.estimates[k].value.mean, rb.estimates[k].value.mean);
    EXPECT_EQ(ra.estimates[k].value.error, rb.estimates[k].value.error);
  }
  EXPECT_EQ(ra.stop_reason, rb.stop_reason);
  EXPECT_EQ(ra.strain_steady, rb.strain_steady);
}
void check_split(double q, std::uint64_t split) { check_split(params(q), split); }

TEST(Checkpoint, ResumeDuringPreparationIsBitIdentical) { check_split(1.0, 3001); }
TEST(Checkpoint, ResumeDuringShearIsBitIdenticalSpheres) {
  ShearRun probe(params(1.0));
  while (probe.phase() == Phase::Prepare) probe.advance(1000);
  check_split(1.0, probe.total_steps() + 4567);
}
TEST(Checkpoint, ResumeDuringAveragingIsBitIdenticalRods) {
  ShearRun probe(params(2.0));
  while (probe.phase() != Phase::Average) probe.advance(1000);
  check_split(2.0, probe.total_steps() + 1234);
}

TEST(Checkpoint, ResumeWithAutomaticStoppingIsBitIdentical) {
  RunParams p = params(1.0);
  p.target_error = 0.003;
  p.strain_average = 0.5;
  p.strain_max = 8.0;
  ShearRun probe(p);
  // Split mid-way, after several steady-state checks (every strain 0.5).
  while (!probe.done() && probe.strain() < 2.2) probe.advance(500);
  ASSERT_FALSE(probe.done());
  check_split(p, probe.total_steps() + 777);
}

// Checkpoints written before automatic stopping and the strain-based loop
// (component versions 1) still load, with the old meaning of the new fields.
TEST(Checkpoint, Version1CheckpointsStillLoad) {
  ShearRun run(params(1.0));
  run.advance(4000);
  MemoryArchive ar;
  run.checkpoint(ar);
  int one = 1;
  ar.io("run/version", one);
  ar.io("simulation/version", one);
  ar.start_loading();
  ShearRun other(params(1.0));
  EXPECT_NO_THROW(other.checkpoint(ar));
  EXPECT_EQ(other.simulation().settings().controller_gain, 0.0);
  EXPECT_EQ(other.total_steps(), run.total_steps());
}

// A checkpoint of a build with fewer quantities (the vocabulary grows at
// its end) loads: the missing series get NaN for the samples taken. Any
// other list of series is refused.
TEST(Checkpoint, SeriesOfAnOlderVocabularyAreExtended) {
  RunParams p = params(1.0);
  ShearRun run(p);
  while (run.phase() != Phase::Average) run.advance(2000);
  run.advance(4000);
  ASSERT_GT(run.series().columns[0].size(), 0u);
  MemoryArchive ar;
  run.checkpoint(ar);
  std::vector<std::string> names = run.series().names;
  std::vector<std::vector<double>> columns = run.series().columns;
  names.pop_back();
  columns.pop_back();
  ar.io("series/names", names);
  ar.io("series/columns", columns);
  ar.start_loading();
  ShearRun other(p);
  other.checkpoint(ar);
  ASSERT_EQ(other.series().names, run.series().names);
  for (double v : other.series().columns.back()) EXPECT_TRUE(std::isnan(v));
  EXPECT_EQ(other.series().columns[1], run.series().columns[1]);
  EXPECT_TRUE(std::isnan(other.result().get(run.series().names.back()).mean));

  MemoryArchive bad;
  run.checkpoint(bad);
  std::vector<std::string> renamed = run.series().names;
  renamed[1] = "friction";
  bad.io("series/names", renamed);
  bad.start_loading();
  ShearRun third(p);
  EXPECT_THROW(third.checkpoint(bad), CheckpointError);
}

TEST(Checkpoint, VersionMismatchIsRejected) {
  ShearRun run(params(1.0));
  MemoryArchive ar;
  run.checkpoint(ar);
  int bad = 99;
  ar.io("run/version", bad);
  ar.start_loading();
  ShearRun other(params(1.0));
  EXPECT_THROW(other.checkpoint(ar), CheckpointError);
}

}  // namespace
}  // namespace rodflow
