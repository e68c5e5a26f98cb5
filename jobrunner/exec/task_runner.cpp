#include "exec/task_runner.hpp"

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>

#include "io/task_files.hpp"

namespace rodflow::jobrunner {

namespace fs = std::filesystem;

namespace {

double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// The longest a chunk may last: signals are answered within it, and the
// shear phase is timed from its start to within it.
constexpr double kMaxChunkSeconds = 1.0;
constexpr std::uint64_t kMaxChunkSteps = 1u << 22;

Progress progress_of(const ShearRun& run, const RunParams& p, double steps_per_second) {
  Progress g;
  g.phase = run.phase();
  g.strain = run.strain();
  g.total_strain = run.total_strain();
  g.steps = run.total_steps();
  g.particle_steps_per_second = steps_per_second * static_cast<double>(p.particles);
  g.eta_seconds = run.phase() == Phase::Prepare || steps_per_second <= 0
                      ? NAN
                      : static_cast<double>(run.remaining_shear_steps()) / steps_per_second;
  g.fraction = run.done() ? 1.0 : g.total_strain > 0 ? g.strain / g.total_strain : 0.0;
  char text[256];
  std::snprintf(
      text, sizeof text, "[%s] strain %.3f / %.3f, step %llu, %.3g particle-steps/s, ETA %s",
      phase_name(g.phase), g.strain, g.total_strain, static_cast<unsigned long long>(g.steps),
      g.particle_steps_per_second, format_eta(g.eta_seconds).c_str());
  g.text = text;
  return g;
}

void info(const RunnerSettings& s, const std::string& msg) {
  if (s.log) s.log->info("{}: {}", s.name, msg);
}
void warn(const RunnerSettings& s, const std::string& msg) {
  if (s.log) s.log->warn("{}: {}", s.name, msg);
}

// checkpoint.cpu: "STEP CPU_SECONDS", the run's CPU up to the checkpoint at
// STEP, written beside it (temporary file, renamed).
std::string cpu_record_path(const std::string& dir) { return dir + "/checkpoint.cpu"; }

void write_cpu_record(const std::string& dir, std::uint64_t step, double cpu) {
  const std::string path = cpu_record_path(dir), tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::trunc);
    f << step << " " << std::setprecision(17) << cpu << "\n";
    if (!f) return;  // accounting only: a failure here must not fail the task
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
}

// The CPU recorded for the checkpoint at `step`, or NaN if none matches.
double read_cpu_record(const std::string& dir, std::uint64_t step) {
  std::ifstream f(cpu_record_path(dir));
  std::uint64_t at = 0;
  double cpu = NAN;
  if (!(f >> at >> cpu) || at != step || !std::isfinite(cpu) || cpu < 0) return NAN;
  return cpu;
}

// The backend of a parent's recomputation (WarmStart::recompute_if_missing):
// its heartbeats keep the child's lease (with the progress saying what
// runs), its result is kept for the check, nothing is recorded in the
// child's place.
class RecomputeBackend final : public TaskBackend {
 public:
  RecomputeBackend(TaskBackend& child, std::string name) : child_(child), name_(std::move(name)) {}
  bool heartbeat(const Progress& p) override {
    Progress q = p;
    q.text = "recomputing the final state of parent " + name_ + ": " + p.text;
    return child_.heartbeat(q);
  }
  bool checkpointed(const std::string&, std::uint64_t) override { return true; }
  bool complete(const TaskRecord& r) override {
    mu = r.result.get("mu").mean;
    return true;
  }
  void fail(const std::string& why, FailureKind) override { failure = why; }
  void release(int, std::uint64_t) override {}

  double mu = std::numeric_limits<double>::quiet_NaN();
  std::string failure;

