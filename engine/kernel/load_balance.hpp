#pragma once
// Load balance of the threads of one step. Each part of a threaded step
// (drift and records, pairs, closing sums and kick) splits its work at
// cumulative shares; after a stretch of steps the shares follow the time each
// thread measured for its share (a thread's speed is share / seconds). The
// splits change no result: the pair kernel's sums keep list order for any
// split (kernel::PairTeam::partition), so this decides time only.
#include <algorithm>
#include <cstddef>
#include <vector>

namespace rodflow::balance {

// A share moves at most by this factor in one update (a thread that the
// machine descheduled once must not take all work away from itself).
inline constexpr double kMaxChange = 1.5;

// Equal shares for a team.
inline std::vector<double> equal_shares(std::size_t team) {
  return std::vector<double>(team, team > 0 ? 1.0 / static_cast<double>(team) : 0.0);
}

// New shares (summing to 1) from the old ones and each thread's time for its
// share: proportional to the speeds share / seconds, moved halfway from the
// old shares, each change limited to kMaxChange. Unchanged when a time is
// not positive (nothing measured) or the sizes differ.
inline void rebalance(std::vector<double>& share, const std::vector<double>& seconds) {
  const std::size_t team = share.size();
  if (team < 2 || seconds.size() != team) return;
  double total_speed = 0.0;
  for (std::size_t t = 0; t < team; ++t) {
    if (!(seconds[t] > 0.0) || !(share[t] > 0.0)) return;
    total_speed += share[t] / seconds[t];
  }
  double sum = 0.0;
  for (std::size_t t = 0; t < team; ++t) {
    const double target = share[t] / seconds[t] / total_speed;
    const double moved = 0.5 * (share[t] + target);
    share[t] = std::clamp(moved, share[t] / kMaxChange, share[t] * kMaxChange);
    sum += share[t];
  }
  for (double& s : share) s /= sum;
}

// The shares of the threads before t.
inline double share_before(const std::vector<double>& share, std::size_t t) {
  double before = 0.0;
  for (std::size_t u = 0; u < t && u < share.size(); ++u) before += share[u];
  return before;
}

// Where thread t's part of [0, n) starts when the work is uniform: n times
// the shares before t, rounded down to a multiple of 8 (whole SIMD groups and
// cache lines of a thread's particles); cut(n, share, team) = n.
inline std::size_t cut(std::size_t n, const std::vector<double>& share, std::size_t t) {
  if (t >= share.size()) return n;
  const auto at = static_cast<std::size_t>(share_before(share, t) * static_cast<double>(n));
  return std::min(n, at) & ~std::size_t{7};
}

// The same for work of nonuniform cost: cumulative[i] is the cost of items
// [0, i) (n + 1 entries, non-decreasing); the cut is the first item whose
// cumulative cost reaches the shares before t, rounded down to a multiple of
// 8; the last cut is n.
inline std::size_t weighted_cut(const std::vector<double>& cumulative,
                                const std::vector<double>& share, std::size_t t) {
  const std::size_t n = cumulative.empty() ? 0 : cumulative.size() - 1;
  if (t >= share.size()) return n;
  const double target = share_before(share, t) * cumulative.back();
  const auto it = std::lower_bound(cumulative.begin(), cumulative.end(), target);
  const auto at = static_cast<std::size_t>(it - cumulative.begin());
  return std::min(n, at) & ~std::size_t{7};
}

}  // namespace rodflow::balance
