// Per-contact history carried from one Verlet list to the next
// (docs/physics.md#friction). The history of pair m (i, j), i < j, is the
// tangential displacement of i relative to j, three doubles stored one array
// per component, indexed like the list (so SIMD lanes load a group of pairs
// at once). A rebuild gives a new list; a pair listed in both keeps its
// values, a new pair starts from zero. When the particles were renumbered
// in between (the locality sort), old_of_new maps a new index to the old one,
// and a pair whose order flipped (old i > old j) takes the history with its
// sign changed: the displacement of the new first relative to the new second.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace rodflow::neighbor {

struct PairHistory {
  std::vector<double> x, y, z;  // one value per listed pair

  std::size_t size() const noexcept { return x.size(); }
  void assign(std::size_t n) {
    x.assign(n, 0.0);
    y.assign(n, 0.0);
    z.assign(n, 0.0);
  }
  void swap(PairHistory& other) noexcept {
    x.swap(other.x);
    y.swap(other.y);
    z.swap(other.z);
  }
};

// Fills to (sized to the new list) from the old list's history. Both lists
// are sorted by their first index (VerletList); old_of_new is empty when the
// indices did not change, else it has one entry per particle. scratch is
// reused between calls (the old list's row starts).
inline void carry_history(const std::vector<std::uint32_t>& old_first,
                          const std::vector<std::uint32_t>& old_second, const PairHistory& from,
                          const std::vector<std::uint32_t>& new_first,
                          const std::vector<std::uint32_t>& new_second,
                          const std::vector<std::uint32_t>& old_of_new, std::size_t particles,
                          PairHistory& to, std::vector<std::uint32_t>& scratch) {
  const std::size_t np = new_first.size();
  to.assign(np);
  if (old_first.empty()) return;
  // Rows of the old list: its pairs with first index p are
  // [row[p], row[p + 1]).
  std::vector<std::uint32_t>& row = scratch;
  row.assign(particles + 1, 0);
  for (const std::uint32_t i : old_first) ++row[i + 1];
  for (std::size_t p = 0; p < particles; ++p) row[p + 1] += row[p];
  const bool renumbered = !old_of_new.empty();
  for (std::size_t m = 0; m < np; ++m) {
    std::uint32_t a = new_first[m], b = new_second[m];
    if (renumbered) {
      a = old_of_new[a];
      b = old_of_new[b];
    }
    const bool flipped = a > b;
    const std::uint32_t lo = flipped ? b : a, hi = flipped ? a : b;
    for (std::uint32_t k = row[lo]; k < row[lo + 1]; ++k) {
      if (old_second[k] != hi) continue;
      if (flipped) {
        to.x[m] = -from.x[k];
        to.y[m] = -from.y[k];
        to.z[m] = -from.z[k];
      } else {
        to.x[m] = from.x[k];
        to.y[m] = from.y[k];
        to.z[m] = from.z[k];
      }
      break;
    }
  }
}

}  // namespace rodflow::neighbor
