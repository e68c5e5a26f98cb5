#include "kernel/pair_team.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "kernel/block_sum.hpp"
#include "kernel/load_balance.hpp"
#include "system/archive.hpp"

namespace rodflow::kernel {

namespace {
// The closing part's cost of one contribution that a shared particle
// gathers, against the kick of one particle (measured on AVX-512: 0.3 for
// rods, 0.6 for spheres); the measured times correct the rest.
constexpr double kGatherCost = 0.5;
// Steps of measured time before the shares move (at the next list build).
constexpr std::uint64_t kBalanceSteps = 4;

double* align64(double* p) {
  const auto a = reinterpret_cast<std::uintptr_t>(p);
  // NOLINTNEXTLINE(performance-no-int-to-ptr): rounding the address up to 64 bytes is the point
  return reinterpret_cast<double*>((a + 63) & ~std::uintptr_t{63});
}
}  // namespace

void PairTeam::index(const std::uint32_t* first, const std::uint32_t* second, std::size_t np,
                     std::size_t n) {
  // Rows of the half list (it is sorted by first) and its transpose, each in
  // list order: the gather then adds a particle's contributions in exactly
  // the order of the scatter loop (as second, then as first).
  np_ = np;
  row_start_.assign(n + 1, 0);
  trans_start_.assign(n + 1, 0);
  for (std::size_t m = 0; m < np; ++m) {
    if (first[m] >= n || second[m] >= n || first[m] >= second[m])
      throw CheckpointError("neighbour list pair " + std::to_string(m) + " (" +
                            std::to_string(first[m]) + ", " + std::to_string(second[m]) +
                            ") is not a pair i < j of the " + std::to_string(n) + " particles");
    if (m > 0 && first[m] < first[m - 1])
      throw CheckpointError("neighbour list is not sorted by its first index");
    ++row_start_[first[m] + 1];
    ++trans_start_[second[m] + 1];
  }
  for (std::size_t i = 0; i < n; ++i) {
    row_start_[i + 1] += row_start_[i];
    trans_start_[i + 1] += trans_start_[i];
  }
  trans_pair_.resize(np);
  std::vector<std::uint32_t> fill(trans_start_.begin(), trans_start_.end() - 1);
  for (std::size_t m = 0; m < np; ++m)
    trans_pair_[fill[second[m]]++] = static_cast<std::uint32_t>(m);
  for (auto& a : pair_d_) a.resize(np);
  rec_.resize(16 * n + 8);  // the kernel's packed records (records())
  partition_team_ = 0;
}

void PairTeam::partition(std::size_t team, const std::uint32_t* first,
                         const std::uint32_t* second) {
  const std::size_t n = row_start_.size() - 1, np = np_;
  update_balance(team);
  // Split at rows (a particle's own pairs stay on one thread), at the pair
  // shares of the threads.
  const std::vector<double>& pair_share = share_[kPairPart];
  pair_split_.assign(team + 1, np);
  pair_split_[0] = 0;
  for (std::size_t t = 1; t < team; ++t) {
    const double at = balance::share_before(pair_share, t) * static_cast<double>(np);
    const auto row = std::lower_bound(row_start_.begin(), row_start_.end(),
                                      static_cast<std::uint32_t>(std::min(at, double(np))));
    pair_split_[t] = row == row_start_.end() ? np : *row;
  }
  shared_.clear();
  defer_.clear();
  if (team > 1 || gather_all_) {
    // reach_[k]: the first thread whose pairs reach k, team when several do.
    const auto none = static_cast<std::uint32_t>(team + 1);
    const auto several = static_cast<std::uint32_t>(team);
    reach_.assign(n, none);
    for (std::size_t t = 0; t < team; ++t) {
      for (std::size_t m = pair_split_[t]; m < pair_split_[t + 1]; ++m) {
        for (const std::uint32_t k : {first[m], second[m]}) {
          if (reach_[k] == none && !gather_all_)
            reach_[k] = static_cast<std::uint32_t>(t);
          else if (reach_[k] != t)
            reach_[k] = several;
        }
      }
    }
    defer_.resize(np);
    for (std::size_t m = 0; m < np; ++m)
      defer_[m] = static_cast<std::uint8_t>((reach_[first[m]] == several ? 1u : 0u) |
                                            (reach_[second[m]] == several ? 2u : 0u));
    for (std::size_t k = 0; k < n; ++k)
      if (reach_[k] == several) shared_.push_back(static_cast<std::uint32_t>(k));
  }
  // The particles' ranges: the drift's by count, the closing part's by its
  // cost (a kick per particle, and the gather of each shared particle's
  // contributions).
  split_.resize(team + 1);
  close_split_.resize(team + 1);
  for (std::size_t t = 0; t <= team; ++t) split_[t] = balance::cut(n, share_[kDriftPart], t);
  if (team > 1) {
    close_cost_.resize(n + 1);
    close_cost_[0] = 0.0;
    auto next_shared = shared_.begin();
    for (std::size_t k = 0; k < n; ++k) {
      double cost = 1.0;
      if (next_shared != shared_.end() && *next_shared == k) {
        cost += kGatherCost * static_cast<double>(trans_start_[k + 1] - trans_start_[k] +
                                                  row_start_[k + 1] - row_start_[k]);
        ++next_shared;
      }
      close_cost_[k + 1] = close_cost_[k] + cost;
    }
    for (std::size_t t = 0; t <= team; ++t)
      close_split_[t] = balance::weighted_cut(close_cost_, share_[kClosePart], t);
  } else {
    close_split_[0] = 0;
    close_split_[1] = n;
  }
  partition_team_ = team;
}

void PairTeam::set_shares(const std::vector<double>& shares, std::size_t threads) {
  if (!shares.empty() && shares.size() != threads)
    throw std::invalid_argument(std::to_string(shares.size()) +
                                " thread shares are not allowed for " + std::to_string(threads) +
                                " threads: give one share per thread");
  double sum = 0.0;
  for (std::size_t t = 0; t < shares.size(); ++t) {
    if (!(shares[t] > 0.0) || !std::isfinite(shares[t]))
      throw std::invalid_argument("thread share " + std::to_string(t) + " = " +
                                  std::to_string(shares[t]) +
                                  " is not allowed: must be finite and > 0");
    sum += shares[t];
  }
  fixed_shares_ = shares;
  for (double& s : fixed_shares_) s /= sum;
  balance_team_ = 0;
  partition_team_ = 0;
}

void PairTeam::update_balance(std::size_t team) {
  if (fixed_shares_.size() != team) fixed_shares_.clear();  // (the thread count changed)
  if (balance_team_ != team) {
    for (auto& s : share_) s = fixed_shares_.empty() ? balance::equal_shares(team) : fixed_shares_;
    part_clock_.assign(team, PartClock{});
    balance_team_ = team;
    timed_steps_ = 0;
    return;
  }
  if (team < 2 || timed_steps_ < kBalanceSteps || !fixed_shares_.empty()) return;
  part_seconds_.resize(team);  // (allocates once per team, not per update)
  for (int part = 0; part < kParts; ++part) {
    for (std::size_t t = 0; t < team; ++t) part_seconds_[t] = part_clock_[t].seconds[part];
    balance::rebalance(share_[part], part_seconds_);
  }
  part_clock_.assign(team, PartClock{});
  timed_steps_ = 0;
}

double* PairTeam::records() noexcept { return align64(rec_.data()); }

PairForces PairTeam::outputs(double* f, double* torque) noexcept {
  PairForces out;
  double* d[10];
  for (int k = 0; k < 10; ++k) d[k] = pair_d_[k].data();
  out.fx = d[0], out.fy = d[1], out.fz = d[2];
  out.tix = d[3], out.tiy = d[4], out.tiz = d[5];
  out.tjx = d[6], out.tjy = d[7], out.tjz = d[8], out.ryfy = d[9];
  out.f = f;
  out.torque = torque;
  out.defer = defer_.empty() ? nullptr : defer_.data();
  return out;
}

void PairTeam::begin_pass(std::size_t team, std::size_t np) {
  team_ = team;
  np_ = np;
  blocks_ = (np + kSumBlock - 1) / kSumBlock;
  block_sums_.assign(blocks_, 0.0);
  chunk_bad_.assign(team, 0);
}

void PairTeam::pair_rows(std::size_t t, ChunkFunction chunk, const PairInput& in,
                         const PairForces& out) {
  double* const sums = block_sums_.data();
  const bool timed = team_ > 1;  // for the load balance (update_balance)
  const Clock::time_point t0 = timed ? Clock::now() : Clock::time_point{};
  const std::size_t end = pair_split_[t + 1];
  bool bad = false;
  for (std::size_t m0 = pair_split_[t]; m0 < end;) {
    // Up to the end of m0's block of the r_y F_y sum.
    const std::size_t b0 = m0 / kSumBlock * kSumBlock;
    const std::size_t b1 = std::min(np_, b0 + kSumBlock);
    const std::size_t m1 = std::min(end, b1);
    chunk(in, out, m0, m1, &bad);
    if (m0 == b0 && m1 == b1) sums[b0 / kSumBlock] = block_lane_sum(out.ryfy, b0, b1);
    m0 = m1;
  }
  chunk_bad_[t] = bad;  // NOLINT(bugprone-narrowing-conversions): a bool, 0 or 1, fits a char
  if (timed) part_clock_[t].seconds[kPairPart] += seconds_since(t0);
}

void PairTeam::gather_shared(const PairForces& out, bool spin, Vec3* f, Vec3* torque,
                             std::size_t i0, std::size_t i1) const {
  const std::uint32_t* const rows = row_start_.data();
  const std::uint32_t* const tstart = trans_start_.data();
  const std::uint32_t* const tpair = trans_pair_.data();
  const auto lo = std::lower_bound(shared_.begin(), shared_.end(), i0);
  const auto hi = std::lower_bound(lo, shared_.end(), i1);
  for (auto it = lo; it != hi; ++it) {
    const std::uint32_t k = *it;
    double fx = 0.0, fy = 0.0, fz = 0.0, tx = 0.0, ty = 0.0, tz = 0.0;
    for (std::uint32_t q = tstart[k]; q < tstart[k + 1]; ++q) {
      const std::uint32_t m = tpair[q];
      fx -= out.fx[m];
      fy -= out.fy[m];
      fz -= out.fz[m];
      if (spin) {
        tx -= out.tjx[m];
        ty -= out.tjy[m];
        tz -= out.tjz[m];
      }
    }
    for (std::uint32_t m = rows[k]; m < rows[k + 1]; ++m) {
      fx += out.fx[m];
      fy += out.fy[m];
      fz += out.fz[m];
      if (spin) {
        tx += out.tix[m];
        ty += out.tiy[m];
        tz += out.tiz[m];
      }
    }
    f[k] = Vec3(fx, fy, fz);
    if (spin) torque[k] = Vec3(tx, ty, tz);
  }
}

double PairTeam::finish_pass(const PairForces& out, bool* bad_overlap) {
  // The blocks of the r_y F_y sum that two threads' pairs share.
  for (std::size_t t = 1; t < team_; ++t) {
    const std::size_t m = pair_split_[t], q = m / kSumBlock;
    if (m % kSumBlock != 0 && m < np_)
      block_sums_[q] = block_lane_sum(out.ryfy, q * kSumBlock, std::min(np_, (q + 1) * kSumBlock));
  }
  double vyy = 0.0;
  for (std::size_t q = 0; q < blocks_; ++q) vyy += block_sums_[q];
  for (char b : chunk_bad_)
    if (b) *bad_overlap = true;
  if (team_ > 1) ++timed_steps_;
  return vyy;
}

}  // namespace rodflow::kernel
