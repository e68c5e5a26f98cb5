// The queue's commands: submit, status, results, cancel, retry (what they do
// on the store: campaign/queue.hpp).
#pragma once

#include "cli/command.hpp"

namespace rodflow::jobrunner {

void add_submit_command(Commands& commands);
void add_status_command(Commands& commands);
void add_results_command(Commands& commands);
void add_cancel_command(Commands& commands);
void add_retry_command(Commands& commands);

}  // namespace rodflow::jobrunner
