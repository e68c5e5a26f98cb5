// The fit window's options, shared by aggregate, report and refine: the same
// names, help, defaults and ranges (cli/checks.hpp) everywhere. A campaign's
// window is set once (`rodflow fit-window`, kept in its database) and used
// by each of them unless its own options say otherwise.
#pragma once

#include <CLI/CLI.hpp>

#include "campaign/fit_settings.hpp"
#include "campaign/result_grid.hpp"
#include "cli/command.hpp"

namespace rodflow::jobrunner {

// --i-min, --i-max: the I range of the fits.
void add_fit_range(CLI::App& cmd, double& i_min, double& i_max);
// --i-min, --i-max, --alpha, --alpha-z.
void add_fit_window(CLI::App& cmd, FitWindow& w);
// Which of them the command line gave (after parsing).
FitOverride given_fit_fields(const CLI::App& cmd);
// The window a command fits: the campaign's (rodflow fit-window), with the
// fields the command line gave in its place.
FitWindow command_fit_window(const CLI::App& cmd, const FitWindow& given, const std::string& db);

// `rodflow fit-window`: shows or sets the campaign's window.
void add_fit_window_command(Commands& commands);

}  // namespace rodflow::jobrunner
