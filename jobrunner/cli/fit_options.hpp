// The fit window's options, shared by aggregate, report and refine: the same
// names, help, defaults and ranges (cli/checks.hpp) everywhere.
#pragma once

#include <CLI/CLI.hpp>

#include "campaign/result_grid.hpp"

namespace rodflow::jobrunner {

// --i-min, --i-max: the I range of the fits.
void add_fit_range(CLI::App& cmd, double& i_min, double& i_max);
// --i-min, --i-max, --alpha, --alpha-z.
void add_fit_window(CLI::App& cmd, FitWindow& w);

}  // namespace rodflow::jobrunner
