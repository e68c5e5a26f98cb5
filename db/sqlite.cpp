#include "sqlite.hpp"

#include <limits>
#include <thread>

namespace rodflow::db::detail {

namespace {

bool is_busy(int rc) noexcept {
  const int primary = rc & 0xff;
  return primary == SQLITE_BUSY || primary == SQLITE_LOCKED;
}

// Retries op() while it returns a busy code; the busy handler already waits
// inside SQLite, the loop covers the cases where SQLite does not call it
// (e.g. SQLITE_BUSY_RECOVERY while another process recovers the WAL).
template <class Op>
int retry_busy(Op op) {
  const auto deadline = std::chrono::steady_clock::now() + kBusyTimeout;
  for (;;) {
    const int rc = op();
    if (!is_busy(rc) || std::chrono::steady_clock::now() >= deadline) return rc;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

}  // namespace

void throw_sqlite(sqlite3* db, int rc, std::string_view what, std::string_view sql) {
  std::string msg = "rodflow::db: ";
  msg += what;
  msg += ": ";
  msg += db != nullptr ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
  msg += " (SQLite code " + std::to_string(rc) + ")";
  if (!sql.empty()) {
    msg += " in `";
    msg += sql;
    msg += "`";
  }
  if (is_busy(rc)) throw StoreBusy(msg);
  throw StoreError(msg);
}

void exec(sqlite3* db, std::string_view sql, std::string_view what) {
  const std::string text(sql);
  const int rc =
      retry_busy([&] { return sqlite3_exec(db, text.c_str(), nullptr, nullptr, nullptr); });
  if (rc != SQLITE_OK) throw_sqlite(db, rc, what, sql);
}

Statement::Statement(sqlite3* db, std::string_view sql, std::string_view what)
    : db_(db), what_(what) {
  const int rc = sqlite3_prepare_v2(db, sql.data(), static_cast<int>(sql.size()), &stmt_, nullptr);
  if (rc != SQLITE_OK) throw_sqlite(db, rc, what_ + " (prepare)", sql);
}

Statement::~Statement() { sqlite3_finalize(stmt_); }

void Statement::check_bind(int rc, int i) {
  if (rc != SQLITE_OK) {
    throw_sqlite(db_, rc, what_ + " (bind parameter " + std::to_string(i) + ")",
                 sqlite3_sql(stmt_));
  }
}

Statement& Statement::bind_double(int i, double v) {
  check_bind(sqlite3_bind_double(stmt_, i, v), i);
  return *this;
}

Statement& Statement::bind_int64(int i, std::int64_t v) {
  check_bind(sqlite3_bind_int64(stmt_, i, v), i);
  return *this;
}

Statement& Statement::bind_text(int i, std::string_view v) {
  check_bind(sqlite3_bind_text(stmt_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT),
             i);
  return *this;
}

Statement& Statement::bind_null(int i) {
  check_bind(sqlite3_bind_null(stmt_, i), i);
  return *this;
}

bool Statement::step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  throw_sqlite(db_, rc, what_, sqlite3_sql(stmt_));
}

void Statement::run() {
  while (step()) {
  }
}

bool Statement::is_null(int col) const { return sqlite3_column_type(stmt_, col) == SQLITE_NULL; }

double Statement::column_double(int col) const {
  if (is_null(col)) return std::numeric_limits<double>::quiet_NaN();
  return sqlite3_column_double(stmt_, col);
}

std::int64_t Statement::column_int64(int col) const { return sqlite3_column_int64(stmt_, col); }

std::string Statement::column_text(int col) const {
  const auto* p = sqlite3_column_text(stmt_, col);
  if (p == nullptr) return {};
  return std::string(reinterpret_cast<const char*>(p),
                     static_cast<std::size_t>(sqlite3_column_bytes(stmt_, col)));
}

Transaction::Transaction(sqlite3* db, std::string_view what) : db_(db), what_(what) {
  exec(db_, "BEGIN IMMEDIATE", what_ + " (begin transaction)");
  open_ = true;
}

Transaction::~Transaction() {
  // Errors here leave nothing to undo: SQLite rolls back an open
  // transaction when the connection closes anyway.
  if (open_) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
}

void Transaction::commit() {
  exec(db_, "COMMIT", what_ + " (commit)");
  open_ = false;
}

}  // namespace rodflow::db::detail
