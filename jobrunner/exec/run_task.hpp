// `rodflow run-task --task-dir DIR [--task-dir DIR2 ...]`: what an element of
// a Slurm array runs. It never opens the database: the task's parameters
// come from DIR/params.json (checked against DIR/task.json's hash), its
// progress goes to DIR/state.json, its checkpoints to DIR/checkpoint.h5 and
// its result to DIR/result.json (temp, fsync, rename) beside DIR/output.h5.
// Several dirs form a warm-start chain, run in order; tasks whose result is
// already written are skipped, so a requeued element carries on where it was.
//
// Signals: USR1 (the array's --signal=B:USR1@grace before the time limit,
// or `scancel --signal=USR1 --batch`) writes a checkpoint and requeues the
// element (`scontrol requeue $SLURM_JOB_ID`); it resumes bit-identically.
// TERM or INT writes a checkpoint and stops (exit 128 + signal).
#pragma once

#include <string>
#include <vector>

namespace rodflow::jobrunner {

struct RunTaskOptions {
  std::vector<std::string> dirs;
  double checkpoint_minutes = 10;  // wall time between checkpoints
  double heartbeat_seconds = 60;   // wall time between two state.json updates
  int threads = 1;
  bool no_requeue = false;  // USR1: checkpoint and stop, without scontrol requeue
};

// Returns the exit code: 0 done (or requeued), 2 bad parameters or task
// files, 3 numerical blow-up, 1 another failure, 128 + signal when stopped.
int run_task_command(const RunTaskOptions& o);

}  // namespace rodflow::jobrunner