 private:
  TaskBackend& child_;
  std::string name_;
};

// Recomputes the parent's final state in w.dir (WarmStart): Done, or the
// outcome that ends the child's attempt too (Released, LostLease); a failed
// recomputation throws with its reason.
TaskOutcome recompute_parent(const WarmStart& w, const RunnerSettings& s, TaskBackend& backend) {
  RunnerSettings ps = s;
  ps.dir = w.dir;
  ps.output_file.clear();
  ps.name = w.name;
  ps.warm_start.reset();
  if (w.parent) ps.warm_start = *w.parent;
  info(s, "the final state of parent " + w.name + " is not in " + w.dir +
              ": recomputing it there (its own parameters" +
              (w.parent ? ", warm-started from " + w.parent->name : std::string()) + ")");
  RecomputeBackend rb(backend, w.name);
  const TaskOutcome out = run_task(w.params, ps, rb);
  if (out == TaskOutcome::Failed)
    throw std::runtime_error("recomputing the final state of parent " + w.name +
                             " failed: " + rb.failure);
  if (out != TaskOutcome::Done) return out;
  if (std::isnan(w.recorded_mu)) {
    warn(s, "parent " + w.name + " recomputed (mu = " + std::to_string(rb.mu) +
                "); no recorded mu to hold it against");
  } else if (rb.mu == w.recorded_mu) {
    info(s, "parent " + w.name + " recomputed: mu bit-identical to its recorded result");
  } else {
    char buf[160];
    std::snprintf(buf, sizeof buf, "recomputed mu = %.17g, recorded mu = %.17g", rb.mu,
                  w.recorded_mu);
    warn(s, "parent " + w.name + " recomputed, but not to its recorded result (" + buf +
                "; the record comes from another build): this task starts from this build's "
                "state of the parent");
  }
  return TaskOutcome::Done;
}

// The run to continue: the newest checkpoint that verifies, else a fresh
// run (warm-started from the parent's final state if asked; recomputed
// first where it is missing and may be). nullptr, with *early set, when the
// recomputation ended the attempt (released, lease lost).
std::unique_ptr<ShearRun> start(const RunParams& params, const RunnerSettings& s,
                                TaskBackend& backend, bool* resumed, TaskOutcome* early) {
  *resumed = false;
  if (!s.dir.empty()) {
    fs::create_directories(s.dir);
    auto restored = load_checkpoint(CheckpointPaths(s.dir), params);
    if (!restored.problems.empty()) warn(s, restored.problems);
    if (!restored.notes.empty()) warn(s, restored.notes);
    if (!restored.foreign.empty()) {
      // Another task's checkpoints (a work directory reused by another
      // campaign): never resumed; kept aside, not overwritten by ours.
      std::string moved = set_aside(restored.foreign);
      // Its CPU record too, so that it is never counted as this task's.
      const std::string cpu = cpu_record_path(s.dir);
      if (!restored.run && fs::exists(cpu)) {
        fs::rename(cpu, cpu + ".foreign");
        moved += ", " + cpu + " -> " + cpu + ".foreign";
      }
      warn(s, "checkpoints of another task set aside (" + moved + ")" +
                  (restored.run ? "" : ": starting this task afresh"));
    }
    if (restored.run) {
      *resumed = true;
      info(s, "resumed from " + restored.from + " at step " +
                  std::to_string(restored.run->total_steps()));
      return std::move(restored.run);
    }
  }
  auto run = std::make_unique<ShearRun>(params);
  if (s.warm_start) {
    const WarmStart& w = *s.warm_start;
    // The parent's checkpoint must be the parent's (its hash): a foreign one
    // counts as missing and is left where it is (not our directory).
    auto parent = load_checkpoint(CheckpointPaths(w.dir), w.params);
    if (w.recompute_if_missing && (!parent.run || !parent.run->done())) {
      const TaskOutcome out = recompute_parent(w, s, backend);
      if (out != TaskOutcome::Done) {
        *early = out;
        return nullptr;
      }
      parent = load_checkpoint(CheckpointPaths(w.dir), w.params);
    }
    if (parent.run && !parent.notes.empty()) warn(s, "warm start: " + parent.notes);
    if (!parent.run || !parent.run->done()) {
      const std::string missing =
          "the final state of parent " + w.name + " is not in " + w.dir + " " + parent.problems;
      throw std::runtime_error("warm start: " + missing +
                               " (workers of a chain must share --workdir)");
    }
    run->warm_start_from(*parent.run);
    info(s, "warm-started from the final state of " + w.name);
  }
  return run;
}

}  // namespace

