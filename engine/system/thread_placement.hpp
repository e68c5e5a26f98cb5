// Placement of the threads of one run (--threads) on CPUs.
//
// Unpinned, the threads of a step migrate between cores on some kernels and
// virtual machines, and two threads then run slower than one (measured on
// the 2-core development VM: Q = 2, N = 1000, 0.9x unpinned, 1.5x pinned).
// Pinning is right when the process owns its CPUs: when its affinity mask
// holds exactly as many CPUs as threads (Slurm --cpus-per-task, taskset,
// a 2-core machine with --threads 2). Otherwise it is left to the user
// (OMP_PROC_BIND / OMP_PLACES, honoured as set), since two processes pinned
// to the same CPUs would share them.
#pragma once

#include <string>

namespace rodflow {

struct ThreadPlacement {
  bool pinned = false;
  std::string detail;  // what was done, and why
};

// Pins OpenMP thread k of a team of `threads` to the k-th CPU of the
// process's affinity mask when the mask has exactly `threads` CPUs and
// neither OMP_PROC_BIND nor OMP_PLACES is set. Call before the run; later
// parallel regions of the same size reuse the pinned threads.
ThreadPlacement place_threads(int threads);

}  // namespace rodflow
