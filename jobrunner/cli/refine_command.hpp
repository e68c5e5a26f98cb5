// `rodflow refine`: its options (what it does: campaign/refine.hpp).
#pragma once

#include "cli/command.hpp"

namespace rodflow::jobrunner {

void add_refine_command(Commands& commands);

}  // namespace rodflow::jobrunner
