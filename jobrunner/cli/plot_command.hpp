// `rodflow plot`: its options (what it runs: exec/plot_script.hpp).
#pragma once

#include "cli/command.hpp"

namespace rodflow::jobrunner {

void add_plot_command(Commands& commands);

}  // namespace rodflow::jobrunner
