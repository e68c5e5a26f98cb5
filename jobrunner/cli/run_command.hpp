// `rodflow run`: one simulation in the foreground, no database (what it
// does: exec/foreground.hpp; its run options: cli/run_options.hpp).
#pragma once

#include "cli/command.hpp"

namespace rodflow::jobrunner {

void add_run_command(Commands& commands);

}  // namespace rodflow::jobrunner
