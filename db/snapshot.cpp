#include "snapshot.hpp"

#include <sqlite3.h>

#include <chrono>
#include <thread>

#include "sqlite.hpp"

namespace rodflow::db {

namespace {

struct CloseDb {
  void operator()(sqlite3* db) const noexcept { sqlite3_close(db); }
};
using Db = std::unique_ptr<sqlite3, CloseDb>;

Db open_db(const std::string& path, int flags) {
  sqlite3* raw = nullptr;
  const int rc = sqlite3_open_v2(path.c_str(), &raw, flags, nullptr);
  Db db(raw);
  if (rc != SQLITE_OK)
    throw StoreError("cannot open database " + path + ": " +
                     (raw ? sqlite3_errmsg(raw) : sqlite3_errstr(rc)));
  sqlite3_busy_timeout(db.get(), static_cast<int>(detail::kBusyTimeout.count()));
  return db;
}

CellType cell_type(int sqlite_type) {
  switch (sqlite_type) {
    case SQLITE_INTEGER:
      return CellType::Integer;
    case SQLITE_FLOAT:
      return CellType::Real;
    case SQLITE_TEXT:
      return CellType::Text;
    case SQLITE_BLOB:
      return CellType::Blob;
    default:
      return CellType::Null;
  }
}

Cell read_cell(sqlite3_stmt* stmt, int c) {
  Cell cell;
  cell.type = cell_type(sqlite3_column_type(stmt, c));
  if (cell.type == CellType::Integer) cell.integer = sqlite3_column_int64(stmt, c);
  if (cell.type == CellType::Real) cell.real = sqlite3_column_double(stmt, c);
  if (cell.type == CellType::Text || cell.type == CellType::Blob) {
    const auto* t = reinterpret_cast<const char*>(sqlite3_column_text(stmt, c));
    cell.text.assign(t ? t : "", static_cast<std::size_t>(sqlite3_column_bytes(stmt, c)));
  }
  return cell;
}

Rows run_query(sqlite3* db, const char* sql) {
  sqlite3_stmt* raw = nullptr;
  if (sqlite3_prepare_v2(db, sql, -1, &raw, nullptr) != SQLITE_OK)
    throw StoreError(std::string("report: ") + sqlite3_errmsg(db) + " in " + sql);
  std::unique_ptr<sqlite3_stmt, int (*)(sqlite3_stmt*)> stmt(raw, sqlite3_finalize);
  Rows q;
  const int n = sqlite3_column_count(raw);
  for (int c = 0; c < n; ++c) q.names.emplace_back(sqlite3_column_name(raw, c));
  int rc;
  while ((rc = sqlite3_step(raw)) == SQLITE_ROW) {
    std::vector<Cell> row;
    row.reserve(static_cast<std::size_t>(n));
    for (int c = 0; c < n; ++c) row.push_back(read_cell(raw, c));
    q.rows.push_back(std::move(row));
  }
  if (rc != SQLITE_DONE)
    throw StoreError(std::string("report: ") + sqlite3_errmsg(db) + " in " + sql);
  return q;
}

}  // namespace

void copy_database(const std::string& from, const std::string& to) {
  Db src = open_db(from, SQLITE_OPEN_READONLY);
  Db dst = open_db(to, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
  sqlite3_backup* b = sqlite3_backup_init(dst.get(), "main", src.get(), "main");
  if (b == nullptr)
    throw StoreError("cannot copy database " + from + ": " + sqlite3_errmsg(dst.get()));
  int rc = SQLITE_OK;
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while ((rc = sqlite3_backup_step(b, -1)) == SQLITE_BUSY || rc == SQLITE_LOCKED) {
    if (std::chrono::steady_clock::now() > give_up) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  sqlite3_backup_finish(b);
  if (rc != SQLITE_DONE) throw UnreadableDatabase(sqlite3_errstr(rc));
}

void ReadOnly::Close::operator()(sqlite3* db) const noexcept { sqlite3_close(db); }

ReadOnly::ReadOnly(const std::string& path) : db_(open_db(path, SQLITE_OPEN_READONLY).release()) {}

ReadOnly::~ReadOnly() = default;

Rows ReadOnly::done_results() const {
  // A read-only file is not migrated: one written before schema 9 names the
  // inertial number inertial_number.
  const Rows columns = run_query(db_.get(), "SELECT name FROM pragma_table_info('tasks')");
  bool old_name = false;
  for (const auto& row : columns.rows) old_name = old_name || row[0].text == "inertial_number";
  return run_query(db_.get(), old_name
                                  ? "SELECT t.id AS task, t.q AS q, t.inertial_number AS inertial, "
                                    "t.seed AS seed, r.* FROM results r JOIN tasks t ON t.id = "
                                    "r.task_id WHERE t.state = 'done' ORDER BY t.id"
                                  : "SELECT t.id AS task, t.q AS q, t.inertial AS inertial, "
                                    "t.seed AS seed, r.* FROM results r JOIN tasks t ON t.id = "
                                    "r.task_id WHERE t.state = 'done' ORDER BY t.id");
}

}  // namespace rodflow::db
