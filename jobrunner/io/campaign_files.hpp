// The files of a campaign run by a batch scheduler (Slurm). Compute nodes
// never open the SQLite database: `rodflow slurm submit` writes what a task
// needs into its directory, the array element (`rodflow run-task`) writes
// its state and result next to it, and `rodflow ingest` loads the results.
//
//   CAMPAIGN_DIR/tasks/task-ID/task.json     id, hash, parent (written by submit)
//                              params.json   the canonical parameters (hash input)
//                              state.json    running | requeued | stopped | failed (run-task)
//                              checkpoint.h5, checkpoint.prev.h5, output.h5
//                              result.json   the results row (temp, fsync, rename)
//   CAMPAIGN_DIR/arrays/N.sh                 the sbatch array script
//   CAMPAIGN_DIR/arrays/N.tasks              one line per element: its task dirs (tab separated)
//   CAMPAIGN_DIR/arrays/N.job                the array job id
//   CAMPAIGN_DIR/logs/N-INDEX.log            the element's stdout and stderr
//
// Every file is a flat JSON object (parse_flat_json) written atomically.
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/shear_run.hpp"
#include "store.hpp"

namespace rodflow::jobrunner {

// A task directory whose files are missing, unreadable, truncated, or do not
// agree with each other (hash, id): the message names the file and why.
class TaskFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Writes `text` to `path` atomically: a temporary file in the same
// directory, fsynced, renamed over path, the directory fsynced.
void write_file_atomic(const std::string& path, const std::string& text);
// The whole file; throws TaskFileError if it cannot be read.
std::string read_file(const std::string& path);

// task.json + params.json.
struct TaskFile {
  std::int64_t task_id = 0;
  std::string hash;  // params_hash of params
  RunParams params;
  std::optional<std::int64_t> parent_id;
  std::string parent_dir;  // the parent's task dir (warm start); "" if none
};
void write_task_files(const std::string& dir, const TaskFile& t);
// Reads both files and checks that params.json hashes to task.json's hash.
TaskFile read_task_files(const std::string& dir);

// state.json: where the element stands, for `slurm status` and `ingest`.
struct TaskStatus {
  std::string state;          // running, requeued, stopped, failed
  std::string detail;         // progress text, or the failure's reason
  bool deterministic = true;  // failed: would fail the same way again
  std::int64_t step = 0;      // the newest checkpoint's step
  std::string element;        // "JOB_INDEX" of the Slurm element ("" outside Slurm)
  int restarts = 0;           // SLURM_RESTART_COUNT
  std::string host;
  double updated = 0.0;  // unix seconds
};
void write_task_state(const std::string& dir, const TaskStatus& s);
std::optional<TaskStatus> read_task_state(const std::string& dir);  // nullopt: no file

// result.json: the task's results row, bound to its id and hash, with a
// checksum over every key and value.
struct ResultFile {
  std::int64_t task_id = 0;
  std::string hash;
  std::string element;
  int restarts = 0;
  db::ResultRow row;
};
std::string result_path(const std::string& dir);
void write_result_file(const std::string& dir, const ResultFile& r);
// Throws TaskFileError for a missing, truncated or altered file (bad
// checksum, unknown column).
ResultFile read_result_file(const std::string& dir);

// The elements of the campaign's arrays, as written by `slurm submit`.
struct Element {
  int array = 0;                  // N of arrays/N.*
  std::string job;                // the array job id ("" before sbatch answered)
  int index = 0;                  // the array index
  std::vector<std::string> dirs;  // its task dirs, in run order
  std::string log;                // logs/N-INDEX.log
};
std::vector<Element> read_elements(const std::string& campaign_dir);

// CAMPAIGN_DIR/tasks/task-ID (absolute).
std::string campaign_task_dir(const std::string& campaign_dir, std::int64_t id);

}  // namespace rodflow::jobrunner
