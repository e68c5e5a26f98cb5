// The task store and queue: one SQLite file shared by every worker of a
// campaign. Tasks are (Q, I, seed) runs identified by the hash of their
// canonical parameters; a worker claims one under a lease, heartbeats it,
// records checkpoints and finally completes, fails or releases it. Every
// write of a worker is fenced by its lease token, so a worker that lost its
// lease (expired and reclaimed, or cancelled) changes nothing.
//
// Concurrency: each process (or thread) opens its own Store; a Store is not
// meant to be shared between threads, nor carried across fork(). The file is
// in WAL mode; writes are BEGIN IMMEDIATE transactions retried on
// SQLITE_BUSY for up to the busy timeout (10 s).
//
// Times: leases and heartbeats are unix seconds (REAL) from the clock given
// to the constructor; submitted_at, started_at, ended_at and finished_at are
// ISO-8601 UTC text ("2024-05-01T12:00:00.000Z") of the same clock.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "errors.hpp"

struct sqlite3;

namespace rodflow::db {

// SQLite's own wait for a lock before StoreBusy (sqlite.hpp's kBusyTimeout).
std::chrono::milliseconds detail_busy_timeout() noexcept;

// Stored as text: 'queued', 'running', 'done', 'failed', 'cancelled'.
enum class TaskState { Queued, Running, Done, Failed, Cancelled };

std::string_view state_name(TaskState s) noexcept;
// The state of a name as stored; nullopt for any other text.
std::optional<TaskState> parse_task_state(std::string_view name) noexcept;

// What `submit` adds. params_json is opaque to the store; hash identifies the
// task (the caller's hash of the canonical parameters, non-empty).
struct TaskSpec {
  double q = 1.0;         // aspect ratio (dimensionless)
  double inertial = 0.0;  // inertial number I (dimensionless)
  std::uint64_t seed = 0;
  std::string params_json;
  std::string hash;
  std::optional<std::int64_t> parent_id;  // runnable only once this task is done
};

struct Task {
  std::int64_t id = 0;
  double q = 0.0, inertial = 0.0;
  std::uint64_t seed = 0;  // stored as the bit pattern of a signed 64-bit integer
  std::string params_json, hash;
  TaskState state = TaskState::Queued;
  int attempts = 0;                      // attempts spent (released ones are given back)
  std::string lease_owner, lease_token;  // "host:pid" and the fence; empty when not held
  double lease_expiry = 0.0;             // unix seconds; 0 while not held
  double heartbeat = 0.0;  // unix seconds of the last claim or heartbeat; 0 before any
  double progress = 0.0;   // as given by the worker (the store does not interpret it)
  std::string progress_text;
  std::string checkpoint_path;
  std::int64_t checkpoint_step = 0;  // 0: no checkpoint
  std::string last_error;
  std::optional<std::int64_t> parent_id;
  std::string submitted_at;  // ISO-8601 UTC
  // Handed to a batch scheduler (hand_over): the array job ("" until
  // record_element), the element's index (-1: none) and the task directory.
  std::string slurm_job;
  std::int64_t slurm_index = -1;
  std::string task_dir;
};

// A claimed task: the task as it is after the claim, its lease token and the
// id of the attempt row opened for it.
struct Claim {
  Task task;
  std::string token;
  std::int64_t attempt_id = 0;
};

// What import_done did with one imported result.
enum class ImportOutcome {
  Inserted,     // a new task, stored as done with its result
  Completed,    // a queued, failed or cancelled task of the same hash, now done
  AlreadyDone,  // the same hash is done already: left as it is
  Running,      // the same hash is running now: left as it is
};

// What `complete` stores. values: any of result_value_columns() by name;
// text: any of result_text_columns(). Missing ones are stored as NULL; an
// unknown or repeated name is a StoreError.
struct ResultRow {
  std::vector<std::pair<std::string, double>> values;
  std::vector<std::pair<std::string, std::string>> text;
};

// The text result columns a caller may set, in order: version, git_hash,
// build_type, compiler, host, extra_json, stop_reason, errors_not_converged
// (schema 6: the quantities whose error had not converged, comma separated;
// NULL for older results). (finished_at is set by the store.) The numeric ones are the file's:
// Store::result_value_columns.
std::span<const std::string_view> result_text_columns() noexcept;

// The numeric results columns that are not quantities (the bookkeeping of a
// run): strain_averaged, steps, samples, wall_seconds,
// particle_steps_per_second, strain_steady, strain_total, cpu_seconds.
std::span<const std::string_view> run_value_columns() noexcept;

// One output quantity as the caller's vocabulary declares it (table
// `quantities`): its mean is stored in results.<column>, its error in
// results.<column>_err (column empty: not a results column, e.g. only in the
// task's output.h5 and extra_json). The store knows no quantity itself.
struct QuantityColumn {
  std::string name;    // the vocabulary's name (also the HDF5 series name)
  std::string column;  // results column, or ""
  std::string unit, symbol, meaning;
  std::string applies;  // "all", "rods" (NULL for spheres) or "friction" (NULL for mu_p = 0)
  std::string fit;      // quasi-static fit: "none", "alpha" or "alpha_z"
  bool target = false;  // allowed as the target quantity of automatic stopping
  bool operator==(const QuantityColumn&) const = default;
};

// Selects tasks; every empty field matches all. q and inertial match with a
// relative tolerance of 1e-9.
struct Filter {
  std::optional<double> q;
  std::optional<double> inertial;
  std::vector<std::int64_t> ids;
  std::optional<TaskState> state;
};

// One fitted quasi-static value (table `curves`): y(I) = value +
// coefficient I^alpha over [i_min, i_max]; fit 'fixed' (alpha given) or
// 'free' (alpha fitted, alpha_error set).
struct CurveRow {
  double q = 0.0;
  std::string quantity;  // mu, n1, n2, phi, z
  std::string fit;       // "fixed" or "free"
  double value = 0.0, error = 0.0;
  double coefficient = 0.0, coefficient_error = 0.0;
  double alpha = 0.0, alpha_error = 0.0;
  double i_min = 0.0, i_max = 0.0;
  int points = 0;
  double reduced_chi2 = 0.0;
  // The fixed fit's form systematic (schema 7): the largest shift of `value`
  // under another form of the fit; NaN (stored NULL) where none was made.
  double form_systematic = std::numeric_limits<double>::quiet_NaN();
  double friction = 0.0;  // the interparticle friction mu_p of the fitted runs (schema 8)
};

// Unix seconds now (system clock).
double unix_now();

class Store {
 public:
  using Clock = std::function<double()>;  // unix seconds

