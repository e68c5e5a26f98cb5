// `rodflow plot`: figures like the paper's, drawn by scripts/plot_campaign.py
// (Debian's python3-matplotlib) from the SQLite store.
#pragma once

#include <string>

namespace rodflow::jobrunner {

struct PlotOptions {
  std::string db, out, workdir;
};

// Runs the plot script (no shell: arguments passed as they are); returns its
// exit code.
int plot(const PlotOptions& o);

}  // namespace rodflow::jobrunner
