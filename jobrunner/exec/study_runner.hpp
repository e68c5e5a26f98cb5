// `rodflow campaign run`: a study (campaign/study.hpp) run to the end on
// this machine. It imports the study's data, queues its passes, then keeps
// up to `workers` child processes `rodflow worker --max-tasks 1
// --until-empty` going (the worker of exec/worker.hpp, one task each) until
// the queue is empty; after each one it exports the data file and queues
// the repairs the new results call for. Resumable at any point: a second run
// adds nothing and runs what is left; a killed run's workers get SIGTERM
// (they checkpoint and hand their task back) and the next run resumes them.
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
};

// With slurm: the same, through `slurm submit` and `ingest`; a stopped run
// leaves the array jobs running (a second run ingests them and goes on).
// A queued task that Slurm cannot take (a chain whose parent ran under a
// local worker) ends the run with an error naming the way out.
// Exit code: 0 when every task of the study is done, 1 when some failed
// (named by the status printed at the end), 128 + signal when stopped by
// SIGINT or SIGTERM (the workers stopped first, the data exported).
int run_study(const Study& s, const StudyRunOptions& o);

}  // namespace rodflow::jobrunner
