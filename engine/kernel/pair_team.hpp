// The threads of one step of the pair kernel: who holds which pairs and
// particles, how the shares follow the measured times, and the sums that
// several threads' pairs reach. Thread t drifts and packs the particles
// [split(t), split(t+1)), holds the rows [pair_split(t), pair_split(t+1))
// of the Verlet list and closes (sums, kick) the particles [close_split(t),
// close_split(t+1)). A particle that two threads' pairs reach is shared: its
// shares are stored per pair (PairForces::defer) and gathered in list order
// after the pass, the others scattered at once. Nothing here decides a
// result: the sums keep list order for any split (tests/engine/kernel/test_pair_kernel.cpp).
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "geometry/vec.hpp"
#include "kernel/pair_kernel.hpp"

#if defined(_OPENMP)
#include <omp.h>
#endif

namespace rodflow::kernel {

// body(tid, size) on a team of `threads` (one parallel region), or called
// directly on one thread: entering an OpenMP region costs even when it runs
// serially.
template <class Body>
void run_team(int threads, Body&& body) {
  if (threads > 1) {
#pragma omp parallel num_threads(threads)
    {
#if defined(_OPENMP)
      body(static_cast<std::size_t>(omp_get_thread_num()),
           static_cast<std::size_t>(omp_get_num_threads()));
#else
      body(0, 1);
#endif
    }
  } else {
    body(0, 1);
  }
}

using Clock = std::chrono::steady_clock;
inline double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// NOLINTNEXTLINE(bugprone-reserved-identifier): '__i0' is clang's, in the implicit copy
class PairTeam {
 public:
  // The parts of a threaded step, each with its own shares of the work.
  enum Part { kDriftPart = 0, kPairPart = 1, kClosePart = 2, kParts = 3 };

  // The per-particle views of a new list of np pairs (first[m] < second[m] <
  // n, sorted by first), the per-pair results and the records sized for n
  // particles; the partition is redone at the next pass. Throws
  // CheckpointError on a list that is not such (a loaded checkpoint's).
  void index(const std::uint32_t* first, const std::uint32_t* second, std::size_t np,
             std::size_t n);
  // Whether the partition is for `team` threads and n particles.
  bool partitioned(std::size_t team, std::size_t n) const noexcept {
    return partition_team_ == team && split_.size() == team + 1 && split_[team] == n;
  }
  // The threads' pairs and particles at the current shares (update_balance
  // first), for the list of index().
  void partition(std::size_t team, const std::uint32_t* first, const std::uint32_t* second);
  // Fixed shares (see Simulation::set_thread_shares) for `threads` threads;
  // empty: measured. Throws std::invalid_argument on a bad share or count.
  void set_shares(const std::vector<double>& shares, std::size_t threads);
  // Every particle shared (Simulation::set_gather_all).
  void set_gather_all(bool on) noexcept {
    gather_all_ = on;
    partition_team_ = 0;
  }

  const std::vector<std::size_t>& split() const noexcept { return split_; }
  const std::vector<std::size_t>& close_split() const noexcept { return close_split_; }
  const std::vector<std::size_t>& pair_split() const noexcept { return pair_split_; }
  std::size_t shared_count() const noexcept { return shared_.size(); }

  // The packed records (pair_kernel.hpp), 64-byte aligned.
  double* records() noexcept;
  // The pass's outputs: the per-pair results, the particles' sums f and
  // torque (x y z each), the deferred shares.
  PairForces outputs(double* f, double* torque) noexcept;

  // A pass of the pairs on `team` threads (np pairs): the per-thread sums cleared.
  void begin_pass(std::size_t team, std::size_t np);
  // Thread t's rows of pairs, in chunks up to the ends of the r_y F_y blocks
  // (block sums of whole blocks at once; timed when the team has several).
  void pair_rows(std::size_t t, ChunkFunction chunk, const PairInput& in, const PairForces& out);
  // The shared particles' force and torque (spin: torques too) in [i0, i1),
  // from their pairs in list order (as second, then as first: the order of
  // the scatter loop).
  void gather_shared(const PairForces& out, bool spin, Vec3* f, Vec3* torque, std::size_t i0,
                     std::size_t i1) const;
  bool has_shared() const noexcept { return !shared_.empty(); }
  // After the pass: the blocks that two threads' pairs share, sum r_y F_y of
  // the pass, whether a chunk saw an overlap beyond the limit.
  double finish_pass(const PairForces& out, bool* bad_overlap);

  // The time thread t took for its share of a part (several threads only).
  void add_time(std::size_t t, Part part, double seconds) noexcept {
    part_clock_[t].seconds[part] += seconds;
  }

 private:
  void update_balance(std::size_t team);  // the shares from the measured times (load_balance.hpp)

  std::size_t np_ = 0;
  std::vector<std::uint32_t> row_start_;    // pairs of i as first: [row_start_[i], row_start_[i+1])
  std::vector<std::uint32_t> trans_start_;  // pairs of j as second, in list order:
  std::vector<std::uint32_t> trans_pair_;   //   trans_pair_[trans_start_[j] ...]
  std::vector<double> pair_d_[10];          // per-pair results (kernel::PairForces)
  std::vector<double> rec_;                 // packed records (+ alignment slack)
  std::vector<std::size_t> split_;          // per-thread particle ranges of the drift and records
  std::vector<std::size_t> close_split_;  // per-thread particle ranges of the closing sums and kick
  // Thread t's pairs are the rows [pair_split_[t], pair_split_[t+1]) of the
  // list (at the measured pair shares, update_balance).
  std::vector<std::size_t> pair_split_;
  std::vector<std::uint8_t> defer_;
  std::vector<std::uint32_t> shared_;  // ascending
  std::vector<std::uint32_t> reach_;   // partition's scratch
  std::vector<double> close_cost_;     // partition's scratch: cumulative closing cost
  std::size_t partition_team_ = 0;     // team of the partition; 0: none for this list
  bool gather_all_ = false;            // set_gather_all
  // The pass: the r_y F_y sum in blocks of kSumBlock pairs (a block that two
  // threads' pairs share is summed in finish_pass), per thread a bad overlap.
  std::size_t team_ = 1, blocks_ = 0;
  std::vector<double> block_sums_;
  std::vector<char> chunk_bad_;
  // Load balance (load_balance.hpp): each part's shares of the work per
  // thread, and the time each thread took for its share since the last
  // update (padded: each thread writes its own line every step).
  struct alignas(64) PartClock {
    double seconds[kParts] = {0.0, 0.0, 0.0};
  };
  std::vector<double> share_[kParts];
  std::vector<PartClock> part_clock_;
  std::size_t balance_team_ = 0;      // team of share_; 0: none yet
  std::vector<double> fixed_shares_;  // set_shares; empty: measured
  std::uint64_t timed_steps_ = 0;     // steps in part_clock_
  std::vector<double> part_seconds_;  // update_balance's scratch: one part's times
};

}  // namespace rodflow::kernel
