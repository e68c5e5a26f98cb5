// `rodflow report`: one self-contained HTML page of a campaign, to open in a
// browser (what it shows: campaign/report_data.hpp; the page:
// campaign/report_page.hpp; the figures: exec/plot_script.hpp).
#pragma once

#include "cli/command.hpp"

namespace rodflow::jobrunner {

void add_report_command(Commands& commands);

}  // namespace rodflow::jobrunner
