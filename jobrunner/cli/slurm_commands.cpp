#include "cli/slurm_commands.hpp"

#include <memory>

#include "cli/checks.hpp"
#include "exec/run_task.hpp"
#include "exec/slurm.hpp"

namespace rodflow::jobrunner {

void add_run_task_command(Commands& commands) {
  auto o = std::make_shared<RunTaskOptions>();
  CLI::App* app = commands.app().add_subcommand(
      "run-task",
      "run task directories written by `slurm submit` (what a Slurm array element runs)");
  app->add_option("--task-dir", o->dirs, "task directory (repeat for a warm-start chain, in order)")
      ->required()
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->check(CLI::ExistingDirectory);
  app->add_option("--checkpoint-minutes", o->checkpoint_minutes,
                  "wall time between checkpoints, minutes")
      ->capture_default_str()
      ->check(checkpoint_minutes());
  app->add_option("--heartbeat-seconds", o->heartbeat_seconds,
                  "wall time between two updates of state.json")
      ->capture_default_str()
      ->check(heartbeat_seconds());
  app->add_option("--threads", o->threads, "cores for each task")
      ->capture_default_str()
      ->check(thread_count());
  app->add_flag("--no-requeue", o->no_requeue,
                "on USR1 checkpoint and stop without `scontrol requeue`");
  commands.add({app, [o] { return run_task_command(*o); }, nullptr, {}});
}

void add_slurm_command(Commands& commands) {
  CLI::App* slurm =
      commands.app().add_subcommand("slurm", "run a campaign's tasks as Slurm array jobs");
  slurm->require_subcommand(1);

  auto sub = std::make_shared<SlurmSubmitOptions>();
  CLI::App* submit = slurm->add_subcommand(
      "submit", "write a directory per queued task and submit sbatch array jobs for them");
  submit->add_option("--db", sub->db, "SQLite database file")
      ->required()
      ->check(existing_database());
  submit
      ->add_option("--dir", sub->dir, "campaign directory, on a file system the compute nodes see")
      ->required()
      ->check(non_empty());
  submit->add_option("--partition", sub->partition, "sbatch --partition");
  submit->add_option("--time", sub->time, "sbatch --time of each element (e.g. 12:00:00)");
  submit
      ->add_option("--max-parallel", sub->max_parallel,
                   "at most this many elements at once (%M of --array; 0: no limit)")
      ->capture_default_str()
      ->check(integer_in(0, 1000000));
  submit
      ->add_option("--cpus-per-task", sub->cpus_per_task,
                   "sbatch --cpus-per-task, also the threads of each task")
      ->capture_default_str()
      ->check(thread_count());
  submit
      ->add_option("--sbatch-arg", sub->sbatch_args,
                   "one more sbatch option, as an #SBATCH line (repeatable)")
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->allow_extra_args(false);
  submit->add_flag("--dry-run", sub->dry_run, "print the scripts; write and submit nothing");
  submit
      ->add_option("--grace-seconds", sub->grace_seconds,
                   "USR1 this long before the time limit: checkpoint and requeue")
      ->capture_default_str()
      ->check(integer_in(1, kMaxGraceSeconds));
  submit
      ->add_option("--max-array-size", sub->max_array_size,
                   "elements per array job (0: the cluster's MaxArraySize)")
      ->capture_default_str()
      ->check(integer_in(0, 100000000));
  submit
      ->add_option("--checkpoint-minutes", sub->checkpoint_minutes,
                   "wall time between checkpoints of a task")
      ->capture_default_str()
      ->check(checkpoint_minutes());
  submit
      ->add_option("--heartbeat-seconds", sub->heartbeat_seconds,
                   "wall time between two updates of a task's state.json")
      ->capture_default_str()
      ->check(heartbeat_seconds());
  commands.add({submit, [sub] { return slurm_submit(*sub); }, &sub->db, {}});

  auto stat = std::make_shared<SlurmStatusOptions>();
  CLI::App* status = slurm->add_subcommand(
      "status", "each task of a campaign directory: done, running, pending, failed, missing");
  status->add_option("--dir", stat->dir, "campaign directory of `slurm submit`")
      ->required()
      ->check(CLI::ExistingDirectory);
  commands.add({status, [stat] { return slurm_status(*stat); }, nullptr, {}});
}

void add_ingest_command(Commands& commands) {
  auto o = std::make_shared<IngestOptions>();
  CLI::App* app = commands.app().add_subcommand(
      "ingest", "load the finished results of a Slurm campaign directory (twice = once)");
  app->add_option("--db", o->db, "SQLite database file")->required()->check(existing_database());
  app->add_option("--dir", o->dir, "campaign directory of `slurm submit`")
      ->required()
      ->check(CLI::ExistingDirectory);
  app->add_option("--max-attempts", o->max_attempts,
                  "a retryable element failure queues the task again below this")
      ->capture_default_str()
      ->check(attempt_count());
  commands.add({app, [o] { return ingest(*o); }, &o->db, {}});
}

}  // namespace rodflow::jobrunner
