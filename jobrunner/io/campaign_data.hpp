// Finished results as a plain CSV file that can be committed with the code
// (docs/data/...), and read back into any campaign database: a later run, on
// another machine, imports it and skips what is done.
//
// One row per done task: params_hash, parent_hash (the warm-start parent's
// hash, empty for none), q, inertial, seed, params_json (the canonical
// parameters, from which the hash is checked on import), then every result
// column of the store (numbers with 17 digits, empty for NULL) and
// finished_at. RFC 4180 quoting. Columns are read by name: a file written by
// an older version (fewer result columns) imports; an unknown column is an
// error that names it.
#pragma once

#include <string>
#include <vector>

#include "store.hpp"

namespace rodflow::jobrunner {

// The whole file for the done tasks of `store` (header line first; every
// row ends with a line end); *row_count, when given, is set to the rows.
std::string results_csv(const db::Store& store, int* row_count = nullptr);
// Writes it next to `path` and renames: a reader never sees half a file.
void write_results_csv(const std::string& path, const std::string& text);

// One row of an exported file, checked: its parameters hash to its
// params_hash, every number reads.
struct ImportRow {
  db::TaskSpec spec;
  std::string parent_hash, finished_at;
  db::ResultRow result;
};
// Reads and checks every row of `file`; value_columns: the numeric result
// columns a database has (campaign/vocabulary.hpp). Throws ParameterError
// naming the file, the row and what is wrong (an unknown column, a field
// count, a hash that does not match, a value that is not a number).
std::vector<ImportRow> read_results_csv(const std::string& file,
                                        const std::vector<std::string>& value_columns);

// RFC 4180: fields separated by commas, quoted when they hold a comma, a
// quote or a line break (quotes doubled). parse_csv throws std::runtime_error
// naming the line of an unterminated quote.
std::string csv_field(const std::string& s);
std::vector<std::vector<std::string>> parse_csv(const std::string& text);

}  // namespace rodflow::jobrunner
