// Runs an external program (sbatch, squeue, scontrol) and collects what it
// prints. No shell: argv is passed as is.
#pragma once

#include <string>
#include <vector>

namespace rodflow::jobrunner {

struct ProcessResult {
  bool started = false;  // false: the program could not be run (error says why)
  int status = -1;       // exit status; 128 + signal if killed
  std::string out, err;  // stdout and stderr
  std::string error;     // why it did not start
};

ProcessResult run_process(const std::vector<std::string>& argv);

// argv as one line for messages, each word quoted when it needs it.
std::string command_line(const std::vector<std::string>& argv);

}  // namespace rodflow::jobrunner
