#include "system/thread_placement.hpp"
#include "worker.hpp"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <thread>

#include "json_writer.hpp"
#include "params_codec.hpp"
#include "run_command.hpp"
#include "store.hpp"
#include "task_files.hpp"
#include "version.hpp"

namespace rodflow::jobrunner {

namespace fs = std::filesystem;

namespace {

std::atomic<int> g_signal{0};
extern "C" void on_signal(int sig) { g_signal.store(sig); }

std::string hostname() {
  char buf[256] = {};
  if (gethostname(buf, sizeof buf - 1) != 0) return "unknown-host";
  return buf;
}

double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

std::string format_eta(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  char buf[32];
  const auto t = static_cast<long long>(s);
  std::snprintf(buf, sizeof buf, "%lldh%02lldm%02llds", t / 3600, (t / 60) % 60, t % 60);
  return buf;
}

// CPU time of the process: all the threads of the task (--threads), and the
// worker runs one task at a time.
double process_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

db::ResultRow result_row(const RunParams& p, const RunResult& r, double wall, double cpu,
                         std::uint64_t steps, const std::string& host) {
  db::ResultRow row;
  auto put = [&](const std::string& column, const std::string& name) {
    const auto& e = r.get(name);
    row.values.push_back({column, e.mean});
    row.values.push_back({column + "_err", e.error});
  };
  put("mu", "mu");
  put("n1", "n1");
  put("n2", "n2");
  put("phi", "phi");
  put("z", "z");
  put("z_nr", "z_nr");
  if (p.aspect_ratio > 1.0) {  // orientation is undefined for spheres: NULL
    put("theta_av", "theta_av");
    put("s", "s");
  }
  put("p", "p");
  put("inertial_measured", "inertial");
  row.values.push_back({"strain_averaged", r.strain_averaged});
  row.values.push_back({"strain_steady", r.strain_steady});
  row.values.push_back({"strain_total", r.strain_total});
  row.values.push_back({"steps", static_cast<double>(r.steps)});
  row.values.push_back({"samples", static_cast<double>(r.samples)});
  row.values.push_back({"wall_seconds", wall});
  row.values.push_back({"cpu_seconds", cpu});
  row.values.push_back(
      {"particle_steps_per_second",
       wall > 0 ? static_cast<double>(steps) * static_cast<double>(p.particles) / wall : 0.0});
  JsonObject extra;
  for (const auto& e : r.estimates) {
    extra.number(e.name, e.value.mean).number(e.name + "_err", e.value.error);
  }
  extra.number("velocity_profile_max_deviation", r.profile_max_deviation);
  extra.array("velocity_profile_vx", r.profile_vx);
  extra.integer("preparation_steps", static_cast<long long>(r.preparation_steps));
  row.text = {{"version", build::version},       {"git_hash", build::git_hash},
              {"build_type", build::build_type}, {"compiler", build::compiler},
              {"host", host},                    {"extra_json", extra.str()},
              {"stop_reason", stop_reason_name(r.stop_reason)}};
  return row;
}

enum class Outcome { Done, Released, LostLease, Failed };

class Worker {
 public:
  Worker(const WorkerOptions& o, db::Store& store, std::shared_ptr<spdlog::logger> log)
      : o_(o), store_(store), log_(std::move(log)), host_(hostname()), pid_(getpid()) {}

  int loop() {
    int done = 0;
    while (g_signal.load() == 0) {
      if (o_.max_tasks > 0 && done >= o_.max_tasks) {
        log_->info("reached --max-tasks {}, stopping", o_.max_tasks);
        return 0;
      }
      auto claim = store_.claim(host_, pid_, o_.lease_seconds);
      if (!claim) {
        const auto counts = store_.counts();
        const int queued = counts.count("queued") ? counts.at("queued") : 0;
        if (o_.until_empty && queued == 0) {
          log_->info("queue empty, stopping");
          return 0;
        }
        sleep_interruptible(o_.poll_seconds);
        continue;
      }
      const Outcome out = run_task(*claim);
      if (out == Outcome::Released) break;
      ++done;
    }
    const int sig = g_signal.load();
    log_->info("stopped by signal {}", sig);
    return sig ? 128 + sig : 0;
  }

