// A thin RAII layer over the SQLite C API, internal to the store: prepared
// statements with bound parameters, and BEGIN IMMEDIATE transactions that
// retry on SQLITE_BUSY. Every failure is a StoreError naming what was being
// done, the SQL and SQLite's message.
#pragma once

#include <sqlite3.h>

#include <chrono>
#include <cstdint>
#include <string>
#include <string_view>

#include "errors.hpp"

namespace rodflow::db::detail {

// How long a write waits for the lock in all (busy handler and retries).
inline constexpr std::chrono::milliseconds kBusyTimeout{10000};

[[noreturn]] void throw_sqlite(sqlite3* db, int rc, std::string_view what, std::string_view sql);

// Runs statements that return no rows (DDL, PRAGMA assignments, COMMIT),
// retrying on SQLITE_BUSY until kBusyTimeout has passed.
void exec(sqlite3* db, std::string_view sql, std::string_view what);

class Statement {
 public:
  Statement(sqlite3* db, std::string_view sql, std::string_view what);
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  // Parameters are numbered from 1.
  Statement& bind_double(int i, double v);
  Statement& bind_int64(int i, std::int64_t v);
  Statement& bind_text(int i, std::string_view v);
  Statement& bind_null(int i);

  // True while a row is available, false when done.
  bool step();
  // Steps a statement that returns no rows.
  void run();

  bool is_null(int col) const;
  double column_double(int col) const;  // NaN where NULL
  std::int64_t column_int64(int col) const;
  std::string column_text(int col) const;  // "" where NULL

 private:
  void check_bind(int rc, int i);

  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
  std::string what_;
};

// BEGIN IMMEDIATE on construction (retried on SQLITE_BUSY until
// kBusyTimeout); ROLLBACK on destruction unless committed.
class Transaction {
 public:
  Transaction(sqlite3* db, std::string_view what);
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  void commit();

 private:
  sqlite3* db_;
  std::string what_;
  bool open_ = false;
};

}  // namespace rodflow::db::detail
