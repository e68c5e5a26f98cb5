// A campaign on a Slurm cluster: `rodflow slurm submit` hands the queued
// tasks to sbatch array jobs with per-task directories (io/campaign_files.hpp),
// `rodflow slurm status` shows each task from its files and squeue, and
// `rodflow ingest` loads the finished results into the database, idempotently.
//
// Warm-start chains: one array element runs a whole chain, in order (its
// task dirs on one line of arrays/N.tasks), so that each task starts from
// the final state of the one before on the same node.
#pragma once

#include <string>
#include <vector>

namespace rodflow::jobrunner {

// The longest --grace-seconds: Slurm takes the time of --signal=B:SIG@TIME
// as an integer from 0 to 65535 seconds (sbatch(1), --signal); below 1 s
// the element could not checkpoint before its time limit.
constexpr int kMaxGraceSeconds = 65535;

struct SlurmSubmitOptions {
  std::string db, dir;
  std::string partition, time;  // passed to sbatch as given ("" : the cluster's default)
  int max_parallel = 0;         // %M of --array (0: no limit)
  int cpus_per_task = 1;        // also the task's --threads
  std::vector<std::string> sbatch_args;
  bool dry_run = false;
  int grace_seconds = 300;  // --signal=B:USR1@grace: checkpoint and requeue
  int max_array_size = 0;   // 0: the cluster's MaxArraySize (scontrol show config)
  double checkpoint_minutes = 10;
  double heartbeat_seconds = 60;
};
int slurm_submit(const SlurmSubmitOptions& o);

struct SlurmStatusOptions {
  std::string dir;
};
int slurm_status(const SlurmStatusOptions& o);

struct IngestOptions {
  std::string db, dir;
  int max_attempts = 3;  // a retryable element failure queues the task again below this
};
int ingest(const IngestOptions& o);

}  // namespace rodflow::jobrunner