  // Opens or creates the database file and creates or migrates the schema
  // (PRAGMA user_version). Throws StoreError if the file cannot be opened or
  // its schema is newer than this code. The results table then has the
  // columns of the file (at least those of schema 1); declare_quantities
  // adds the vocabulary's.
  explicit Store(const std::string& path, Clock clock = unix_now);
  ~Store();
  Store(Store&&) noexcept;
  Store& operator=(Store&&) noexcept;
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;

  // Adds a task unless one with the same hash exists: {id, inserted}; the id
  // is the existing task's when not inserted. A parent_id that names no task
  // is a StoreError.
  std::pair<std::int64_t, bool> submit(const TaskSpec& spec);

  // Claims the runnable task of lowest id in one transaction. Runnable: a
  // queued task; a running task whose lease has expired; a running task
  // whose lease owner is `host:<pid>` with this host and a pid that no
  // longer exists (kill(pid, 0) fails with ESRCH). A task with a parent is
  // runnable only once the parent is done; queued tasks whose parent failed
  // or was cancelled are failed first ("parent task N failed"). The claim
  // sets the lease (owner "host:pid", a fresh random token, expiry now +
  // lease_seconds), attempts += 1, closes any attempt still open on the
  // task with outcome 'lost', and opens a new attempt (resumed_from_step =
  // the task's checkpoint step). A running task handed to a batch scheduler
  // (hand_over) is never runnable. nullopt when nothing is runnable.
  // Preconditions: host non-empty, lease_seconds > 0 (seconds).
  // max_attempts > 0: a lost running task (expired lease or dead owner) that
  // has spent max_attempts attempts already is failed instead ("worker died
  // N times"), its id appended to crash_failed, and the search goes on.
  std::optional<Claim> claim(const std::string& host, int pid, double lease_seconds,
                             int max_attempts = 0,
                             std::vector<std::int64_t>* crash_failed = nullptr);
  // Appends text to a failed task's last_error (e.g. the last log lines).
  void append_error(std::int64_t id, const std::string& text);

