// The Slurm path's commands: `rodflow run-task` (what an array element runs:
// exec/run_task.hpp), `rodflow slurm submit` and `rodflow slurm status`, and
// `rodflow ingest` (exec/slurm.hpp).
#pragma once

#include "cli/command.hpp"

namespace rodflow::jobrunner {

void add_run_task_command(Commands& commands);
void add_slurm_command(Commands& commands);  // slurm submit, slurm status
void add_ingest_command(Commands& commands);

}  // namespace rodflow::jobrunner
