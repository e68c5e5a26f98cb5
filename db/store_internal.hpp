// Internal to the store's files: the rows and statements that the
// connection (store.cpp), the schema (schema.cpp), the queue (queue.cpp) and
// the results (results.cpp) share. Not part of the store's interface.
#pragma once

#include <array>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "sqlite.hpp"
#include "store.hpp"

namespace rodflow::db::detail {

// The results columns that are not quantities: the key, the bookkeeping of
// the run and its provenance.
inline constexpr std::array<std::string_view, 10> kBookkeepingColumns = {
    "task_id",      "finished_at",  "strain_averaged",           "steps",
    "samples",      "wall_seconds", "particle_steps_per_second", "strain_steady",
    "strain_total", "cpu_seconds"};
inline constexpr std::span<const std::string_view> kRunValueColumns(kBookkeepingColumns.begin() + 2,
                                                                    kBookkeepingColumns.end());
inline constexpr std::array<std::string_view, 8> kTextColumns = {
    "version", "git_hash",   "build_type",  "compiler",
    "host",    "extra_json", "stop_reason", "errors_not_converged"};

inline constexpr std::array<std::string_view, 5> kStateNames = {"queued", "running", "done",
                                                                "failed", "cancelled"};

// The columns read into a Task, in the order read_task expects.
inline constexpr std::string_view kTaskColumns =
    "id, q, inertial, seed, params_json, params_hash, state, attempts, lease_owner, "
    "lease_token, lease_expiry, heartbeat, progress, progress_text, checkpoint_path, "
    "checkpoint_step, last_error, parent_id, submitted_at, slurm_job, slurm_index, task_dir";

// The fence every worker write carries: parameters `id` and `token`.
inline constexpr std::string_view kFence =
    " WHERE id = ? AND state = 'running' AND lease_token = ?";

std::string iso8601_utc(double unix_seconds);
// 16 random bytes as 32 hex digits.
std::string random_token();
// "host:pid" -> (host, pid); pid 0 if it does not parse.
std::pair<std::string_view, int> split_owner(std::string_view owner);
// ESRCH only: EPERM means the process exists but belongs to someone else.
bool process_gone(int pid);
double real_or_zero(const Statement& s, int col);
TaskState state_of_text(const std::string& text);
// A task from a row of kTaskColumns.
Task read_task(const Statement& s);

// A filter as SQL conditions (each " AND ...") and the values they bind, in
// order. `table` prefixes the column names ("t." or "").
using Value = std::variant<std::int64_t, double, std::string>;
struct Where {
  std::string sql;
  std::vector<Value> values;
};
Where where_of(const Filter& f, std::string_view table);
// Binds w's values from parameter `first` on; returns the next index.
int bind_where(Statement& s, int first, const Where& w);
// Binds a task's columns to "INSERT INTO tasks (q, inertial, seed,
// params_json, params_hash, state, attempts, parent_id, submitted_at,
// updated_at) VALUES (?, ?, ?, ?, ?, <state>, 0, ?, ?, ?)".
void bind_task_insert(Statement& ins, const TaskSpec& spec, const std::string& now);
void check_lease_seconds(double lease_seconds, const std::string& what);

}  // namespace rodflow::db::detail

// The store's files use these names as their own.
namespace rodflow::db {

using detail::bind_task_insert;
using detail::bind_where;
using detail::check_lease_seconds;
using detail::exec;
using detail::iso8601_utc;
using detail::kBookkeepingColumns;
using detail::kFence;
using detail::kRunValueColumns;
using detail::kStateNames;
using detail::kTaskColumns;
using detail::kTextColumns;
using detail::process_gone;
using detail::random_token;
using detail::read_task;
using detail::real_or_zero;
using detail::split_owner;
using detail::state_of_text;
using detail::Statement;
using detail::Transaction;
using detail::Where;
using detail::where_of;

}  // namespace rodflow::db
