#include "cli/worker_command.hpp"

#include <memory>

#include "cli/checks.hpp"
#include "exec/worker.hpp"

namespace rodflow::jobrunner {

void add_worker_command(Commands& commands) {
  auto o = std::make_shared<WorkerOptions>();
  const double day = 86400;
  CLI::App* app = commands.app().add_subcommand("worker", "run queued tasks");
  app->add_option("--db", o->db, "SQLite database file")->required()->check(existing_database());
  app->add_option("--workdir", o->workdir, "checkpoints, task files and logs")
      ->capture_default_str()
      ->check(non_empty());
  app->add_flag("--until-empty", o->until_empty, "stop when the queue is empty");
  app->add_option("--max-tasks", o->max_tasks, "stop after N tasks (0: no limit)")
      ->check(integer_in(0, 1000000000));
  app->add_option("--checkpoint-minutes", o->checkpoint_minutes,
                  "wall time between checkpoints, minutes (fractions allowed)")
      ->capture_default_str()
      ->check(checkpoint_minutes());
  app->add_option("--lease-seconds", o->lease_seconds, "lease duration")
      ->capture_default_str()
      ->check(real_in(0, 7 * day, true));
  app->add_option("--heartbeat-seconds", o->heartbeat_seconds, "heartbeat interval")
      ->capture_default_str()
      ->check(heartbeat_seconds());
  app->add_option("--max-attempts", o->max_attempts, "attempts before a task fails")
      ->capture_default_str()
      ->check(attempt_count());
  app->add_option("--db-wait-seconds", o->db_wait_seconds,
                  "a database locked by another process: retry with backoff this long at most")
      ->capture_default_str()
      ->check(real_in(0, 7 * day));
  app->add_option("--poll-seconds", o->poll_seconds, "wait between two looks at an empty queue")
      ->capture_default_str()
      ->check(real_in(0, 3600, true));
  app->add_flag("--quiet", o->quiet, "log to the log file only");
  app->add_option("--threads", o->threads,
                  "cores for each task (results are bit-identical for any number)")
      ->capture_default_str()
      ->check(thread_count());
  commands.add({app, [o] { return run_worker(*o); }, &o->db, {}});
}

}  // namespace rodflow::jobrunner