 private:
  void sleep_interruptible(double seconds) {
    const double end = now_seconds() + seconds;
    while (g_signal.load() == 0 && now_seconds() < end)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }

  Outcome run_task(const db::Claim& c) {
    const auto id = c.task.id;
    const std::string dir = task_dir(o_.workdir, id);
    log_->info("task {} claimed (Q = {}, I = {}, seed {}, attempt {})", id, c.task.q,
               c.task.inertial, c.task.seed, c.task.attempts);
    RunParams params;
    try {
      params = params_from_json(c.task.params_json);
    } catch (const std::exception& e) {
      log_->error("task {}: bad parameters: {}", id, e.what());
      store_.fail(id, c.token, c.attempt_id, std::string("bad parameters: ") + e.what(), true,
                  o_.max_attempts);
      return Outcome::Failed;
    }
    for (const auto& w : stability_warnings(params)) log_->warn("task {}: {}", id, w);
    try {
      fs::create_directories(dir);
      const CheckpointPaths paths(dir);
      std::unique_ptr<ShearRun> run;
      auto restored = load_checkpoint(paths, params);
      if (!restored.problems.empty()) log_->warn("task {}: {}", id, restored.problems);
      if (restored.run) {
        run = std::move(restored.run);
        log_->info("task {}: resumed from {} at step {}", id, restored.from, run->total_steps());
      } else {
        run = std::make_unique<ShearRun>(params);
        if (c.task.parent_id) warm_start(*run, *c.task.parent_id, params);
      }
      run->set_threads(o_.threads);
      const double t0 = now_seconds(), cpu0 = process_cpu_seconds();
      double last_beat = t0, last_checkpoint = t0;
      std::uint64_t steps_at_start = run->total_steps(), last_steps = steps_at_start;
      double last_rate_time = t0;
      double rate = 0.0;
      while (!run->done()) {
        run->advance(2000);
        const double now = now_seconds();
        if (g_signal.load() != 0) {
          save_checkpoint(paths, *run);
          store_.record_checkpoint(id, c.token, paths.latest,
                                   static_cast<std::int64_t>(run->total_steps()));
          store_.release(id, c.token, c.attempt_id);
          log_->info("task {}: signal {}: checkpoint at step {} written, task handed back", id,
                     g_signal.load(), run->total_steps());
          return Outcome::Released;
        }
        if (now - last_beat >= o_.heartbeat_seconds) {
          rate = static_cast<double>(run->total_steps() - last_steps) / (now - last_rate_time);
          last_steps = run->total_steps();
          last_rate_time = now;
          const double eta = run->phase() == Phase::Prepare
                                 ? NAN
                                 : static_cast<double>(run->remaining_shear_steps()) / rate;
          const double fraction = run->strain() / run->total_strain();
          char text[256];
          std::snprintf(text, sizeof text, "%s strain %.3f/%.3f, %.3g particle-steps/s, ETA %s",
                        phase_name(run->phase()), run->strain(), run->total_strain(),
                        rate * static_cast<double>(params.particles), format_eta(eta).c_str());
          log_->info("task {}: {}", id, text);
          if (!store_.heartbeat(id, c.token, fraction, text, o_.lease_seconds)) {
            log_->warn("task {}: lease lost (cancelled or reclaimed); dropping it", id);
            return Outcome::LostLease;
          }
          last_beat = now;
        }
        if (now - last_checkpoint >= 60.0 * o_.checkpoint_minutes) {
          save_checkpoint(paths, *run);
          if (!store_.record_checkpoint(id, c.token, paths.latest,
                                        static_cast<std::int64_t>(run->total_steps()))) {
            log_->warn("task {}: lease lost; dropping it", id);
            return Outcome::LostLease;
          }
          log_->info("task {}: checkpoint at step {}", id, run->total_steps());
          last_checkpoint = now;
        }
      }
      const RunResult r = run->result();
      const double wall = now_seconds() - t0, cpu = process_cpu_seconds() - cpu0;
      write_output(dir + "/output.h5", *run, r);
      save_checkpoint(paths, *run);  // the final state, for warm starts
      const auto row = result_row(params, r, wall, cpu, run->total_steps() - steps_at_start, host_);
      if (!store_.complete(id, c.token, c.attempt_id, row)) {
        log_->warn("task {}: lease lost before completion; result dropped", id);
        return Outcome::LostLease;
      }
      log_->info("task {} done: mu = {} +- {}, phi = {} +- {}, Z = {} +- {}", id,
                 r.get("mu").mean, r.get("mu").error, r.get("phi").mean, r.get("phi").error,
                 r.get("z").mean, r.get("z").error);
      return Outcome::Done;
    } catch (const ParameterError& e) {
      return failed(c, std::string("bad parameters: ") + e.what(), true);
    } catch (const NumericalBlowUp& e) {
      return failed(c, e.what(), true);
    } catch (const PreparationError& e) {
      return failed(c, e.what(), true);
    } catch (const std::exception& e) {
      return failed(c, e.what(), false);
    }
  }

