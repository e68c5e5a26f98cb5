// The stop signal of a process that runs tasks: `worker` catches INT and
// TERM, `run-task` also USR1 (Slurm's warning before the time limit). The
// handler only records the signal's number; the task runner looks at it
// between chunks (checkpoint, hand the task back, stop), the worker's loop
// and its database waits before each step.
#pragma once

#include <atomic>
#include <initializer_list>

namespace rodflow::jobrunner {

// The number of the last stop signal caught; 0 while none came.
std::atomic<int>& stop_signal() noexcept;

// Installs the handler (sigaction, no flags) for each of `signals`.
void catch_stop_signals(std::initializer_list<int> signals);

}  // namespace rodflow::jobrunner
