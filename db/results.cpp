// The store's results: completing a task with its results row, importing
// done results (hashes checked by the caller), reading results, and the
// fitted curves.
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

namespace {
// Inserts (or replaces) the results row of task `id`; column names come from
// our own lists, never from the caller's strings.
void insert_result(sqlite3* db, std::int64_t id, const std::string& finished_at, const ResultRow& r,
                   const std::vector<std::string>& value_columns, const std::string& w) {
  std::vector<std::string_view> columns;
  const std::vector<std::string_view> numeric(value_columns.begin(), value_columns.end());
  auto add_column = [&](std::span<const std::string_view> allowed, const std::string& name,
                        std::string_view kind) {
    for (const auto c : allowed) {
      if (c != name) continue;
      for (const auto seen : columns) {
        if (seen == c) throw StoreError(w + ": result column '" + name + "' given twice");
      }
      columns.push_back(c);
      return;
    }
    std::string list;
    for (const auto c : allowed) list += (list.empty() ? "" : ", ") + std::string(c);
    throw StoreError(w + ": unknown " + std::string(kind) + " result column '" + name +
                     "'; allowed: " + list);
  };
  for (const auto& [name, value] : r.values) add_column(numeric, name, "numeric");
  for (const auto& [name, value] : r.text) add_column(kTextColumns, name, "text");

  std::string sql = "INSERT OR REPLACE INTO results (task_id, finished_at";
  for (const auto c : columns) sql += ", " + std::string(c);
  sql += ") VALUES (?, ?";
  for (std::size_t i = 0; i < columns.size(); ++i) sql += ", ?";
  sql += ")";
  Statement ins(db, sql, w);
  ins.bind_int64(1, id).bind_text(2, finished_at);
  int i = 3;
  for (const auto& [name, value] : r.values) ins.bind_double(i++, value);  // NaN is stored as NULL
  for (const auto& [name, value] : r.text) ins.bind_text(i++, value);
  ins.run();
}
}  // namespace

bool Store::complete(std::int64_t id, const std::string& token, std::int64_t attempt_id,
                     const ResultRow& r) {
  const std::string w = what("complete");
  sqlite3* db = db_.get();
  Transaction tx(db, w);
  const double now = clock_();
  const std::string stamp = iso8601_utc(now);
  {
    Statement s(db,
                "UPDATE tasks SET state = 'done', lease_owner = NULL, lease_token = NULL, "
                "lease_expiry = NULL, updated_at = ?" +
                    std::string(kFence),
                w);
    s.bind_text(1, stamp).bind_int64(2, id).bind_text(3, token);
    s.run();
    if (sqlite3_changes(db) != 1) return false;  // rolled back by tx
  }
  close_attempt(id, attempt_id, "done", now, "complete");
  insert_result(db, id, stamp, r, value_columns_, w);
  tx.commit();
  return true;
}

std::pair<std::int64_t, ImportOutcome> Store::import_done(const TaskSpec& spec, const ResultRow& r,
                                                          const std::string& finished_at) {
  const std::string w = what("import_done");
  if (spec.hash.empty()) throw StoreError(w + ": the parameter hash is empty");
  sqlite3* db = db_.get();
  Transaction tx(db, w);
  const std::string now = iso8601_utc(clock_());
  std::int64_t id = 0;
  ImportOutcome outcome = ImportOutcome::Inserted;
  {
    Statement s(db, "SELECT id, state FROM tasks WHERE params_hash = ?", w);
    s.bind_text(1, spec.hash);
    if (s.step()) {
      id = s.column_int64(0);
      const std::string state = s.column_text(1);
      if (state == "done") return {id, ImportOutcome::AlreadyDone};
      if (state == "running") return {id, ImportOutcome::Running};
      outcome = ImportOutcome::Completed;
    }
  }
  if (outcome == ImportOutcome::Inserted) {
    Statement ins(db,
                  "INSERT INTO tasks (q, inertial, seed, params_json, params_hash, state, "
                  "attempts, parent_id, submitted_at, updated_at) "
                  "VALUES (?, ?, ?, ?, ?, 'done', 0, ?, ?, ?)",
                  w);
    bind_task_insert(ins, spec, now);
    ins.run();
    id = sqlite3_last_insert_rowid(db);
  } else {
    Statement up(db,
                 "UPDATE tasks SET state = 'done', lease_owner = NULL, lease_token = NULL, "
                 "lease_expiry = NULL, last_error = NULL, updated_at = ? WHERE id = ?",
                 w);
    up.bind_text(1, now).bind_int64(2, id);
    up.run();
  }
  insert_result(db, id, finished_at.empty() ? now : finished_at, r, value_columns_, w);
  tx.commit();
  return {id, outcome};
}

