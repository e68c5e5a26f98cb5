// `rodflow quantities` and `rodflow parameters`: the engine's vocabularies
// of output quantities (observe/quantities.hpp) and run parameters
// (sim/run_parameters.hpp) as tables for people (the README's), Markdown
// or JSON.
#pragma once

#include "cli/command.hpp"

namespace rodflow::jobrunner {

void add_quantities_command(Commands& commands);
void add_parameters_command(Commands& commands);

}  // namespace rodflow::jobrunner
