// Finished results between campaigns: `export-results` writes the done
// tasks of a database as the CSV of io/campaign_data.hpp (to commit or
// share), `import-results` loads such files into a database as done tasks
// (skipping what is done), every task hash checked.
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
// Reads and checks every file before writing anything (the database is
// opened, and created, only then).
int import_results(const ImportOptions& o);

}  // namespace rodflow::jobrunner
