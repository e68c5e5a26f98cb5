#include "system/thread_placement.hpp"

#include <cstdlib>
#include <vector>

#if defined(__linux__)
#include <pthread.h>
#include <sched.h>
#endif
#if defined(_OPENMP)
#include <omp.h>
#endif

namespace rodflow {

ThreadPlacement place_threads(int threads) {
  ThreadPlacement out;
  if (threads <= 1) {
    out.detail = "one thread: not pinned";
    return out;
  }
#if defined(__linux__) && defined(_OPENMP)
  if (std::getenv("OMP_PROC_BIND") != nullptr || std::getenv("OMP_PLACES") != nullptr) {
    out.detail = "OMP_PROC_BIND / OMP_PLACES set: placement left to the OpenMP runtime";
    return out;
  }
  cpu_set_t mask;
  CPU_ZERO(&mask);
  if (sched_getaffinity(0, sizeof mask, &mask) != 0) {
    out.detail = "affinity mask unreadable: not pinned";
    return out;
  }
  std::vector<int> cpus;
  for (int c = 0; c < CPU_SETSIZE; ++c)
    if (CPU_ISSET(c, &mask)) cpus.push_back(c);
  if (static_cast<int>(cpus.size()) != threads) {
    out.detail = "the process may run on " + std::to_string(cpus.size()) + " CPUs for " +
                 std::to_string(threads) +
                 " threads: not pinned (give it exactly that many CPUs, e.g. taskset or "
                 "Slurm --cpus-per-task, or set OMP_PROC_BIND=true, for the best scaling)";
    return out;
  }
  int failures = 0;
#pragma omp parallel num_threads(threads) reduction(+ : failures)
  {
    cpu_set_t one;
    CPU_ZERO(&one);
    CPU_SET(cpus[static_cast<std::size_t>(omp_get_thread_num())], &one);
    if (pthread_setaffinity_np(pthread_self(), sizeof one, &one) != 0) ++failures;
  }
  out.pinned = failures == 0;
  out.detail = out.pinned ? "threads pinned one per CPU of the affinity mask"
                          : "pinning failed: threads not pinned";
#else
  out.detail = "no OpenMP or not Linux: not pinned";
#endif
  return out;
}

}  // namespace rodflow
