// `rodflow campaign plan|submit|run|status|report|export|import FILE --db DB`
// and `rodflow campaign schema`: a study stated in a campaign file
// (cli/campaign_file.hpp) planned, queued, run, followed, reported and
// exchanged as data (what they do: campaign/study.hpp, exec/study_runner.hpp).
#pragma once

#include "cli/command.hpp"

namespace rodflow::jobrunner {

void add_campaign_commands(Commands& commands);

}  // namespace rodflow::jobrunner
