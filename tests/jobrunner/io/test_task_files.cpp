// The task's files (jobrunner/io/task_files.hpp) through real HDF5 files: a rod
// run checkpointed, restored into a fresh object and finished equals the
// uninterrupted run bit for bit (state, series, theta histogram, velocity
// profile, dissipation map); a checkpoint is bound to its task and refused
// for any other; output.h5 carries its task; OS errors name their reason.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "exec/task_runner.hpp"
#include "io/h5_archive.hpp"
#include "io/params_codec.hpp"
#include "io/task_files.hpp"
#include "sim/shear_run.hpp"

namespace rodflow::jobrunner {
namespace {

namespace fs = std::filesystem;

class TaskFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("rodflow_task_files_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string dir() const { return dir_.string(); }
  fs::path dir_;
};

RunParams rods(std::uint64_t seed = 1) {
  RunParams p;
  p.q = 2.0;
  p.inertial = 0.1;
  p.seed = seed;
  p.particles = 150;
  p.strain_equilibrate = 0.3;
  p.strain_average = 0.4;
  p.sample_strain = 0.02;
  return p;
}

void finish(ShearRun& run) {
  while (!run.done()) run.advance(100000);
}

// Split during averaging (histograms, profile and map partly filled), save
// through HDF5, restore into a fresh object, finish, compare with the whole run.
void check_resume(const RunParams& p, const std::string& dir) {
  ShearRun whole(p);
  finish(whole);

  ShearRun first(p);
  while (first.phase() != Phase::Average) first.advance(1000);
  first.advance(1234);
  ASSERT_FALSE(first.done());
  const CheckpointPaths paths(dir);
  save_checkpoint(paths, first);
  Restored restored = load_checkpoint(paths, p);
  ASSERT_TRUE(restored.run) << restored.problems;
  EXPECT_EQ(restored.from, paths.latest);
  EXPECT_EQ(restored.notes, "");
  ShearRun& resumed = *restored.run;
  EXPECT_EQ(resumed.total_steps(), first.total_steps());
  finish(resumed);

  ASSERT_EQ(whole.total_steps(), resumed.total_steps());
  const auto& pa = whole.simulation().particles();
  const auto& pb = resumed.simulation().particles();
  ASSERT_EQ(pa.size(), pb.size());
  for (std::size_t i = 0; i < pa.size(); ++i) {
    ASSERT_EQ(pa.x[i], pb.x[i]) << i;
    ASSERT_EQ(pa.v[i], pb.v[i]) << i;
    ASSERT_EQ(pa.ang_mom[i], pb.ang_mom[i]) << i;
    ASSERT_EQ(pa.q[i].coeffs(), pb.q[i].coeffs()) << i;
  }
  EXPECT_EQ(whole.simulation().box().ly, resumed.simulation().box().ly);
  EXPECT_EQ(whole.simulation().box().offset, resumed.simulation().box().offset);
  EXPECT_EQ(whole.series().columns, resumed.series().columns);
  const RunResult ra = whole.result(), rb = resumed.result();
  ASSERT_EQ(ra.estimates.size(), rb.estimates.size());
  for (std::size_t k = 0; k < ra.estimates.size(); ++k) {
    EXPECT_EQ(ra.estimates[k].value.mean, rb.estimates[k].value.mean) << ra.estimates[k].name;
    EXPECT_EQ(ra.estimates[k].value.error, rb.estimates[k].value.error) << ra.estimates[k].name;
  }
  ASSERT_FALSE(ra.theta_pdf.empty());
  EXPECT_EQ(ra.theta_pdf, rb.theta_pdf);
  ASSERT_FALSE(ra.profile_vx.empty());
  EXPECT_EQ(ra.profile_vx, rb.profile_vx);
  if (p.dissipation_map == DissipationMapMode::On) {
    const auto power = whole.dissipation_map().power_density();
    double total = 0.0;
    for (double w : power) total += w;
    EXPECT_GT(total, 0.0);  // the map has samples from before and after the split
    EXPECT_EQ(power, resumed.dissipation_map().power_density());
    EXPECT_EQ(whole.dissipation_map().contact_density(),
              resumed.dissipation_map().contact_density());
  }
  if (p.snapshot_strain > 0.0) {
    // Frames from before the split come from the checkpoint, later ones from
    // the resumed run: all equal the uninterrupted run's.
    const Snapshots& sa = whole.snapshots();
    const Snapshots& sb = resumed.snapshots();
    ASSERT_GT(sa.frames(), 2u);
    EXPECT_EQ(sa.strain, sb.strain);
    EXPECT_EQ(sa.time, sb.time);
    EXPECT_EQ(sa.box, sb.box);
    EXPECT_EQ(sa.positions, sb.positions);
    EXPECT_EQ(sa.orientations, sb.orientations);
    EXPECT_EQ(sa.axes, sb.axes);
    EXPECT_EQ(sa.radius, sb.radius);
    EXPECT_EQ(sa.half_length, sb.half_length);
  }
}

TEST_F(TaskFiles, RodsResumeThroughHdf5IsBitIdentical) { check_resume(rods(), dir()); }

TEST_F(TaskFiles, RodsWithDissipationMapResumeThroughHdf5IsBitIdentical) {
  RunParams p = rods();
  p.dissipation_map = DissipationMapMode::On;
  check_resume(p, dir());
}

TEST_F(TaskFiles, RodsWithSnapshotsResumeThroughHdf5IsBitIdentical) {
  RunParams p = rods();
  p.snapshot_strain = 0.1;  // frames at strain 0, 0.1, ..., the split after 0.3
  check_resume(p, dir());
}

TEST_F(TaskFiles, CheckpointOfAnotherTaskIsRefused) {
  ShearRun a(rods(1));
  a.advance(500);
  const CheckpointPaths paths(dir());
  save_checkpoint(paths, a);
  const RunParams other = rods(2);  // same task id elsewhere, another seed
  Restored r = load_checkpoint(paths, other);
  EXPECT_FALSE(r.run);
  ASSERT_EQ(r.foreign.size(), 1u);
  EXPECT_EQ(r.foreign[0].file, paths.latest);
  EXPECT_EQ(r.foreign[0].stored_hash, params_hash(rods(1)));
  const std::string expected =
      "checkpoint " + paths.latest + " belongs to another task: task hash " + params_hash(rods(1)) +
      ", this task's is " + params_hash(other) + " (seed: 1 in the file, 2 here)";
  EXPECT_NE(r.problems.find(expected), std::string::npos) << r.problems;
  // Its own task still resumes from it.
  EXPECT_TRUE(load_checkpoint(paths, rods(1)).run);
}

TEST_F(TaskFiles, SetAsideKeepsTheForeignFileUnderItsHash) {
  ShearRun a(rods(1));
  a.advance(200);
  const CheckpointPaths paths(dir());
  save_checkpoint(paths, a);
  Restored r = load_checkpoint(paths, rods(2));
  set_aside(r.foreign);
  EXPECT_FALSE(fs::exists(paths.latest));
  const std::string kept = paths.latest + ".task-" + params_hash(rods(1));
  ASSERT_TRUE(fs::exists(kept));
  // Still a valid checkpoint of task A.
  H5Archive ar(kept, true);
  ShearRun back(rods(1));
  EXPECT_EQ(checkpoint_task(ar, rods(1), back), "");
  EXPECT_NO_THROW(ar.finish());
  EXPECT_EQ(back.total_steps(), a.total_steps());
}

// A checkpoint written before task binding: the run's state alone, as
// rodflow wrote it until now.
void write_unbound(const std::string& path, ShearRun& run) {
  H5Archive ar(path, false);
  run.checkpoint(ar);
  ar.finish();
}

TEST_F(TaskFiles, UnboundCheckpointLoadsOnlyIntoTheTaskItFits) {
  ShearRun a(rods(1));
  a.advance(700);
  const CheckpointPaths paths(dir());
  write_unbound(paths.latest, a);

  Restored own = load_checkpoint(paths, rods(1));
  ASSERT_TRUE(own.run) << own.problems;
  EXPECT_EQ(own.run->total_steps(), a.total_steps());
  EXPECT_NE(own.notes.find("has no task binding"), std::string::npos) << own.notes;
  EXPECT_NE(own.notes.find(params_hash(rods(1))), std::string::npos) << own.notes;

  Restored other = load_checkpoint(paths, rods(2));
  EXPECT_FALSE(other.run);
  ASSERT_EQ(other.foreign.size(), 1u);
  EXPECT_EQ(other.foreign[0].stored_hash, "");
  EXPECT_NE(other.problems.find("task hash unknown (written before task binding)"),
            std::string::npos)
      << other.problems;
  EXPECT_NE(other.problems.find("run/rng_0"), std::string::npos) << other.problems;

  RunParams faster = rods(1);  // another shear rate: same packing, other run
  faster.inertial = 0.05;
  Restored rate = load_checkpoint(paths, faster);
  EXPECT_FALSE(rate.run);
  EXPECT_NE(rate.problems.find("run/gamma_dot"), std::string::npos) << rate.problems;

  // A bound checkpoint written on top is read as bound (no note).
  save_checkpoint(paths, *own.run);
  EXPECT_EQ(load_checkpoint(paths, rods(1)).notes, "");
}

std::string root_attribute(const std::string& file, const std::string& name) {
  H5File f(file, H5File::Mode::Read);
  H5AttributeId a(H5Aopen(f.id(), name.c_str(), H5P_DEFAULT));
  if (!a.valid()) return "<missing>";
  H5TypeId type(H5Aget_type(a.get()));
  std::string value(H5Tget_size(type.get()), '\0');
  H5Aread(a.get(), type.get(), value.data());
  return value.substr(0, value.find('\0'));
}

TEST_F(TaskFiles, OutputIsBoundToItsTask) {
  RunParams p = rods(3);
  p.strain_equilibrate = 0.05;
  p.strain_average = 0.1;
  ShearRun run(p);
  finish(run);
  const std::string out = dir() + "/output.h5";
  write_output(out, run, run.result());
  EXPECT_EQ(root_attribute(out, "params_hash"), params_hash(p));
  EXPECT_EQ(root_attribute(out, "params_json"), to_json(p));
  EXPECT_FALSE(fs::exists(out + ".tmp"));
}

std::string attribute_of(const std::string& file, const std::string& object,
                         const std::string& name) {
  H5File f(file, H5File::Mode::Read);
  H5AttributeId a(H5Aopen_by_name(f.id(), object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT));
  if (!a.valid()) return "<missing>";
  H5TypeId type(H5Aget_type(a.get()));
  std::string value(H5Tget_size(type.get()), '\0');
  H5Aread(a.get(), type.get(), value.data());
  return value.substr(0, value.find('\0'));
}

TEST_F(TaskFiles, SnapshotsAreKeptEverySnapshotStrainAndWrittenToOutput) {
  RunParams p = rods(4);
  p.strain_equilibrate = 0.05;
  p.strain_average = 0.1;
  p.sample_strain = 0.01;
  ShearRun off(p);
  finish(off);
  EXPECT_EQ(off.snapshots().frames(), 0u);
  p.snapshot_strain = 0.04;
  ShearRun run(p);
  finish(run);
  // Keeping frames changes nothing else.
  EXPECT_EQ(off.series().columns, run.series().columns);
  const Snapshots& s = run.snapshots();
  const auto n = run.simulation().particles().size();
  // Frame k is the first step at strain >= k S: 0, 0.04, 0.08, 0.12 of 0.15.
  ASSERT_EQ(s.frames(), 4u);
  const RunResult r = run.result();
  const double strain_per_step = r.gamma_dot * r.dt;
  for (std::size_t k = 0; k < s.frames(); ++k) {
    EXPECT_GE(s.strain[k], static_cast<double>(k) * p.snapshot_strain);
    EXPECT_LT(s.strain[k], static_cast<double>(k) * p.snapshot_strain + 1.5 * strain_per_step);
    ASSERT_EQ(s.positions[k].size(), 3 * n);
    ASSERT_EQ(s.orientations[k].size(), 4 * n);
    for (std::size_t i = 0; i < n; ++i) {  // the axis is the quaternion's image of body z
      const Quat q(s.orientations[k][4 * i], s.orientations[k][4 * i + 1],
                   s.orientations[k][4 * i + 2], s.orientations[k][4 * i + 3]);
      const Vec3 u = q * Vec3(0, 0, 1);
      const Vec3 stored(s.axes[k][3 * i], s.axes[k][3 * i + 1], s.axes[k][3 * i + 2]);
      ASSERT_LT((u - stored).norm(), 1e-12) << k << " " << i;
    }
  }
  EXPECT_EQ(s.strain[0], 0.0);
  // The last frame of a run that ends on it would equal the final state; here
  // the box moved on: its offset is the Lees-Edwards shift of that frame.
  EXPECT_GE(s.box[3][3], 0.0);
  EXPECT_LT(s.box[3][3], s.box[3][0]);

  const std::string out = dir() + "/output.h5";
  write_output(out, run, r);
  H5File f(out, H5File::Mode::Read);
  EXPECT_EQ(h5_dims(f.id(), "snapshots/positions"), (std::vector<hsize_t>{4, n, 3}));
  EXPECT_EQ(h5_dims(f.id(), "snapshots/orientations"), (std::vector<hsize_t>{4, n, 4}));
  EXPECT_EQ(h5_dims(f.id(), "snapshots/box"), (std::vector<hsize_t>{4, 4}));
  std::vector<double> all(4 * n * 3), frame2(n * 3);
  h5_read(f.id(), "snapshots/positions", H5T_NATIVE_DOUBLE, all.data());
  h5_read(f.id(), "snapshots/frames/2/positions", H5T_NATIVE_DOUBLE, frame2.data());
  EXPECT_EQ(std::vector<double>(all.begin() + 2 * n * 3, all.begin() + 3 * n * 3), s.positions[2]);
  EXPECT_EQ(frame2, s.positions[2]);  // the per-frame view is that row
  f.close();
  for (const char* name :
       {"snapshots/strain", "snapshots/time", "snapshots/box", "snapshots/positions",
        "snapshots/orientations", "snapshots/axes", "snapshots/radius", "snapshots/length"})
    EXPECT_NE(attribute_of(out, name, "units"), "<missing>") << name;
  EXPECT_EQ(attribute_of(out, "snapshots/positions", "units"), "d (mean diameter)");

  // Off: no group at all.
  write_output(out, off, off.result());
  H5File g(out, H5File::Mode::Read);
  EXPECT_FALSE(h5_exists(g.id(), "snapshots"));
}

TEST_F(TaskFiles, FileErrorsCarryTheOsReason) {
  const std::string missing_dir = dir() + "/no-such-dir/checkpoint.h5";
  try {
    H5Archive ar(missing_dir, false);
    ShearRun run(rods());
    checkpoint_task(ar, rods(), run);
    ar.finish();
    FAIL() << "wrote into a missing directory";
  } catch (const CheckpointError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("cannot create HDF5 file " + missing_dir, 0), 0u)
        << e.what();
    EXPECT_NE(std::string(e.what()).find(": No such file or directory"), std::string::npos)
        << e.what();
  }
  try {
    H5File f(dir() + "/absent.h5", H5File::Mode::Read);
    FAIL() << "opened a missing file";
  } catch (const CheckpointError& e) {
    EXPECT_EQ(std::string(e.what()),
              "cannot open HDF5 file " + dir() + "/absent.h5: No such file or directory");
  }
}

// What the runner hands its backend at the end.
class RecordingBackend final : public TaskBackend {
 public:
  bool heartbeat(const Progress&) override { return true; }
  bool checkpointed(const std::string&, std::uint64_t) override { return true; }
  bool complete(const TaskRecord& r) override {
    cpu_seconds = r.cpu_seconds;
    cpu_estimated = r.cpu_estimated;
    resumed_from = r.resumed_from_step;
    return true;
  }
  void fail(const std::string& why, FailureKind) override { failed = why; }
  void release(int, std::uint64_t) override {}
  double cpu_seconds = -1.0;
  bool cpu_estimated = false;
  std::uint64_t resumed_from = 0;
  std::string failed;
};

TEST_F(TaskFiles, ResumedTaskCountsTheCpuRecordedBesideItsCheckpoint) {
  // A checkpoint at step S with "S 1000" in checkpoint.cpu: the resumed run's
  // CPU is those 1000 s plus this attempt's, not this attempt's alone.
  const RunParams p = rods();
  ShearRun first(p);
  first.advance(3000);
  const CheckpointPaths paths(dir());
  save_checkpoint(paths, first);
  {
    std::ofstream f(dir() + "/checkpoint.cpu");
    f << first.total_steps() << " 1000\n";
  }
  RunnerSettings s;
  s.dir = dir();
  RecordingBackend recorded;
  ASSERT_EQ(run_task(p, s, recorded), TaskOutcome::Done) << recorded.failed;
  EXPECT_EQ(recorded.resumed_from, first.total_steps());
  EXPECT_FALSE(recorded.cpu_estimated);
  EXPECT_GT(recorded.cpu_seconds, 1000.0);
  EXPECT_LT(recorded.cpu_seconds, 1000.0 + 600.0);  // this small attempt: seconds, not minutes

  // A record of another step (or none) is not this checkpoint's: the earlier
  // part is estimated from this attempt's CPU per step and flagged.
  ShearRun again(p);
  again.advance(3000);
  const std::string other = dir() + "/other";
  const CheckpointPaths other_paths(other);
  save_checkpoint(other_paths, again);
  {
    std::ofstream f(other + "/checkpoint.cpu");
    f << again.total_steps() + 1 << " 1000\n";
  }
  RunnerSettings t;
  t.dir = other;
  RecordingBackend estimated;
  ASSERT_EQ(run_task(p, t, estimated), TaskOutcome::Done) << estimated.failed;
  EXPECT_TRUE(estimated.cpu_estimated);
  EXPECT_LT(estimated.cpu_seconds, 1000.0);
}

// The order of the runner's last calls: the final heartbeat comes right
// before the output and the final checkpoint are written (a fresh lease for
// their HDF5 writes and fsync, and no writing by a worker whose task was
// taken over), and the result is stored after them.
class OrderBackend final : public TaskBackend {
 public:
  OrderBackend(std::string output, std::string checkpoint)
      : output_(std::move(output)), checkpoint_(std::move(checkpoint)) {}
  bool heartbeat(const Progress&) override {
    events.push_back(files() ? "beat, files written" : "beat");
    return true;
  }
  bool checkpointed(const std::string&, std::uint64_t) override { return true; }
  bool complete(const TaskRecord&) override {
    events.push_back(files() ? "complete, files written" : "complete");
    return true;
  }
  void fail(const std::string& why, FailureKind) override { events.push_back("fail: " + why); }
  void release(int, std::uint64_t) override { events.push_back("release"); }
  std::vector<std::string> events;

