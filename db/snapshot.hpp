// Read-only access to a campaign database for the report page: a consistent
// copy of the file (SQLite's backup API) and the results of the done tasks
// as SQLite typed them, columns taken from the query itself (so a column
// added to the results table shows up). Reads only; the copy is the one
// write, to a file of the caller's.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "errors.hpp"

struct sqlite3;

namespace rodflow::db {

// The backup could not read the source as an SQLite database (not one, or
// locked for longer than the busy timeout). what(): SQLite's reason, e.g.
// "file is not a database".
class UnreadableDatabase : public StoreError {
 public:
  using StoreError::StoreError;
};

// A consistent copy of database `from` at one moment into file `to`
// (workers may be writing: the backup reads one snapshot under WAL; busy
// steps are retried for up to 10 s). Throws StoreError when either file
// cannot be opened or the backup cannot start, UnreadableDatabase when
// `from` cannot be read.
void copy_database(const std::string& from, const std::string& to);

// One cell of a query, as SQLite typed it.
enum class CellType { Null, Integer, Real, Text, Blob };
struct Cell {
  CellType type = CellType::Null;
  double real = 0.0;         // Real
  std::int64_t integer = 0;  // Integer
  std::string text;          // Text and Blob (the bytes)
};
// A query's column names and rows, cells in column order.
struct Rows {
  std::vector<std::string> names;
  std::vector<std::vector<Cell>> rows;
};

// A database opened read-only (no schema check, no migration), with the
// store's busy timeout. Throws StoreError when the file cannot be opened.
class ReadOnly {
 public:
  explicit ReadOnly(const std::string& path);
  ~ReadOnly();
  ReadOnly(const ReadOnly&) = delete;
  ReadOnly& operator=(const ReadOnly&) = delete;

  // Every done task's results row: columns task, q, inertial, seed (the
  // task's), then every column of the results table in table order; by
  // task id. A failed query is a StoreError ("report: <SQLite's message> in
  // <SQL>").
  Rows done_results() const;

 private:
  struct Close {
    void operator()(sqlite3* db) const noexcept;
  };
  std::unique_ptr<sqlite3, Close> db_;
};

}  // namespace rodflow::db
