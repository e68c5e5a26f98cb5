// `rodflow worker`: pulls tasks from the SQLite queue and runs them, with
// periodic HDF5 checkpoints, a heartbeat, and a clean hand-back on SIGINT /
// SIGTERM. Every database write is fenced by the lease token.
#pragma once

#include <string>

namespace rodflow::jobrunner {

struct WorkerOptions {
  std::string db;
  std::string workdir = "rodflow-work";
  bool until_empty = false;
  int max_tasks = 0;               // 0: no limit
  double checkpoint_minutes = 10;  // wall time between checkpoints
  double lease_seconds = 120;
  double heartbeat_seconds = 10;
  int max_attempts = 3;
  double poll_seconds = 2;
  // A database locked by another process: each operation is retried with
  // backoff (0.5 s doubling to 30 s, after SQLite's own 10 s busy wait) for
  // at most this long before the worker gives up with an error. Heartbeats
  // and checkpoint records are skipped while it is locked (the run goes on).
  double db_wait_seconds = 600;
  bool quiet = false;  // no log to stderr (the log file is kept)
  int threads = 1;     // cores for one task
};

// Returns the process exit code (0: stopped normally, 130/143: by signal).
int run_worker(const WorkerOptions& o);

// Directory of task `id` under the work directory.
std::string task_dir(const std::string& workdir, long long id);

}  // namespace rodflow::jobrunner
