#include "exec/run_task.hpp"

#include <signal.h>
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>

#include "exec/process.hpp"
#include "exec/result_row.hpp"
#include "exec/signals.hpp"
#include "exec/task_runner.hpp"
#include "io/campaign_files.hpp"
#include "store.hpp"
#include "system/thread_placement.hpp"

namespace rodflow::jobrunner {

namespace fs = std::filesystem;

namespace {

std::string env(const char* name) {
  const char* v = std::getenv(name);
  return v ? v : "";
}

// "JOB_INDEX" of this Slurm array element, the job id otherwise, "" outside Slurm.
std::string slurm_element() {
  const std::string array = env("SLURM_ARRAY_JOB_ID"), index = env("SLURM_ARRAY_TASK_ID");
  if (!array.empty() && !index.empty()) return array + "_" + index;
  return env("SLURM_JOB_ID");
}

// The task directory as the runner's backend: progress and the outcome go
// to state.json, the result to result.json.
class FileBackend final : public TaskBackend {
 public:
  FileBackend(const std::string& dir, const TaskFile& task, std::shared_ptr<spdlog::logger> log)
      : dir_(dir), task_(task), log_(std::move(log)) {
    base_.element = slurm_element();
    base_.restarts = std::atoi(env("SLURM_RESTART_COUNT").c_str());
    base_.host = hostname();
  }

  bool heartbeat(const Progress& p) override {
    log_->info("task {}: {}", task_.task_id, p.text);
    write("running", p.text);
    return true;
  }
  bool checkpointed(const std::string&, std::uint64_t step) override {
    base_.step = static_cast<std::int64_t>(step);
    return true;
  }
  bool complete(const TaskRecord& r) override {
    ResultFile f;
    f.task_id = task_.task_id;
    f.hash = task_.hash;
    f.element = base_.element;
    f.restarts = base_.restarts;
    f.row = result_row(r, base_.host);
    write_result_file(dir_, f);
    fs::remove(dir_ + "/state.json");  // result.json says it all now
    return true;
  }
  void fail(const std::string& why, FailureKind kind) override {
    failed = kind;
    log_->error("task {} failed: {}", task_.task_id, why);
    base_.deterministic = deterministic(kind);
    write("failed", why);
  }
  void release(int sig, std::uint64_t step) override {
    base_.step = static_cast<std::int64_t>(step);
    write(sig == SIGUSR1 ? "requeued" : "stopped", "signal " + std::to_string(sig) + " at step " +
                                                       std::to_string(step) +
                                                       ", checkpoint written");
  }

  // Records a failure found before the runner started (the task's files, the
  // parent of a chain).
  void write(const std::string& state, const std::string& detail) {
    TaskStatus s = base_;
    s.state = state;
    s.detail = detail;
    s.updated = db::unix_now();
    write_task_state(dir_, s);
  }

  std::optional<FailureKind> failed;

