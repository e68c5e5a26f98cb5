// Verlet (neighbour) list with a skin, built through a cell grid that is
// aware of the Lees-Edwards shift.
//
// A pair (i, j), i < j, is listed when the distance between the two axis
// segments (through the minimum image) is below R_i + R_j + skin. The list
// stays valid while no point of any axis has moved by more than skin / 2
// relative to the build, accounting for the Lees-Edwards offset and the
// change of L_y (see Simulation). Cells are at least as wide as the largest
// possible centre-to-centre cut-off 2 (R_max + h_max) + skin; a box with
// fewer than three cells along an axis is built by checking all pairs.
#pragma once

#include <cstdint>
#include <vector>

#include "geometry/sheared_box.hpp"
#include "system/archive.hpp"
#include "system/particles.hpp"

namespace rodflow::neighbor {

class VerletList {
 public:
  // Rebuild from scratch. Allocates only when the list grows.
  void build(const Particles& p, const geometry::ShearedBox& box, double skin);

  std::size_t size() const noexcept { return first_.size(); }
  const std::vector<std::uint32_t>& first() const noexcept { return first_; }
  const std::vector<std::uint32_t>& second() const noexcept { return second_; }
  std::uint64_t builds() const noexcept { return builds_; }
  // The cell ordering of the last build (particles sorted by cell), useful to
  // permute the particle store for locality.
  const std::vector<std::uint32_t>& cell_order() const noexcept { return cell_particles_; }

  // The pair order fixes the order of the force sums, so it is part of the
  // state for a bit-identical continuation.
  template <class Archive>
  void checkpoint(Archive& ar) {
    io_version(ar, "neighbor/version", 1);
    ar.io("neighbor/first", first_);
    ar.io("neighbor/second", second_);
    std::uint64_t b = builds_;
    ar.io("neighbor/builds", b);
    builds_ = b;
  }

 private:
  void build_cells(const Particles& p, const geometry::ShearedBox& box, double skin, double rc);
  void build_all_pairs(const Particles& p, const geometry::ShearedBox& box, double skin);
  void consider(const Particles& p, const geometry::ShearedBox& box, double skin, std::uint32_t i,
                std::uint32_t j);

  std::vector<std::uint32_t> first_, second_;
  std::vector<std::uint32_t> cell_of_, cell_start_, cell_particles_;
  std::uint64_t builds_ = 0;
};

}  // namespace rodflow::neighbor