  // Fenced writes: each changes nothing and returns false unless task `id`
  // is running with exactly this lease token.

  // Records progress and extends the lease to now + lease_seconds.
  bool heartbeat(std::int64_t id, const std::string& token, double progress,
                 const std::string& progress_text, double lease_seconds);
  // Records the newest checkpoint (file path, simulation step).
  bool record_checkpoint(std::int64_t id, const std::string& token, const std::string& path,
                         std::int64_t step);
  // In one transaction: stores (replaces) the results row, task done, lease
  // cleared, attempt outcome 'done' with its end time. A bad column name or
  // an attempt_id that is not the open attempt of this task is a StoreError
  // (nothing is changed).
  bool complete(std::int64_t id, const std::string& token, std::int64_t attempt_id,
                const ResultRow& r);
  // Fails the attempt (outcome 'failed') and records the error. A
  // deterministic failure fails the task at once; otherwise it is queued
  // again while attempts < max_attempts, else failed. Queued descendants of
  // a failed task are failed too. Precondition: max_attempts >= 1.
  bool fail(std::int64_t id, const std::string& token, std::int64_t attempt_id,
            const std::string& error, bool deterministic, int max_attempts);
  // Hands the task back without spending an attempt (SIGINT/SIGTERM): state
  // queued, attempts -= 1, lease cleared (and any hand-over to a batch
  // scheduler), attempt outcome 'released'.
  bool release(std::int64_t id, const std::string& token, std::int64_t attempt_id);

  // Hands queued task `id` to a batch scheduler (Slurm) in one transaction:
  // state running under `owner` ("slurm:..."), a fresh lease token with no
  // expiry (claim never takes a task so held), attempts += 1, an attempt
  // opened (host "slurm", pid 0), slurm_job '' and task_dir recorded. The
  // returned claim's token fences the later complete / fail / release (by
  // `ingest`, or release when the submission fails). nullopt when the task
  // is not queued.
  std::optional<Claim> hand_over(std::int64_t id, const std::string& owner,
                                 const std::string& task_dir);
  // Records the array job id and index of a handed-over task (fenced); the
  // owner becomes "slurm:JOB_INDEX".
  bool record_element(std::int64_t id, const std::string& token, const std::string& job,
                      std::int64_t index);
  // The id of the task's open attempt (outcome 'running'), if any.
  std::optional<std::int64_t> open_attempt(std::int64_t task_id) const;

  // Queued or running matching tasks -> cancelled (lease cleared, the open
  // attempt closed 'cancelled'; the holder's next fenced write fails).
  // Queued descendants of cancelled tasks are failed. Returns the count.
  int cancel(const Filter& f);
  // Failed or cancelled matching tasks -> queued with attempts = 0, no
  // longer held by a batch scheduler; last_error, the checkpoint and the
  // task directory are kept. Returns the count.
  int retry(const Filter& f);

  // Stores a result computed elsewhere (committed campaign data, another
  // database) as a done task, by its hash: a new task, or a waiting task of
  // the same hash completed; a done or running one is left as it is. No
  // lease or attempt is involved. finished_at empty: now.
  std::pair<std::int64_t, ImportOutcome> import_done(const TaskSpec& spec, const ResultRow& r,
                                                     const std::string& finished_at);
  std::optional<std::int64_t> task_id_of_hash(const std::string& hash) const;

