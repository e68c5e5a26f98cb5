// rodflow error-windows: a check of a run's error bars from the run itself.
// The averaged part of each series of output.h5 is cut into windows of a
// given strain; the spread of the window means against the windows' rms
// error (observe/window_check.hpp) says whether the reported errors hold for
// averages that long (ratio ~ 1) or miss a slower fluctuation (ratio > 1).
#pragma once

#include <string>
#include <vector>

namespace rodflow::jobrunner {

enum class WindowsFormat { Table, Csv };

struct ErrorWindowsOptions {
  std::string output;          // a run's output.h5
  double window_strain = 5.0;  // strain of one window
  double from_strain = -1.0;   // < 0: where the run's averages begin (averages/strains)
  std::vector<std::string> quantities = {"mu", "n1", "n2", "p", "phi", "z", "theta_av", "s"};
  WindowsFormat format = WindowsFormat::Table;
};

// Prints the table to stdout. Throws ParameterError for a quantity the file
// has no series of, or a window that leaves fewer than 2 windows (naming the
// value and what is allowed), std::runtime_error for files that are not a
// run's output.
int error_windows(const ErrorWindowsOptions& o);

}  // namespace rodflow::jobrunner
