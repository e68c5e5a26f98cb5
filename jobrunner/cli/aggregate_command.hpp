// `rodflow aggregate`: its options (what it does: campaign/aggregate.hpp).
#pragma once

#include "cli/command.hpp"

namespace rodflow::jobrunner {

void add_aggregate_command(Commands& commands);

}  // namespace rodflow::jobrunner
