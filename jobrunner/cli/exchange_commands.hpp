// `rodflow export-results` and `rodflow import-results`: their options (what
// they do: campaign/exchange.hpp).
#pragma once

#include "cli/command.hpp"

namespace rodflow::jobrunner {

void add_export_results_command(Commands& commands);
void add_import_results_command(Commands& commands);

}  // namespace rodflow::jobrunner
