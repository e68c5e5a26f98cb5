// The commands on a run's output.h5: `rodflow export-snapshot` (what it
// writes: io/snapshot_export.hpp) and `rodflow error-windows` (what it
// checks: campaign/error_windows.hpp).
#pragma once

#include "cli/command.hpp"

namespace rodflow::jobrunner {

void add_export_snapshot_command(Commands& commands);
void add_error_windows_command(Commands& commands);

}  // namespace rodflow::jobrunner
