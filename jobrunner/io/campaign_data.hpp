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

namespace rodflow::jobrunner {

struct ExportOptions {
  std::string db, out;
};
struct ImportOptions {
  std::string db;
  std::vector<std::string> files;
};

int export_results(const ExportOptions& o);
int import_results(const ImportOptions& o);

// RFC 4180: fields separated by commas, quoted when they hold a comma, a
// quote or a line break (quotes doubled). parse_csv throws std::runtime_error
// naming the line of an unterminated quote.
std::string csv_field(const std::string& s);
std::vector<std::vector<std::string>> parse_csv(const std::string& text);

}  // namespace rodflow::jobrunner
