// One task driven from its start (or its last checkpoint) to its result: the
// loop shared by `run`, `worker` and `run-task`. What differs between them,
// where progress, checkpoints and the outcome go, is a TaskBackend:
//   run       prints progress to stderr and the result to stdout,
//   worker    writes them to the SQLite queue, fenced by the lease,
//   run-task  writes them to files in the task directory (Slurm).
//
// Wall-time cadence: the runner advances in chunks sized from the measured
// step rate so that one chunk lasts about chunk_seconds (at most a quarter
// of the heartbeat interval, at most 1 s), whatever N is. Heartbeats,
// checkpoints and the stop signal are looked at between chunks, so a
// heartbeat is never later than heartbeat_seconds + one chunk, and a lease
// of two heartbeats never expires under a live task.
#pragma once

#include <spdlog/logger.h>

#include <atomic>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sim/shear_run.hpp"

namespace rodflow::jobrunner {

// Cores for one task at most (--threads, --cpus-per-task).
constexpr int kMaxThreads = 1024;

// Progress of a running task, given to every heartbeat.
struct Progress {
  Phase phase = Phase::Prepare;
  double strain = 0.0, total_strain = 0.0;  // shear strain so far and its target
  std::uint64_t steps = 0;                  // total steps of the run
  double particle_steps_per_second = 0.0;   // since the previous heartbeat
  double eta_seconds = 0.0;                 // NaN while preparing
  double fraction = 0.0;                    // strain / total_strain
  std::string text;                         // the one-line summary of the above
};

// A finished task, as every backend records it.
struct TaskRecord {
  const RunParams* params = nullptr;
  const ShearRun* run = nullptr;  // the finished run (final state, map)
  RunResult result;
  double wall_seconds = 0.0;        // this attempt, from the runner's start
  double shear_wall_seconds = 0.0;  // this attempt's shear phase
  // CPU of the run, the whole process: this attempt plus the attempts before
  // it up to the checkpoint it resumed from (kept beside the checkpoint in
  // checkpoint.cpu). Where that record is missing (a checkpoint written by an
  // older version) the earlier part is estimated from this attempt's CPU per
  // step, and cpu_estimated says so.
  double cpu_seconds = 0.0;
  bool cpu_estimated = false;
  std::uint64_t steps_this_attempt = 0;
  std::uint64_t resumed_from_step = 0;  // 0: a fresh start
};

// Why a task failed. The first three are deterministic: the same task fails
// the same way again, so it is not retried.
enum class FailureKind { BadParameters, BlowUp, Preparation, Other };
bool deterministic(FailureKind k) noexcept;

class TaskBackend {
 public:
  virtual ~TaskBackend() = default;
  // Every heartbeat_seconds of wall time, and once when the run is done.
  // false: the task is no longer ours (cancelled, reclaimed): drop it.
  virtual bool heartbeat(const Progress& p) = 0;
  // A checkpoint of `step` is durable at `path`. false: drop the task.
  virtual bool checkpointed(const std::string& path, std::uint64_t step) = 0;
  // The result; output.h5 and the final checkpoint are written. false: the
  // result could not be recorded because the task is no longer ours.
  virtual bool complete(const TaskRecord& r) = 0;
  virtual void fail(const std::string& why, FailureKind kind) = 0;
  // A stop signal arrived; the checkpoint of `step` is written (and reported
  // by checkpointed): hand the task back.
  virtual void release(int signal, std::uint64_t step) = 0;
};

// Where a task warm-starts from: the final checkpoint of its parent.
struct WarmStart {
  std::string dir;   // the parent's task directory
  RunParams params;  // the parent's parameters
  std::string name;  // for messages ("task 3")
  // The parent is done, possibly elsewhere (its result imported from
  // committed campaign data): if its final state is not in `dir`, it is
  // recomputed there first (a run is deterministic: the parent's own
  // parameters, warm-started in turn from its own parent, `parent`), and the
  // child starts from that state, never from a fresh packing. The
  // recomputation is checkpointed in `dir` (a kill resumes it), heartbeats
  // go to the child's lease, and its mu is held against recorded_mu (the
  // parent's recorded mean; NaN: none recorded): equal bits say the state is
  // the recorded parent's, a difference (a result of another build) is
  // logged with both values.
  bool recompute_if_missing = false;
  double recorded_mu = std::numeric_limits<double>::quiet_NaN();
  std::shared_ptr<const WarmStart> parent;  // the parent's own warm start, if it had one
};

struct RunnerSettings {
  std::string dir;          // task directory (checkpoints); empty: no checkpoints at all
  std::string output_file;  // output.h5 to write at the end; empty: none
  double checkpoint_seconds = std::numeric_limits<double>::infinity();  // wall time between
  double heartbeat_seconds = 10.0;
  int threads = 1;
  std::optional<WarmStart> warm_start;     // used on a fresh start only
  const std::atomic<int>* stop = nullptr;  // non-zero: checkpoint, release, stop
  std::shared_ptr<spdlog::logger> log;     // may be null
  std::string name = "task";               // for log lines
};

enum class TaskOutcome { Done, Released, LostLease, Failed };

// Runs the task: resumes from the newest checkpoint in settings.dir that
// verifies (else starts fresh, warm-started if asked), advances by wall-time
// chunks, heartbeats, checkpoints, and on a stop signal checkpoints and
// releases. Every error ends in backend.fail (never throws for the task's
// own errors).
TaskOutcome run_task(const RunParams& params, const RunnerSettings& settings, TaskBackend& backend);

// Next chunk size: aims at target_seconds from the last chunk's steps and
// wall time, growing at most twofold, at least 1 step.
std::uint64_t next_chunk(std::uint64_t last_steps, double last_seconds, double target_seconds);

// "1h02m03s"; "?" for a negative or non-finite time.
std::string format_eta(double seconds);

// CPU seconds of the whole process.
double process_cpu_seconds();

// Settings outside the validated range (see scripts/stress_test.sh): what
// run, worker and run-task warn about before a task starts.
std::vector<std::string> stability_warnings(const RunParams& p);

}  // namespace rodflow::jobrunner