std::vector<Store::ResultRecord> Store::results(const Filter& f) const {
  const Where where = where_of(f, "t.");
  std::string sql =
      "SELECT r.task_id, t.q, t.inertial, t.seed, "
      "COALESCE(json_extract(t.params_json, '$.friction'), 0)";
  for (const auto& c : value_columns_) sql += ", r." + c;
  for (const auto c : kTextColumns) sql += ", r." + std::string(c);
  sql += ", r.finished_at FROM results r JOIN tasks t ON t.id = r.task_id WHERE t.state = 'done'" +
         where.sql + " ORDER BY r.task_id";
  Statement s(db_.get(), sql, what("results"));
  bind_where(s, 1, where);
  std::vector<ResultRecord> out;
  while (s.step()) {
    ResultRecord r;
    r.task_id = s.column_int64(0);
    r.q = s.column_double(1);
    r.inertial = s.column_double(2);
    r.seed = static_cast<std::uint64_t>(s.column_int64(3));
    r.friction = s.column_double(4);
    int col = 5;
    r.values.reserve(value_columns_.size());
    for (const auto& c : value_columns_) r.values.emplace_back(c, s.column_double(col++));
    r.text.reserve(kTextColumns.size() + 1);
    for (const auto c : kTextColumns) r.text.emplace_back(std::string(c), s.column_text(col++));
    r.text.emplace_back("finished_at", s.column_text(col++));
    out.push_back(std::move(r));
  }
  return out;
}

void Store::set_setting(const std::string& key, const std::string& value) {
  Statement s(db_.get(), "INSERT OR REPLACE INTO settings (key, value) VALUES (?, ?)",
              what("set_setting"));
  s.bind_text(1, key).bind_text(2, value);
  s.run();
}

std::optional<std::string> Store::setting(const std::string& key) const {
  Statement s(db_.get(), "SELECT value FROM settings WHERE key = ?", what("setting"));
  s.bind_text(1, key);
  if (!s.step()) return std::nullopt;
  return s.column_text(0);
}

void Store::replace_curves(const std::vector<CurveRow>& rows) {
  const std::string w = what("replace_curves");
  Transaction tx(db_.get(), w);
  exec(db_.get(), "DELETE FROM curves", w);
  for (const auto& r : rows) {
    if (r.fit != "fixed" && r.fit != "free") {
      throw StoreError(w + ": fit '" + r.fit + "' is not allowed: fixed or free");
    }
    Statement s(db_.get(),
                "INSERT INTO curves (q, quantity, fit, value, error, coefficient, "
                "coefficient_error, alpha, alpha_error, i_min, i_max, points, reduced_chi2, "
                "form_systematic, friction) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                w);
    s.bind_double(1, r.q).bind_text(2, r.quantity).bind_text(3, r.fit);
    s.bind_double(4, r.value).bind_double(5, r.error).bind_double(6, r.coefficient);
    s.bind_double(7, r.coefficient_error).bind_double(8, r.alpha).bind_double(9, r.alpha_error);
    s.bind_double(10, r.i_min).bind_double(11, r.i_max).bind_int64(12, r.points);
    s.bind_double(13, r.reduced_chi2).bind_double(14, r.form_systematic);  // NaN: NULL
    s.bind_double(15, r.friction);
    s.run();
  }
  tx.commit();
}

std::vector<CurveRow> Store::curves() const {
  Statement s(db_.get(),
              "SELECT q, quantity, fit, value, error, coefficient, coefficient_error, alpha, "
              "alpha_error, i_min, i_max, points, reduced_chi2, form_systematic, friction "
              "FROM curves ORDER BY quantity, fit, friction, q",
              what("curves"));
  std::vector<CurveRow> out;
  while (s.step()) {
    CurveRow r;
    r.q = s.column_double(0);
    r.quantity = s.column_text(1);
    r.fit = s.column_text(2);
    r.value = s.column_double(3);
    r.error = s.column_double(4);
    r.coefficient = s.column_double(5);
    r.coefficient_error = s.column_double(6);
    r.alpha = s.column_double(7);
    r.alpha_error = s.column_double(8);
    r.i_min = s.column_double(9);
    r.i_max = s.column_double(10);
    r.points = static_cast<int>(s.column_int64(11));
    r.reduced_chi2 = s.column_double(12);
    r.form_systematic = s.column_double(13);  // NaN where NULL
    r.friction = s.column_double(14);
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace rodflow::db
