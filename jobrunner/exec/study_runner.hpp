// `rodflow campaign run`: a study (campaign/study.hpp) run to the end on
// this machine. It imports the study's data, queues its passes, then keeps
// up to `workers` child processes `rodflow worker --max-tasks 1
// --until-empty` going (the worker of exec/worker.hpp, one task each) until
// the queue is empty; after each one it exports the data file and queues
// the repairs the new results call for. Resumable at any point: a second run
// adds nothing and runs what is left; a killed run's workers get SIGTERM
// (they checkpoint and hand their task back) and the next run resumes them.
// With a [refine] table, once every task of the passes and the repairs is
// done and the queue is empty, a round of refine (campaign/study_refine.hpp)
// queues new seeds and the workers run them, round after round, until every
// curve is at the target or the refinement's budget is spent (a round is
// planned only with the queue empty, so a resumed run finishes the last
// round's tasks first; no round after a task failed in this run).
// Optionally, after each finished task (once the data are exported) a shell
// command runs (a script's own step: more data brought up to date, a git
// commit), and the run stops at the first task that fails.
#pragma once

#include <optional>
#include <string>

#include "campaign/study.hpp"
#include "exec/slurm.hpp"

namespace rodflow::jobrunner {

struct StudyRunOptions {
  StudyOptions study;   // db, passes, workers
  std::string workdir;  // the workers' --workdir
  double checkpoint_minutes = 10;
  int threads = 1;  // cores per task
  // Given: the tasks go to Slurm array jobs instead of local workers
  // (`slurm submit` with these options, db set by run_study), and every
  // poll_seconds `ingest` loads what finished, until nothing is left.
  std::optional<SlurmSubmitOptions> slurm;
  double poll_seconds = 30;
  // Local workers only. Given: run by /bin/sh -c after each finished task,
  // once the data file is exported and the repairs queued, with
  // RODFLOW_CAMPAIGN (the campaign file), RODFLOW_DB, RODFLOW_WORKDIR,
  // RODFLOW_DATA (the data file, "" for none), RODFLOW_DONE and
  // RODFLOW_FAILED (task counts) in its environment. A non-zero exit is
  // reported and the run goes on.
  std::string after_task;
  // Local workers only: when a task fails during this run, stop the other
  // workers (as for SIGTERM: they checkpoint and hand their tasks back) and
  // end with exit code 1 instead of running the rest of the queue.
  bool stop_on_failure = false;
};

// With slurm: the same, through `slurm submit` and `ingest`; a stopped run
// leaves the array jobs running (a second run ingests them and goes on).
// A queued task that Slurm cannot take (a chain whose parent ran under a
// local worker) ends the run with an error naming the way out.
// Exit code: 0 when every task of the study is done, 1 when some failed
// (named by the status printed at the end; with stop_on_failure, at the
// first one), 128 + signal when stopped by SIGINT or SIGTERM (the workers
// stopped first, the data exported).
int run_study(const Study& s, const StudyRunOptions& o);

}  // namespace rodflow::jobrunner
