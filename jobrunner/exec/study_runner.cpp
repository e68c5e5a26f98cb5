#include "exec/study_runner.hpp"

#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <set>
#include <stdexcept>
#include <thread>

#include "campaign/study_refine.hpp"
#include "campaign/vocabulary.hpp"
#include "exec/signals.hpp"
#include "io/text.hpp"
#include "sim/shear_run.hpp"
#include "store.hpp"

namespace rodflow::jobrunner {

namespace {

std::string self_executable() {
  std::error_code ec;
  const auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot find this program's own file (/proc/self/exe)");
  return p.string();
}

// A child `rodflow worker` that gets SIGTERM when this process dies (kill
// -9 included), so that it checkpoints and hands its task back.
pid_t start_worker(const std::vector<std::string>& argv) {
  const pid_t parent = getpid();
  std::fflush(nullptr);  // nothing buffered is written twice
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(143);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execv(args[0], args.data());
    std::fprintf(stderr, "rodflow campaign run: cannot run %s: %s\n", args[0],
                 std::strerror(errno));
    _exit(127);
  }
  return pid;
}

int count(const std::map<std::string, int>& counts, const char* state) {
  const auto it = counts.find(state);
  return it == counts.end() ? 0 : it->second;
}

void sleep_interruptible(double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (stop_signal().load() == 0 && std::chrono::steady_clock::now() < end)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
}

// The --after-task command, run to its end (workers go on meanwhile).
void run_after_task(const Study& s, const StudyRunOptions& o,
                    const std::map<std::string, int>& counts) {
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    setenv("RODFLOW_CAMPAIGN", s.file.c_str(), 1);
    setenv("RODFLOW_DB", o.study.db.c_str(), 1);
    setenv("RODFLOW_WORKDIR", o.workdir.c_str(), 1);
    setenv("RODFLOW_DATA", s.data.c_str(), 1);
    setenv("RODFLOW_DONE", std::to_string(count(counts, "done")).c_str(), 1);
    setenv("RODFLOW_FAILED", std::to_string(count(counts, "failed")).c_str(), 1);
    execl("/bin/sh", "sh", "-c", o.after_task.c_str(), static_cast<char*>(nullptr));
    std::fprintf(stderr, "rodflow campaign run: cannot run /bin/sh: %s\n", std::strerror(errno));
    _exit(127);
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    std::fprintf(stderr, "campaign run: --after-task '%s' %s %d; the run goes on\n",
                 o.after_task.c_str(), WIFEXITED(status) ? "exited with" : "ended by signal",
                 WIFEXITED(status) ? WEXITSTATUS(status) : WTERMSIG(status));
}

void stop_workers(const std::set<pid_t>& children) {
  for (pid_t c : children) kill(c, SIGTERM);
  for (pid_t c : children) waitpid(c, nullptr, 0);
}

// After the queue is empty: one round of the study's [refine] when every
// task of the selected passes and the repairs is done, nothing else is
// queued or running and no task failed during this run (failed_before: the
// failed tasks when it began). Returns the tasks it queued; 0 ends the run,
// and what ended the rounds is printed.
int refine_step(const Study& s, const StudyRunOptions& o, int failed_before, int& rounds) {
  if (!s.refine) return 0;
  db::Store store = open_store(o.study.db);
  std::vector<StudyTask> tasks = study_tasks(s, selected_passes(s, o.study.passes));
  for (auto& r : repair_tasks(s, tasks, store)) tasks.push_back(r);
  std::map<std::string, db::TaskState> state;
  for (const auto& t : store.tasks({})) state.emplace(t.hash, t.state);
  int not_done = 0;
  for (const auto& t : tasks) {
    const auto it = state.find(t.hash);
    not_done += it == state.end() || it->second != db::TaskState::Done ? 1 : 0;
  }
  const auto c = store.counts();
  if (not_done > 0 || count(c, "queued") + count(c, "running") > 0 ||
      count(c, "failed") > failed_before) {
    std::printf("\ncampaign run: no refine round: %s\n",
                not_done > 0 ? (std::to_string(not_done) +
                                " task(s) of the passes not done (failed or cancelled: rodflow "
                                "retry, then campaign run)")
                                   .c_str()
                : count(c, "failed") > failed_before
                    ? (std::to_string(count(c, "failed") - failed_before) +
                       " task(s) failed in this run (rodflow retry, then campaign run)")
                          .c_str()
                    : "tasks are queued or running outside this run");
    return 0;
  }
  const RefineRound r = study_refine_round(s, &store, tasks, refinement_tally(s, store), true);
  ++rounds;
  std::printf("\ncampaign run: refine round %d\n", rounds);
  // The tally again: the round's submission changed the database.
  print_refinement(s, study_refine_options(s, &store), r, refinement_tally(s, store),
                   r.added > 0 ? "queued: " + std::to_string(r.added) + " task(s)"
                               : "a curve is fitted once the passes give it 3 points");
  std::fflush(stdout);
  return r.added;
}

int run_with_slurm(const Study& s, const StudyRunOptions& o, const StudyOptions& quiet) {
  SlurmSubmitOptions submit = *o.slurm;
  submit.db = o.study.db;
  submit.checkpoint_minutes = o.checkpoint_minutes;
  submit.cpus_per_task = o.threads;
  const IngestOptions ingest_options{o.study.db, submit.dir};
  const auto counts = [&] { return open_store(o.study.db).counts(); };
  const int failed_before = count(counts(), "failed");
  int rounds = 0;
  while (true) {
    if (std::filesystem::is_directory(submit.dir)) {
      ingest(ingest_options);
      export_study_data(s, o.study.db);
      submit_study(s, quiet);  // the repairs that the new results call for
    }
    auto c = counts();
    if (count(c, "queued") > 0) {
      slurm_submit(submit);
      c = counts();
      if (count(c, "queued") > 0 && count(c, "running") == 0)
        throw std::runtime_error(
            "campaign run --slurm: " + std::to_string(count(c, "queued")) +
            " queued task(s) cannot go to Slurm (above: their chain's parent ran under a local "
            "worker); run them with campaign run without --slurm");
    }
    std::printf("campaign run: done %d, running %d, queued %d, failed %d\n", count(c, "done"),
                count(c, "running"), count(c, "queued"), count(c, "failed"));
    std::fflush(stdout);
    if (count(c, "queued") == 0 && count(c, "running") == 0) {
      if (refine_step(s, o, failed_before, rounds) > 0) continue;  // to Slurm at the top
      break;
    }
    sleep_interruptible(o.poll_seconds);
    if (const int sig = stop_signal().load(); sig != 0) {
      std::printf(
          "campaign run: stopped by signal %d; the Slurm jobs go on (campaign run again "
          "ingests them)\n",
          sig);
      export_study_data(s, o.study.db);
      return 128 + sig;
    }
  }
  std::printf("\n");
  study_status(s, o.study);
  return count(counts(), "failed") > 0 ? 1 : 0;
}

}  // namespace