 private:
  std::string dir_;
  const TaskFile& task_;
  std::shared_ptr<spdlog::logger> log_;
  TaskStatus base_;
};

int exit_code(FailureKind k) {
  switch (k) {
    case FailureKind::BadParameters:
      return 2;
    case FailureKind::BlowUp:
      return 3;
    default:
      return 1;
  }
}

// Asks Slurm to requeue this element (it resumes from the checkpoint).
int requeue(const std::shared_ptr<spdlog::logger>& log) {
  const std::string job = env("SLURM_JOB_ID");
  if (job.empty()) {
    log->warn("USR1 outside Slurm (no SLURM_JOB_ID): checkpoint written, nothing to requeue");
    return 128 + SIGUSR1;
  }
  const std::vector<std::string> argv = {"scontrol", "requeue", job};
  const ProcessResult r = run_process(argv);
  if (!r.started || r.status != 0) {
    log->error("{} failed ({}): {}{}; the checkpoint is written, resubmit the element to resume",
               command_line(argv), r.started ? "exit " + std::to_string(r.status) : r.error, r.out,
               r.err);
    return 1;
  }
  log->info("requeued job {} (it resumes from the checkpoint)", job);
  return 0;
}

}  // namespace

int run_task_command(const RunTaskOptions& o) {
  auto log = std::make_shared<spdlog::logger>("run-task",
                                              std::make_shared<spdlog::sinks::stderr_sink_mt>());
  log->flush_on(spdlog::level::info);
  catch_stop_signals({SIGINT, SIGTERM, SIGUSR1});
  const std::string element = slurm_element();
  log->info("run-task on {} (pid {}){}{}, {} task dir(s), restart {}", hostname(), getpid(),
            element.empty() ? "" : ", Slurm element ", element, o.dirs.size(),
            env("SLURM_RESTART_COUNT").empty() ? "0" : env("SLURM_RESTART_COUNT"));
  if (o.threads > 1) log->info("threads: {}", place_threads(o.threads).detail);

  for (const std::string& dir_in : o.dirs) {
    const std::string dir = fs::absolute(dir_in).string();
    TaskFile task;
    try {
      task = read_task_files(dir);
    } catch (const std::exception& e) {
      // Cannot even say which task this is: the element fails with the reason
      // in its log (and in state.json when the directory exists).
      log->error("{}", e.what());
      if (fs::is_directory(dir)) {
        TaskFile unknown;
        FileBackend(dir, unknown, log).write("failed", e.what());
      }
      return 2;
    }
    FileBackend backend(dir, task, log);
    if (fs::exists(result_path(dir))) {
      try {
        const ResultFile done = read_result_file(dir);
        if (done.hash == task.hash) {
          log->info("task {}: result.json already written, skipped", task.task_id);
          continue;
        }
        log->warn("task {}: result.json is for hash {}, not {}: running the task again",
                  task.task_id, done.hash, task.hash);
      } catch (const std::exception& e) {
        log->warn("task {}: {}: running the task again", task.task_id, e.what());
      }
      fs::remove(result_path(dir));
    }
    for (const auto& w : stability_warnings(task.params)) log->warn("task {}: {}", task.task_id, w);
    RunnerSettings s;
    s.dir = dir;
    s.output_file = dir + "/output.h5";
    s.checkpoint_seconds = 60.0 * o.checkpoint_minutes;
    s.heartbeat_seconds = o.heartbeat_seconds;
    s.threads = o.threads;
    s.stop = &stop_signal();
    s.log = log;
    s.name = "task " + std::to_string(task.task_id);
    if (task.parent_id) {
      try {
        const TaskFile parent = read_task_files(task.parent_dir);
        if (!fs::exists(result_path(task.parent_dir)))
          throw TaskFileError("parent task " + std::to_string(*task.parent_id) +
                              " has no result in " + task.parent_dir);
        s.warm_start =
            WarmStart{task.parent_dir, parent.params, "task " + std::to_string(*task.parent_id)};
      } catch (const std::exception& e) {
        backend.fail(std::string("parent task ") + std::to_string(*task.parent_id) +
                         " failed or is missing: " + e.what(),
                     FailureKind::Other);
        return 1;
      }
    }
    backend.write("running", "started");
    const TaskOutcome out = run_task(task.params, s, backend);
    if (out == TaskOutcome::Released) {
      const int sig = stop_signal().load();
      if (sig == SIGUSR1 && !o.no_requeue) return requeue(log);
      return 128 + sig;
    }
    if (out != TaskOutcome::Done) {
      // The rest of the chain cannot start from this task's final state.
      for (std::size_t k = 0; k < o.dirs.size(); ++k) {
        if (fs::absolute(o.dirs[k]).string() != dir) continue;
        for (std::size_t m = k + 1; m < o.dirs.size(); ++m) {
          try {
            const std::string child = fs::absolute(o.dirs[m]).string();
            const TaskFile t = read_task_files(child);
            FileBackend(child, t, log)
                .write("failed", "parent task " + std::to_string(task.task_id) + " failed");
          } catch (const std::exception& e) {
            log->error("{}", e.what());
          }
        }
      }
      return exit_code(backend.failed.value_or(FailureKind::Other));
    }
  }
  return 0;
}

}  // namespace rodflow::jobrunner
