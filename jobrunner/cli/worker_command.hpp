// `rodflow worker`: its options (what it does: exec/worker.hpp).
#pragma once

#include "cli/command.hpp"

namespace rodflow::jobrunner {

void add_worker_command(Commands& commands);

}  // namespace rodflow::jobrunner