int run_study(const Study& s, const StudyRunOptions& o) {
  // The data file is written after every task: its folder must be there
  // before the first one runs.
  if (!s.data.empty()) {
    const auto folder = std::filesystem::path(s.data).parent_path();
    if (!folder.empty() && !std::filesystem::is_directory(folder))
      throw ParameterError("campaign file '" + printable(s.file) + "': data '" + printable(s.data) +
                           "': folder '" + folder.string() +
                           "' does not exist (campaign run writes the data file after each task)");
  }
  catch_stop_signals({SIGINT, SIGTERM});
  import_study_data(s, o.study.db);
  StudyOptions quiet = o.study;
  quiet.list_tasks = false;
  submit_study(s, quiet);
  quiet.summary = false;
  if (o.slurm) return run_with_slurm(s, o, quiet);
  std::filesystem::create_directories(o.workdir);
  const std::vector<std::string> argv = {self_executable(),
                                         "worker",
                                         "--db",
                                         o.study.db,
                                         "--workdir",
                                         o.workdir,
                                         "--max-tasks",
                                         "1",
                                         "--until-empty",
                                         "--quiet",
                                         "--poll-seconds",
                                         "1",
                                         "--checkpoint-minutes",
                                         number_text(o.checkpoint_minutes, "%.17g"),
                                         "--threads",
                                         std::to_string(o.threads)};
  std::set<pid_t> children;
  int finished = 0;
  const auto counts = [&] { return open_store(o.study.db).counts(); };
  // Failed tasks from before this run do not stop it (retry requeues them).
  const int failed_before = count(counts(), "failed");
  int rounds = 0;
  while (true) {
    if (const int sig = stop_signal().load(); sig != 0) {
      std::printf("campaign run: stopped by signal %d: stopping %zu worker(s)\n", sig,
                  children.size());
      std::fflush(stdout);
      stop_workers(children);
      export_study_data(s, o.study.db);
      return 128 + sig;
    }
    // Reap the workers that ended: each ran one task (or found none).
    bool ended = false;
    while (!children.empty()) {
      int status = 0;
      const pid_t pid = waitpid(-1, &status, WNOHANG);
      if (pid <= 0) break;
      if (children.erase(pid) == 0) continue;
      ended = true;
      ++finished;
      if (WIFEXITED(status) && WEXITSTATUS(status) == 127) {
        stop_workers(children);
        throw std::runtime_error("campaign run: could not start a worker (" + argv[0] + ")");
      }
      if (WIFEXITED(status) && WEXITSTATUS(status) != 0)
        std::fprintf(stderr, "campaign run: worker %d exited with %d (its log: %s/logs/)\n",
                     static_cast<int>(pid), WEXITSTATUS(status), o.workdir.c_str());
    }
    if (ended) {
      export_study_data(s, o.study.db);
      submit_study(s, quiet);  // the repairs that the new results call for
      const auto c = counts();
      std::printf("campaign run: done %d, running %d, queued %d, failed %d\n", count(c, "done"),
                  count(c, "running"), count(c, "queued"), count(c, "failed"));
      std::fflush(stdout);
      if (!o.after_task.empty()) run_after_task(s, o, c);
      if (o.stop_on_failure && count(c, "failed") > failed_before) {
        std::printf("campaign run: %d task(s) failed (--stop-on-failure): stopping %zu worker(s)\n",
                    count(c, "failed") - failed_before, children.size());
        std::fflush(stdout);
        stop_workers(children);
        export_study_data(s, o.study.db);
        std::printf("\n");
        study_status(s, o.study);
        return 1;
      }
    }
    const auto c = counts();
    const int queued = count(c, "queued"), running = count(c, "running");
    if (queued == 0 && children.empty()) {
      if (refine_step(s, o, failed_before, rounds) > 0) continue;  // its tasks to the workers
      break;
    }
    const std::size_t target =
        static_cast<std::size_t>(std::min(o.study.workers, queued + running));
    if (children.size() < target) {
      children.insert(start_worker(argv));
      continue;
    }
    sleep_interruptible(0.2);
  }
  std::printf("\n");
  study_status(s, o.study);
  const db::Store store = open_store(o.study.db);
  const auto c = store.counts();
  return count(c, "failed") > 0 ? 1 : 0;
}

}  // namespace rodflow::jobrunner