bool deterministic(FailureKind k) noexcept { return k != FailureKind::Other; }

std::uint64_t next_chunk(std::uint64_t last_steps, double last_seconds, double target_seconds) {
  const double grown = 2.0 * static_cast<double>(std::max<std::uint64_t>(last_steps, 1));
  double ideal = grown;
  if (last_seconds > 0.0) ideal = static_cast<double>(last_steps) * target_seconds / last_seconds;
  ideal = std::min({ideal, grown, static_cast<double>(kMaxChunkSteps)});
  return ideal < 1.0 ? 1 : static_cast<std::uint64_t>(ideal);
}

std::string format_eta(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  char buf[48];
  const auto t = static_cast<long long>(s);
  std::snprintf(buf, sizeof buf, "%lldh%02lldm%02llds", t / 3600, (t / 60) % 60, t % 60);
  return buf;
}

double process_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

std::vector<std::string> stability_warnings(const RunParams& p) {
  std::vector<std::string> w;
  if (p.dt_fraction > 0.05)
    w.push_back("dt-fraction " + std::to_string(p.dt_fraction) +
                " is beyond t_c/20: collisions are poorly resolved (restitution off by more "
                "than ~-2 ln(e) dt/t_c) and large pressures may blow up; the paper uses 0.01");
  if (p.pressure > 0.05)
    w.push_back("pressure " + std::to_string(p.pressure) +
                " is far from the rigid limit (overlaps of order p_y d/k): results depend on "
                "the stiffness; the paper uses 1e-3");
  if (p.restitution > 0.95)
    w.push_back("restitution " + std::to_string(p.restitution) +
                " dissipates (almost) nothing: frictionless grains then heat up under shear "
                "without reaching a steady state");
  if (p.inertial > 0.3)
    w.push_back("inertial number " + std::to_string(p.inertial) +
                " is in the collisional regime, beyond the dense-flow range");
  return w;
}

