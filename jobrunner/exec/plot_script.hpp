// The plot script as a child process: figures like the paper's, drawn by
// scripts/plot_campaign.py (Debian's python3-matplotlib) from the SQLite
// store, for `rodflow plot` and for the report page.
#pragma once

#include <string>
#include <vector>

#include "campaign/report_data.hpp"

namespace rodflow::jobrunner {

struct PlotOptions {
  std::string db, out, workdir;
  bool quiet = false;  // no "wrote FILE" lines (the report's temporary folder)
};

// Runs the plot script (no shell: arguments passed as they are); returns its
// exit code.
int plot(const PlotOptions& o);

// The figures of database `db` for the report page: the script's PNGs,
// written into `folder`, in the order it wrote them. The script's own output
// goes to stderr. Throws std::runtime_error when the script fails.
std::vector<Figure> plot_figures(const std::string& db, const std::string& folder,
                                 const std::string& workdir);

}  // namespace rodflow::jobrunner