 private:
  bool files() const {
    return std::filesystem::exists(output_) && std::filesystem::exists(checkpoint_);
  }
  std::string output_, checkpoint_;
};

TEST_F(TaskFiles, LastHeartbeatComesRightBeforeTheFinalFilesAndTheResultAfterThem) {
  RunnerSettings s;
  s.dir = dir();
  s.output_file = dir() + "/output.h5";
  OrderBackend order(s.output_file, CheckpointPaths(dir()).latest);
  ASSERT_EQ(run_task(rods(), s, order), TaskOutcome::Done);
  ASSERT_GE(order.events.size(), 2u);
  EXPECT_EQ(order.events.back(), "complete, files written");
  EXPECT_EQ(order.events[order.events.size() - 2], "beat");  // before the files
  // A lost lease at that heartbeat: no result, and no files written.
  const std::string other = dir() + "/taken";
  RunnerSettings t;
  t.dir = other;
  t.output_file = other + "/output.h5";
  struct Lost final : TaskBackend {
    bool heartbeat(const Progress&) override { return false; }
    bool checkpointed(const std::string&, std::uint64_t) override { return true; }
    bool complete(const TaskRecord&) override {
      completed = true;
      return true;
    }
    void fail(const std::string&, FailureKind) override {}
    void release(int, std::uint64_t) override {}
    bool completed = false;
  } lost;
  EXPECT_EQ(run_task(rods(), t, lost), TaskOutcome::LostLease);
  EXPECT_FALSE(lost.completed);
  EXPECT_FALSE(std::filesystem::exists(t.output_file));
  EXPECT_FALSE(std::filesystem::exists(CheckpointPaths(other).latest));
}
}  // namespace
}  // namespace rodflow::jobrunner