  std::vector<Task> tasks(const Filter& f) const;  // by id
  std::optional<Task> task(std::int64_t id) const;
  std::map<std::string, int> counts() const;  // every state name, 0 included

  // A done task's results joined with the task. values: every
  // result_value_columns() entry in order, NaN where NULL; text: every
  // result_text_columns() entry in order then finished_at, "" where NULL.
  struct ResultRecord {
    std::int64_t task_id = 0;
    double q = 0.0, inertial = 0.0;
    std::uint64_t seed = 0;
    double friction = 0.0;  // the task's mu_p (its parameters' friction; 0: frictionless)
    std::vector<std::pair<std::string, double>> values;
    std::vector<std::pair<std::string, std::string>> text;
    // The value of a numeric column by name; NaN if NULL or not a column.
    double value(std::string_view name) const noexcept {
      for (const auto& [k, v] : values)
        if (k == name) return v;
      return std::numeric_limits<double>::quiet_NaN();
    }
  };
  std::vector<ResultRecord> results(const Filter& f) const;  // by task id

  // Makes the file hold the caller's vocabulary: every quantity in table
  // `quantities` (name, position = index in `quantities`, results column,
  // unit, symbol, meaning, applies, fit, target), a REAL column pair
  // <column>, <column>_err in `results` for each one with a column (added by
  // ALTER TABLE when missing: old files keep their rows, new columns are
  // NULL there), and the views results_by_point (seed means per (Q, I)) and
  // results_long (one row per task and quantity: task_id, q, inertial, seed,
  // quantity, unit, mean, error) over every quantity of the table. Rows of
  // quantities the caller does not declare (a newer build's) are kept.
  // Writes nothing when the file already holds exactly this. A column name
  // must be an SQL identifier ([a-z_][a-z0-9_]*) and not a bookkeeping
  // column: a StoreError otherwise.
  void declare_quantities(const std::vector<QuantityColumn>& quantities);
  // The quantities of the file's `quantities` table, by position.
  std::vector<QuantityColumn> quantities() const;
  // The numeric columns of the file's results table, in table order (the
  // quantity columns of schema 1, then the bookkeeping columns, then the
  // columns declare_quantities added): what ResultRow::values may name.
  const std::vector<std::string>& result_value_columns() const noexcept { return value_columns_; }

  // The campaign's settings (table settings, schema 6): key -> text, e.g.
  // its fit window. setting() is empty when the key was never set.
  void set_setting(const std::string& key, const std::string& value);
  std::optional<std::string> setting(const std::string& key) const;

  // Replaces the whole curves table in one transaction.
  void replace_curves(const std::vector<CurveRow>& rows);
  std::vector<CurveRow> curves() const;

  // outcome: 'running', 'done', 'failed', 'released', 'lost' (reclaimed
  // after its lease expired or its process died) or 'cancelled'.
  struct Attempt {
    std::int64_t id = 0, task_id = 0;
    std::string host;
    int pid = 0;
    std::string owner, started_at, ended_at;  // ended_at empty while running
    std::int64_t resumed_from_step = 0;
    std::string outcome;
  };
  std::vector<Attempt> attempts(std::int64_t task_id) const;  // by id

  const std::string& path() const noexcept { return path_; }

 private:
  struct CloseConnection {
    void operator()(sqlite3* db) const noexcept;
  };

  std::string what(std::string_view op) const;
  void migrate();
  void read_value_columns();
  void fail_orphans(double now);
  void close_attempt(std::int64_t task_id, std::int64_t attempt_id, std::string_view outcome,
                     double now, std::string_view op);

  std::string path_;
  Clock clock_;
  std::unique_ptr<sqlite3, CloseConnection> db_;
  std::vector<std::string> value_columns_;
};

}  // namespace rodflow::db