TaskOutcome run_task(const RunParams& params, const RunnerSettings& s, TaskBackend& backend) {
  try {
    const double t0 = now_seconds(), cpu0 = process_cpu_seconds();
    bool resumed = false;
    TaskOutcome early = TaskOutcome::Done;
    std::unique_ptr<ShearRun> run = start(params, s, backend, &resumed, &early);
    if (!run) {
      if (early == TaskOutcome::Released && s.stop != nullptr) backend.release(s.stop->load(), 0);
      return early;
    }
    run->set_threads(s.threads);
    const CheckpointPaths paths(s.dir.empty() ? std::string(".") : s.dir);
    const double chunk_seconds = std::min(kMaxChunkSeconds, 0.25 * s.heartbeat_seconds);
    const std::uint64_t first_step = run->total_steps();
    const double cpu_before = resumed ? read_cpu_record(s.dir, first_step) : 0.0;
    double last_beat = t0, last_checkpoint = t0, shear_start = -1.0;
    std::uint64_t beat_steps = first_step, chunk = 1;
    auto checkpoint = [&] {
      save_checkpoint(paths, *run);
      if (std::isfinite(cpu_before))
        write_cpu_record(s.dir, run->total_steps(), cpu_before + process_cpu_seconds() - cpu0);
      return backend.checkpointed(paths.latest, run->total_steps());
    };
    if (run->phase() != Phase::Prepare) shear_start = t0;
    while (!run->done()) {
      const double before = now_seconds();
      const std::uint64_t steps_before = run->total_steps();
      run->advance(chunk);
      const double now = now_seconds();
      chunk = next_chunk(run->total_steps() - steps_before, now - before, chunk_seconds);
      if (shear_start < 0 && run->phase() != Phase::Prepare) shear_start = now;
      if (s.stop != nullptr && s.stop->load() != 0) {
        if (s.dir.empty()) return TaskOutcome::Released;  // nothing to hand back
        const int sig = s.stop->load();
        if (!checkpoint()) return TaskOutcome::LostLease;
        backend.release(sig, run->total_steps());
        info(s, "signal " + std::to_string(sig) + ": checkpoint at step " +
                    std::to_string(run->total_steps()) + " written, task handed back");
        return TaskOutcome::Released;
      }
      if (now - last_beat >= s.heartbeat_seconds && !run->done()) {
        const double rate =
            static_cast<double>(run->total_steps() - beat_steps) / (now - last_beat);
        if (!backend.heartbeat(progress_of(*run, params, rate))) {
          warn(s, "lease lost (cancelled or reclaimed); dropping it");
          return TaskOutcome::LostLease;
        }
        last_beat = now;
        beat_steps = run->total_steps();
      }
      if (!s.dir.empty() && now - last_checkpoint >= s.checkpoint_seconds && !run->done()) {
        if (!checkpoint()) {
          warn(s, "lease lost; dropping it");
          return TaskOutcome::LostLease;
        }
        info(s, "checkpoint at step " + std::to_string(run->total_steps()));
        last_checkpoint = now;
      }
    }
    const double end = now_seconds();
    const double rate =
        end > last_beat ? static_cast<double>(run->total_steps() - beat_steps) / (end - last_beat)
                        : 0;
    // The last heartbeat comes right before the output and the final
    // checkpoint are written: it gives those writes (HDF5 and fsync) a fresh
    // lease, and a worker whose task was taken over stops here instead of
    // writing over the new holder's files.
    if (!backend.heartbeat(progress_of(*run, params, rate))) {
      warn(s, "lease lost before completion; result dropped");
      return TaskOutcome::LostLease;
    }
    TaskRecord rec;
    rec.params = &params;
    rec.run = run.get();
    rec.result = run->result();
    rec.wall_seconds = end - t0;
    rec.shear_wall_seconds = end - std::max(t0, shear_start < 0 ? t0 : shear_start);
    rec.steps_this_attempt = run->total_steps() - first_step;
    const double cpu_now = process_cpu_seconds() - cpu0;
    if (std::isfinite(cpu_before)) {
      rec.cpu_seconds = cpu_before + cpu_now;
    } else {
      // Resumed from a checkpoint with no CPU record: the steps before it at
      // this attempt's CPU per step.
      const double steps = static_cast<double>(run->total_steps());
      rec.cpu_seconds = rec.steps_this_attempt > 0
                            ? cpu_now * steps / static_cast<double>(rec.steps_this_attempt)
                            : cpu_now;
      rec.cpu_estimated = true;
      warn(s, "no CPU record of the attempts before step " + std::to_string(first_step) +
                  ": their CPU estimated from this attempt's");
    }
    rec.resumed_from_step = first_step;
    if (!s.output_file.empty()) write_output(s.output_file, *run, rec.result);
    if (!s.dir.empty()) save_checkpoint(paths, *run);  // the final state, for warm starts
    if (!backend.complete(rec)) {
      warn(s, "lease lost before completion; result dropped");
      return TaskOutcome::LostLease;
    }
    const RunResult& r = rec.result;
    if (s.log) {
      s.log->info("{} done: mu = {} +- {}, phi = {} +- {}, Z = {} +- {}", s.name, r.get("mu").mean,
                  r.get("mu").error, r.get("phi").mean, r.get("phi").error, r.get("z").mean,
                  r.get("z").error);
    }
    return TaskOutcome::Done;
  } catch (const ParameterError& e) {
    backend.fail(std::string("bad parameters: ") + e.what(), FailureKind::BadParameters);
  } catch (const NumericalBlowUp& e) {
    backend.fail(e.what(), FailureKind::BlowUp);
  } catch (const PreparationError& e) {
    backend.fail(e.what(), FailureKind::Preparation);
  } catch (const std::exception& e) {
    backend.fail(e.what(), FailureKind::Other);
  }
  return TaskOutcome::Failed;
}

}  // namespace rodflow::jobrunner
