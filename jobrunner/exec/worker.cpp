#include "exec/worker.hpp"

#include <signal.h>
#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <thread>

#include "campaign/vocabulary.hpp"
#include "exec/result_row.hpp"
#include "exec/signals.hpp"
#include "exec/task_runner.hpp"
#include "io/params_codec.hpp"
#include "store.hpp"
#include "system/thread_placement.hpp"

namespace rodflow::jobrunner {

namespace fs = std::filesystem;

namespace {

double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Runs a store operation; while the database is locked by another process
// (StoreBusy after SQLite's own busy wait), retries with backoff for at most
// o.db_wait_seconds in all, then rethrows with the time waited.
template <class F>
auto with_db_wait(const WorkerOptions& o, spdlog::logger& log, const char* what, F f) {
  const double busy_wait = std::chrono::duration<double>(db::detail_busy_timeout()).count();
  double waited = 0.0, pause = 0.5;
  for (;;) {
    try {
      return f();
    } catch (const db::StoreBusy& e) {
      waited += busy_wait;
      if (waited >= o.db_wait_seconds || stop_signal().load() != 0)
        throw db::StoreBusy(std::string(e.what()) + "; gave up " + what + " after waiting " +
                            std::to_string(static_cast<long long>(waited)) +
                            " s (--db-wait-seconds " +
                            std::to_string(static_cast<long long>(o.db_wait_seconds)) + ")");
      log.warn(
          "{}: the database is locked by another process; retrying in {:.1f} s ({:.0f} s "
          "waited, at most {:.0f})",
          what, pause, waited, o.db_wait_seconds);
      std::this_thread::sleep_for(std::chrono::duration<double>(pause));
      waited += pause;
      pause = std::min(2.0 * pause, 30.0);
    }
  }
}

// The SQLite queue as the runner's backend: every write fenced by the claim's
// lease token; a heartbeat also extends the lease.
class SqliteBackend final : public TaskBackend {
 public:
  SqliteBackend(db::Store& store, const db::Claim& claim, const WorkerOptions& o,
                std::shared_ptr<spdlog::logger> log, std::string host)
      : store_(store), c_(claim), o_(o), log_(std::move(log)), host_(std::move(host)) {}

  bool heartbeat(const Progress& p) override {
    log_->info("task {}: {}", c_.task.id, p.text);
    try {
      return store_.heartbeat(c_.task.id, c_.token, p.fraction, p.text, o_.lease_seconds);
    } catch (const db::StoreBusy&) {
      // Nobody else can claim the task while the database is locked either:
      // go on, the next heartbeat extends the lease.
      log_->warn("task {}: heartbeat skipped, the database is locked by another process",
                 c_.task.id);
      return true;
    }
  }
  bool checkpointed(const std::string& path, std::uint64_t step) override {
    try {
      return store_.record_checkpoint(c_.task.id, c_.token, path, static_cast<std::int64_t>(step));
    } catch (const db::StoreBusy&) {
      log_->warn(
          "task {}: checkpoint at step {} written, not recorded (the database is locked); "
          "a resume finds the file anyway",
          c_.task.id, step);
      return true;
    }
  }
  bool complete(const TaskRecord& r) override {
    const auto row = result_row(r, host_);
    return with_db_wait(o_, *log_, "storing the result",
                        [&] { return store_.complete(c_.task.id, c_.token, c_.attempt_id, row); });
  }
  void fail(const std::string& why, FailureKind kind) override {
    const bool det = deterministic(kind);
    log_->error("task {} failed{}: {}", c_.task.id, det ? "" : " (will retry)", why);
    with_db_wait(o_, *log_, "recording the failure", [&] {
      return store_.fail(c_.task.id, c_.token, c_.attempt_id, why, det, o_.max_attempts);
    });
  }
  void release(int, std::uint64_t) override {
    with_db_wait(o_, *log_, "handing the task back",
                 [&] { return store_.release(c_.task.id, c_.token, c_.attempt_id); });
  }

 private:
  db::Store& store_;
  const db::Claim& c_;
  const WorkerOptions& o_;
  std::shared_ptr<spdlog::logger> log_;
  std::string host_;
};

class Worker {
 public:
  Worker(const WorkerOptions& o, db::Store& store, std::shared_ptr<spdlog::logger> log)
      : o_(o), store_(store), log_(std::move(log)), host_(hostname()), pid_(getpid()) {}

  int loop() {
    int done = 0;
    while (stop_signal().load() == 0) {
      if (o_.max_tasks > 0 && done >= o_.max_tasks) {
        log_->info("reached --max-tasks {}, stopping", o_.max_tasks);
        return 0;
      }
      std::vector<std::int64_t> crash_loops;
      auto claim = with_db_wait(o_, *log_, "claiming a task", [&] {
        crash_loops.clear();
        return store_.claim(host_, pid_, o_.lease_seconds, o_.max_attempts, &crash_loops);
      });
      for (const auto id : crash_loops) {
        const std::string lines = last_log_lines(id, 5);
        log_->error("task {} failed: its worker died {} time(s) running it", id, o_.max_attempts);
        if (!lines.empty())
          with_db_wait(o_, *log_, "recording the last log lines", [&] {
            store_.append_error(id, "; last log lines:\n" + lines);
            return 0;
          });
      }
      if (!claim) {
        const auto counts =
            with_db_wait(o_, *log_, "counting tasks", [&] { return store_.counts(); });
        const int queued = counts.count("queued") ? counts.at("queued") : 0;
        if (o_.until_empty && queued == 0) {
          log_->info("queue empty, stopping");
          return 0;
        }
        sleep_interruptible(o_.poll_seconds);
        continue;
      }
      const TaskOutcome out = run_claimed(*claim);
      if (out == TaskOutcome::Released) break;
      ++done;
    }
    const int sig = stop_signal().load();
    log_->info("stopped by signal {}", sig);
    return sig ? 128 + sig : 0;
  }

