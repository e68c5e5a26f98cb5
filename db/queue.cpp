// The store's queue: submit, claim (with the lease and its fence),
// heartbeat, checkpoints, fail, release, cancel, retry, the Slurm hand-over,
// and the reads of tasks and attempts.
#include <signal.h>

#include <array>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <random>
#include <variant>

#include "sqlite.hpp"
#include "store.hpp"
#include "store_internal.hpp"

namespace rodflow::db {

std::pair<std::int64_t, bool> Store::submit(const TaskSpec& spec) {
  const std::string w = what("submit");
  if (spec.hash.empty()) throw StoreError(w + ": the parameter hash is empty");
  sqlite3* db = db_.get();
  const std::string now = iso8601_utc(clock_());
  Transaction tx(db, w);
  if (spec.parent_id) {
    Statement p(db, "SELECT 1 FROM tasks WHERE id = ?", w);
    p.bind_int64(1, *spec.parent_id);
    if (!p.step()) {
      throw StoreError(w + ": parent task " + std::to_string(*spec.parent_id) + " does not exist");
    }
  }
  Statement ins(db,
                "INSERT INTO tasks (q, inertial, seed, params_json, params_hash, state, "
                "attempts, parent_id, submitted_at, updated_at) "
                "VALUES (?, ?, ?, ?, ?, 'queued', 0, ?, ?, ?) "
                "ON CONFLICT (params_hash) DO NOTHING",
                w);
  bind_task_insert(ins, spec, now);
  ins.run();
  std::pair<std::int64_t, bool> out;
  if (sqlite3_changes(db) == 1) {
    out = {sqlite3_last_insert_rowid(db), true};
  } else {
    Statement s(db, "SELECT id FROM tasks WHERE params_hash = ?", w);
    s.bind_text(1, spec.hash);
    if (!s.step()) throw StoreError(w + ": insert ignored but no task has hash " + spec.hash);
    out = {s.column_int64(0), false};
  }
  tx.commit();
  return out;
}

void Store::fail_orphans(double now) {
  // One generation per pass: a failed child fails its own children next.
  const std::string w = what("fail the children of failed tasks");
  for (;;) {
    Statement s(db_.get(),
                "UPDATE tasks SET state = 'failed', "
                "last_error = 'parent task ' || parent_id || ' failed', updated_at = ? "
                "WHERE state = 'queued' AND parent_id IN "
                "(SELECT id FROM tasks WHERE state IN ('failed', 'cancelled'))",
                w);
    s.bind_text(1, iso8601_utc(now));
    s.run();
    if (sqlite3_changes(db_.get()) == 0) break;
  }
}

void Store::close_attempt(std::int64_t task_id, std::int64_t attempt_id, std::string_view outcome,
                          double now, std::string_view op) {
  Statement s(db_.get(),
              "UPDATE attempts SET outcome = ?, ended_at = ? "
              "WHERE id = ? AND task_id = ? AND outcome = 'running'",
              what(op));
  s.bind_text(1, outcome)
      .bind_text(2, iso8601_utc(now))
      .bind_int64(3, attempt_id)
      .bind_int64(4, task_id);
  s.run();
  if (sqlite3_changes(db_.get()) != 1) {
    throw StoreError(what(op) + ": attempt " + std::to_string(attempt_id) +
                     " is not the open attempt of task " + std::to_string(task_id));
  }
}

namespace {

// A task that claim may take: queued, or running and perhaps lost.
struct Candidate {
  std::int64_t id;
  bool queued;
  std::string owner;
  bool lease_null;
  double lease_expiry;
  int attempts;
};

// Queued and running tasks, not held by a batch scheduler, whose parent (if
// any) is done; by id.
std::vector<Candidate> claim_candidates(sqlite3* db, const std::string& w) {
  std::vector<Candidate> candidates;
  Statement s(db,
              "SELECT t.id, t.state, t.lease_owner, t.lease_expiry, t.attempts FROM tasks t "
              "LEFT JOIN tasks p ON p.id = t.parent_id "
              "WHERE t.state IN ('queued', 'running') "
              "AND NOT (t.state = 'running' AND t.slurm_job IS NOT NULL) "
              "AND (t.parent_id IS NULL OR p.state = 'done') ORDER BY t.id",
              w);
  while (s.step()) {
    candidates.push_back({s.column_int64(0), s.column_text(1) == "queued", s.column_text(2),
                          s.is_null(3), s.is_null(3) ? 0.0 : s.column_double(3),
                          static_cast<int>(s.column_int64(4))});
  }
  return candidates;
}

// Running: reclaimable if its lease expired, or if its owner is a process
// of this host that no longer exists.
bool is_lost(const Candidate& c, const std::string& host, double now) {
  const auto [owner_host, owner_pid] = split_owner(c.owner);
  return c.lease_null || c.lease_expiry < now || (owner_host == host && process_gone(owner_pid));
}

// The attempt still open on task `id` (a previous holder's), if any, ends 'lost'.
void lose_open_attempt(sqlite3* db, std::int64_t id, const std::string& stamp,
                       const std::string& w) {
  Statement s(db,
              "UPDATE attempts SET outcome = 'lost', ended_at = ? "
              "WHERE task_id = ? AND outcome = 'running'",
              w);
  s.bind_text(1, stamp).bind_int64(2, id);
  s.run();
}

// Its worker died on every attempt (killed, crashed, out of memory): a crash
// loop, not a task to try again.
void fail_crash_loop(sqlite3* db, const Candidate& c, int max_attempts, const std::string& now_text,
                     const std::string& w) {
  lose_open_attempt(db, c.id, now_text, w);
  Statement f(db,
              "UPDATE tasks SET state = 'failed', lease_owner = NULL, lease_token = NULL, "
              "lease_expiry = NULL, last_error = ?, updated_at = ? WHERE id = ?",
              w);
  f.bind_text(1, "worker died " + std::to_string(c.attempts) +
                     " time(s) running it (killed, "
                     "crashed or out of memory; --max-attempts " +
                     std::to_string(max_attempts) + "); last attempt by " + c.owner)
      .bind_text(2, now_text)
      .bind_int64(3, c.id);
  f.run();
}

// The first queued or lost candidate; lost ones that spent max_attempts
// already (max_attempts > 0) are failed on the way and appended to
// crash_failed.
std::optional<std::int64_t> choose_task(sqlite3* db, const std::vector<Candidate>& candidates,
                                        const std::string& host, double now,
                                        const std::string& now_text, int max_attempts,
                                        std::vector<std::int64_t>* crash_failed,
                                        const std::string& w) {
  for (const auto& c : candidates) {
    if (c.queued) return c.id;
    if (!is_lost(c, host, now)) continue;
    if (max_attempts > 0 && c.attempts >= max_attempts) {
      fail_crash_loop(db, c, max_attempts, now_text, w);
      if (crash_failed != nullptr) crash_failed->push_back(c.id);
      continue;
    }
    return c.id;
  }
  return std::nullopt;
}

// Task `id` running under `owner` with lease `token` until now + lease_seconds.
void take_lease(sqlite3* db, std::int64_t id, const std::string& owner, const std::string& token,
                double now, double lease_seconds, const std::string& stamp, const std::string& w) {
  Statement s(db,
              "UPDATE tasks SET state = 'running', attempts = attempts + 1, lease_owner = ?, "
              "lease_token = ?, lease_expiry = ?, heartbeat = ?, updated_at = ? WHERE id = ?",
              w);
  s.bind_text(1, owner)
      .bind_text(2, token)
      .bind_double(3, now + lease_seconds)
      .bind_double(4, now)
      .bind_text(5, stamp)
      .bind_int64(6, id);
  s.run();
}

// A new attempt on task `id`, resumed from its checkpoint step; its id.
std::int64_t open_new_attempt(sqlite3* db, std::int64_t id, const std::string& host, int pid,
                              const std::string& owner, const std::string& stamp,
                              const std::string& w) {
  Statement s(db,
              "INSERT INTO attempts (task_id, host, pid, owner, started_at, resumed_from_step, "
              "outcome) SELECT id, ?, ?, ?, ?, checkpoint_step, 'running' FROM tasks "
              "WHERE id = ?",
              w);
  s.bind_text(1, host).bind_int64(2, pid).bind_text(3, owner);
  s.bind_text(4, stamp).bind_int64(5, id);
  s.run();
  return sqlite3_last_insert_rowid(db);
}

}  // namespace

std::optional<Claim> Store::claim(const std::string& host, int pid, double lease_seconds,
                                  int max_attempts, std::vector<std::int64_t>* crash_failed) {
  const std::string w = what("claim");
  if (host.empty()) throw StoreError(w + ": the host name is empty");
  check_lease_seconds(lease_seconds, w);
  sqlite3* db = db_.get();
  Transaction tx(db, w);
  const double now = clock_();
  const std::string now_text = iso8601_utc(now);
  fail_orphans(now);

  const std::optional<std::int64_t> chosen =
      choose_task(db, claim_candidates(db, w), host, now, now_text, max_attempts, crash_failed, w);
  if (!chosen) {
    tx.commit();  // keeps the orphans and crash loops failed above
    return std::nullopt;
  }

  const std::int64_t id = *chosen;
  const std::string owner = host + ":" + std::to_string(pid);
  const std::string token = random_token();
  lose_open_attempt(db, id, now_text, w);
  take_lease(db, id, owner, token, now, lease_seconds, now_text, w);
  Claim c;
  c.attempt_id = open_new_attempt(db, id, host, pid, owner, now_text, w);
  c.token = token;
  auto t = task(id);
  if (!t) throw StoreError(w + ": task " + std::to_string(id) + " vanished during its claim");
  c.task = std::move(*t);
  tx.commit();
  return c;
}

bool Store::heartbeat(std::int64_t id, const std::string& token, double progress,
                      const std::string& progress_text, double lease_seconds) {
  const std::string w = what("heartbeat");
  check_lease_seconds(lease_seconds, w);
  const double now = clock_();
  Statement s(db_.get(),
              "UPDATE tasks SET progress = ?, progress_text = ?, heartbeat = ?, lease_expiry = ?, "
              "updated_at = ?" +
                  std::string(kFence),
              w);
  s.bind_double(1, progress)
      .bind_text(2, progress_text)
      .bind_double(3, now)
      .bind_double(4, now + lease_seconds)
      .bind_text(5, iso8601_utc(now))
      .bind_int64(6, id)
      .bind_text(7, token);
  s.run();
  return sqlite3_changes(db_.get()) == 1;
}

bool Store::record_checkpoint(std::int64_t id, const std::string& token, const std::string& path,
                              std::int64_t step) {
  const std::string w = what("record_checkpoint");
  Statement s(db_.get(),
              "UPDATE tasks SET checkpoint_path = ?, checkpoint_step = ?, updated_at = ?" +
                  std::string(kFence),
              w);
  s.bind_text(1, path)
      .bind_int64(2, step)
      .bind_text(3, iso8601_utc(clock_()))
      .bind_int64(4, id)
      .bind_text(5, token);
  s.run();
  return sqlite3_changes(db_.get()) == 1;
}

void Store::append_error(std::int64_t id, const std::string& text) {
  const std::string w = what("append_error");
  Transaction tx(db_.get(), w);
  Statement s(db_.get(),
              "UPDATE tasks SET last_error = COALESCE(last_error, '') || ? WHERE id = ? AND "
              "state = 'failed'",
              w);
  s.bind_text(1, text).bind_int64(2, id);
  s.run();
  tx.commit();
}

std::optional<std::int64_t> Store::task_id_of_hash(const std::string& hash) const {
  Statement s(db_.get(), "SELECT id FROM tasks WHERE params_hash = ?", what("task_id_of_hash"));
  s.bind_text(1, hash);
  if (!s.step()) return std::nullopt;
  return s.column_int64(0);
}

bool Store::fail(std::int64_t id, const std::string& token, std::int64_t attempt_id,
                 const std::string& error, bool deterministic, int max_attempts) {
  const std::string w = what("fail");
  if (max_attempts < 1) {
    throw StoreError(w + ": max_attempts = " + std::to_string(max_attempts) + "; it must be >= 1");
  }
  sqlite3* db = db_.get();
  Transaction tx(db, w);
  const double now = clock_();
  {
    Statement s(db,
                "UPDATE tasks SET state = CASE WHEN ? OR attempts >= ? THEN 'failed' "
                "ELSE 'queued' END, last_error = ?, lease_owner = NULL, lease_token = NULL, "
                "lease_expiry = NULL, slurm_job = NULL, slurm_index = NULL, updated_at = ?" +
                    std::string(kFence),
                w);
    s.bind_int64(1, deterministic ? 1 : 0)
        .bind_int64(2, max_attempts)
        .bind_text(3, error)
        .bind_text(4, iso8601_utc(now))
        .bind_int64(5, id)
        .bind_text(6, token);
    s.run();
    if (sqlite3_changes(db) != 1) return false;
  }
  close_attempt(id, attempt_id, "failed", now, "fail");
  fail_orphans(now);
  tx.commit();
  return true;
}

bool Store::release(std::int64_t id, const std::string& token, std::int64_t attempt_id) {
  const std::string w = what("release");
  sqlite3* db = db_.get();
  Transaction tx(db, w);
  const double now = clock_();
  {
    Statement s(db,
                "UPDATE tasks SET state = 'queued', attempts = MAX(attempts - 1, 0), "
                "lease_owner = NULL, lease_token = NULL, lease_expiry = NULL, slurm_job = NULL, "
                "slurm_index = NULL, updated_at = ?" +
                    std::string(kFence),
                w);
    s.bind_text(1, iso8601_utc(now)).bind_int64(2, id).bind_text(3, token);
    s.run();
    if (sqlite3_changes(db) != 1) return false;
  }
  close_attempt(id, attempt_id, "released", now, "release");
  tx.commit();
  return true;
}

int Store::cancel(const Filter& f) {
  const std::string w = what("cancel");
  const Where where = where_of(f, "");
  sqlite3* db = db_.get();
  Transaction tx(db, w);
  const double now = clock_();
  const std::string stamp = iso8601_utc(now);
  {
    Statement s(db,
                "UPDATE attempts SET outcome = 'cancelled', ended_at = ? "
                "WHERE outcome = 'running' AND task_id IN "
                "(SELECT id FROM tasks WHERE state = 'running'" +
                    where.sql + ")",
                w);
    s.bind_text(1, stamp);
    bind_where(s, 2, where);
    s.run();
  }
  int n = 0;
  {
    Statement s(db,
                "UPDATE tasks SET state = 'cancelled', lease_owner = NULL, lease_token = NULL, "
                "lease_expiry = NULL, updated_at = ? WHERE state IN ('queued', 'running')" +
                    where.sql,
                w);
    s.bind_text(1, stamp);
    bind_where(s, 2, where);
    s.run();
    n = sqlite3_changes(db);
  }
  fail_orphans(now);
  tx.commit();
  return n;
}

int Store::retry(const Filter& f) {
  const std::string w = what("retry");
  const Where where = where_of(f, "");
  Statement s(db_.get(),
              "UPDATE tasks SET state = 'queued', attempts = 0, slurm_job = NULL, "
              "slurm_index = NULL, updated_at = ? WHERE state IN ('failed', 'cancelled')" +
                  where.sql,
              w);
  s.bind_text(1, iso8601_utc(clock_()));
  bind_where(s, 2, where);
  s.run();
  return sqlite3_changes(db_.get());
}

std::optional<Claim> Store::hand_over(std::int64_t id, const std::string& owner,
                                      const std::string& task_dir) {
  const std::string w = what("hand_over");
  if (owner.empty()) throw StoreError(w + ": the owner is empty");
  sqlite3* db = db_.get();
  Transaction tx(db, w);
  const double now = clock_();
  const std::string token = random_token();
  const std::string stamp = iso8601_utc(now);
  {
    Statement s(
        db,
        "UPDATE tasks SET state = 'running', attempts = attempts + 1, lease_owner = ?, "
        "lease_token = ?, lease_expiry = NULL, heartbeat = ?, slurm_job = '', "
        "slurm_index = NULL, task_dir = ?, updated_at = ? WHERE id = ? AND state = 'queued'",
        w);
    s.bind_text(1, owner).bind_text(2, token).bind_double(3, now).bind_text(4, task_dir);
    s.bind_text(5, stamp).bind_int64(6, id);
    s.run();
    if (sqlite3_changes(db) != 1) return std::nullopt;
  }
  {
    Statement s(db,
                "INSERT INTO attempts (task_id, host, pid, owner, started_at, resumed_from_step, "
                "outcome) SELECT id, 'slurm', 0, ?, ?, checkpoint_step, 'running' FROM tasks "
                "WHERE id = ?",
                w);
    s.bind_text(1, owner).bind_text(2, stamp).bind_int64(3, id);
    s.run();
  }
  Claim c;
  c.attempt_id = sqlite3_last_insert_rowid(db);
  c.token = token;
  auto t = task(id);
  if (!t) throw StoreError(w + ": task " + std::to_string(id) + " vanished during its hand-over");
  c.task = std::move(*t);
  tx.commit();
  return c;
}

bool Store::record_element(std::int64_t id, const std::string& token, const std::string& job,
                           std::int64_t index) {
  const std::string w = what("record_element");
  if (job.empty()) throw StoreError(w + ": the job id is empty");
  const double now = clock_();
  sqlite3* db = db_.get();
  Transaction tx(db, w);
  const std::string owner = "slurm:" + job + "_" + std::to_string(index);
  {
    Statement s(db,
                "UPDATE tasks SET slurm_job = ?, slurm_index = ?, lease_owner = ?, updated_at = ?" +
                    std::string(kFence),
                w);
    s.bind_text(1, job).bind_int64(2, index).bind_text(3, owner).bind_text(4, iso8601_utc(now));
    s.bind_int64(5, id).bind_text(6, token);
    s.run();
    if (sqlite3_changes(db) != 1) return false;
  }
  Statement a(db, "UPDATE attempts SET owner = ? WHERE task_id = ? AND outcome = 'running'", w);
  a.bind_text(1, owner).bind_int64(2, id);
  a.run();
  tx.commit();
  return true;
}

std::optional<std::int64_t> Store::open_attempt(std::int64_t task_id) const {
  Statement s(db_.get(),
              "SELECT id FROM attempts WHERE task_id = ? AND outcome = 'running' ORDER BY id DESC",
              what("open_attempt"));
  s.bind_int64(1, task_id);
  if (!s.step()) return std::nullopt;
  return s.column_int64(0);
}

std::vector<Task> Store::tasks(const Filter& f) const {
  const Where where = where_of(f, "");
  Statement s(db_.get(),
              "SELECT " + std::string(kTaskColumns) + " FROM tasks WHERE 1 = 1" + where.sql +
                  " ORDER BY id",
              what("tasks"));
  bind_where(s, 1, where);
  std::vector<Task> out;
  while (s.step()) out.push_back(read_task(s));
  return out;
}

std::optional<Task> Store::task(std::int64_t id) const {
  Statement s(db_.get(), "SELECT " + std::string(kTaskColumns) + " FROM tasks WHERE id = ?",
              what("task"));
  s.bind_int64(1, id);
  if (!s.step()) return std::nullopt;
  return read_task(s);
}

std::map<std::string, int> Store::counts() const {
  std::map<std::string, int> out;
  for (const auto name : kStateNames) out[std::string(name)] = 0;
  Statement s(db_.get(), "SELECT state, COUNT(*) FROM tasks GROUP BY state", what("counts"));
  while (s.step()) out[s.column_text(0)] = static_cast<int>(s.column_int64(1));
  return out;
}

std::vector<Store::Attempt> Store::attempts(std::int64_t task_id) const {
  Statement s(db_.get(),
              "SELECT id, task_id, host, pid, owner, started_at, ended_at, resumed_from_step, "
              "outcome FROM attempts WHERE task_id = ? ORDER BY id",
              what("attempts"));
  s.bind_int64(1, task_id);
  std::vector<Attempt> out;
  while (s.step()) {
    Attempt a;
    a.id = s.column_int64(0);
    a.task_id = s.column_int64(1);
    a.host = s.column_text(2);
    a.pid = static_cast<int>(s.column_int64(3));
    a.owner = s.column_text(4);
    a.started_at = s.column_text(5);
    a.ended_at = s.column_text(6);
    a.resumed_from_step = s.column_int64(7);
    a.outcome = s.column_text(8);
    out.push_back(std::move(a));
  }
  return out;
}

}  // namespace rodflow::db