  // Starts `run` from the final state of its parent task (kept as the
  // parent's last checkpoint in the shared work directory).
  void warm_start(ShearRun& run, std::int64_t parent_id, const RunParams& params) {
    const auto parent = store_.task(parent_id);
    if (!parent) throw std::runtime_error("parent task " + std::to_string(parent_id) + " is gone");
    const RunParams parent_params = params_from_json(parent->params_json);
    auto restored = load_checkpoint(CheckpointPaths(task_dir(o_.workdir, parent_id)),
                                    parent_params);
    if (!restored.run || !restored.run->done()) {
      const std::string where = "the final state of parent task " + std::to_string(parent_id) +
                                " is not in " + task_dir(o_.workdir, parent_id);
      // A parent whose result was imported (committed campaign data, another
      // machine) has no state here. With automatic stopping the steady state
      // is found from the time series, so a cold start gives the same
      // physics at the cost of a longer transient; with fixed strains the
      // task's short equilibration assumes the parent's state: refuse.
      if (params.target_error > 0.0 && parent->state == db::TaskState::Done) {
        log_->warn("task: {}: starting cold (automatic stopping finds the steady state) {}", where,
                   restored.problems);
        return;
      }
      throw std::runtime_error("warm start: " + where +
                               " (workers of a chain must share --workdir) " + restored.problems);
    }
    run.warm_start_from(*restored.run);
    log_->info("task warm-started from the final state of task {}", parent_id);
  }

  Outcome failed(const db::Claim& c, const std::string& why, bool deterministic) {
    log_->error("task {} failed{}: {}", c.task.id, deterministic ? "" : " (will retry)", why);
    store_.fail(c.task.id, c.token, c.attempt_id, why, deterministic, o_.max_attempts);
    return Outcome::Failed;
  }

  const WorkerOptions& o_;
  db::Store& store_;
  std::shared_ptr<spdlog::logger> log_;
  std::string host_;
  int pid_;
};

}  // namespace

std::string task_dir(const std::string& workdir, long long id) {
  return workdir + "/task-" + std::to_string(id);
}

int run_worker(const WorkerOptions& o) {
  fs::create_directories(o.workdir + "/logs");
  const std::string log_path =
      o.workdir + "/logs/worker-" + hostname() + "-" + std::to_string(getpid()) + ".log";
  std::vector<spdlog::sink_ptr> sinks;
  sinks.push_back(std::make_shared<spdlog::sinks::basic_file_sink_mt>(log_path));
  if (!o.quiet) sinks.push_back(std::make_shared<spdlog::sinks::stderr_color_sink_mt>());
  auto log = std::make_shared<spdlog::logger>("worker", sinks.begin(), sinks.end());
  log->flush_on(spdlog::level::info);
  log->info("worker {}:{} started, db {}, workdir {}, {} thread(s) per task", hostname(), getpid(),
            o.db, o.workdir, o.threads);
  if (o.threads > 1) log->info("threads: {}", place_threads(o.threads).detail);

  struct sigaction sa = {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  db::Store store(o.db);
  Worker w(o, store, log);
  return w.loop();
}

}  // namespace rodflow::jobrunner