 private:
  // The last n lines about task `id` in the work directory's worker logs
  // (every worker of the campaign logs there), oldest first.
  std::string last_log_lines(std::int64_t id, std::size_t n) const {
    std::vector<std::string> lines;
    const std::string a = "task " + std::to_string(id) + ":",
                      b = "task " + std::to_string(id) + " ";
    std::error_code ec;
    for (const auto& f : fs::directory_iterator(o_.workdir + "/logs", ec)) {
      std::ifstream in(f.path());
      for (std::string line; std::getline(in, line);)
        if (line.find(a) != std::string::npos || line.find(b) != std::string::npos)
          lines.push_back(line);
    }
    std::sort(lines.begin(), lines.end());  // each line starts with its time stamp
    std::string out;
    for (std::size_t k = lines.size() > n ? lines.size() - n : 0; k < lines.size(); ++k)
      out += lines[k] + "\n";
    return out;
  }

  void sleep_interruptible(double seconds) {
    const double end = now_seconds() + seconds;
    while (stop_signal().load() == 0 && now_seconds() < end)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }

  // Where a child of `parent_id` starts: the parent's final state, its last
  // checkpoint in the shared work directory (workers of a chain must share
  // --workdir). A done parent whose state is not there (its result imported
  // from committed data, or run under another work directory) is recomputed
  // there first, from its own parent in turn (WarmStart).
  std::shared_ptr<const WarmStart> warm_start_from(std::int64_t parent_id) {
    const auto parent = store_.task(parent_id);
    if (!parent) throw std::runtime_error("parent task " + std::to_string(parent_id) + " is gone");
    auto w = std::make_shared<WarmStart>();
    w->dir = task_dir(o_.workdir, parent_id);
    w->params = params_from_json(parent->params_json);
    w->name = "task " + std::to_string(parent_id);
    w->recompute_if_missing = parent->state == db::TaskState::Done;
    if (w->recompute_if_missing) {
      db::Filter f;
      f.ids = {parent_id};
      const auto rows = store_.results(f);
      if (!rows.empty()) w->recorded_mu = rows.front().value("mu");
      if (parent->parent_id) w->parent = warm_start_from(*parent->parent_id);
    }
    return w;
  }

  TaskOutcome run_claimed(const db::Claim& c) {
    const auto id = c.task.id;
    log_->info("task {} claimed (Q = {}, I = {}, seed {}, attempt {})", id, c.task.q,
               c.task.inertial, c.task.seed, c.task.attempts);
    SqliteBackend backend(store_, c, o_, log_, host_);
    RunParams params;
    RunnerSettings s;
    try {
      params = params_from_json(c.task.params_json);
      if (c.task.parent_id) s.warm_start = *warm_start_from(*c.task.parent_id);
    } catch (const ParameterError& e) {
      backend.fail(std::string("bad parameters: ") + e.what(), FailureKind::BadParameters);
      return TaskOutcome::Failed;
    } catch (const std::exception& e) {
      backend.fail(e.what(), FailureKind::Other);
      return TaskOutcome::Failed;
    }
    for (const auto& w : stability_warnings(params)) log_->warn("task {}: {}", id, w);
    s.dir = task_dir(o_.workdir, id);
    s.output_file = s.dir + "/output.h5";
    s.checkpoint_seconds = 60.0 * o_.checkpoint_minutes;
    s.heartbeat_seconds = o_.heartbeat_seconds;
    s.threads = o_.threads;
    s.stop = &stop_signal();
    s.log = log_;
    s.name = "task " + std::to_string(id);
    return run_task(params, s, backend);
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
  // The lease must outlast a heartbeat and the chunk after it (a quarter of
  // a heartbeat at most), with room for a slow database write.
  if (!(o.heartbeat_seconds <= 0.5 * o.lease_seconds)) {
    char msg[256];
    std::snprintf(msg, sizeof msg,
                  "--heartbeat-seconds = %g s is too long for --lease-seconds = %g s: a heartbeat "
                  "must come at most every half lease (heartbeat <= lease / 2)",
                  o.heartbeat_seconds, o.lease_seconds);
    throw ParameterError(msg);
  }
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

  catch_stop_signals({SIGINT, SIGTERM});

  db::Store store = with_db_wait(o, *log, "opening the database", [&] { return open_store(o.db); });
  Worker w(o, store, log);
  return w.loop();
}

}  // namespace rodflow::jobrunner
