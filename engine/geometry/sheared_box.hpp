// Periodic box with Lees-Edwards boundaries in y (docs/physics.md#box-and-boundary-conditions).
//
// x (flow) and z (neutral) are periodic. The image of the box above (y + L_y)
// is shifted by +offset in x and moves at +gamma_dot L_y in x; offset
// advances at gamma_dot L_y per unit time, kept in [0, L_x). Positions live
// in [0, L_x) x [0, L_y) x [0, L_z).
#pragma once

#include <cmath>

#include "geometry/vec.hpp"

namespace rodflow::geometry {

struct ShearedBox {
  double lx = 1.0, ly = 1.0, lz = 1.0;
  double offset = 0.0;  // Lees-Edwards image shift in x, in [0, lx)

  double volume() const noexcept { return lx * ly * lz; }

  // Minimum image of r = x_i - x_j. Returns the number of L_y images added
  // to j (-1, 0 or +1): the image of j used is x_j + n (offset, L_y, 0) + ...,
  // and its velocity is v_j + n gamma_dot L_y x_hat. Valid when every contact
  // distance is below half of each box length. Precondition: both positions
  // inside the box ([0, L) per axis).
  int minimum_image(Vec3& r) const noexcept {
    // Branches instead of round(): r comes from two positions inside the box,
    // so each component needs at most one shift (two in x after the
    // Lees-Edwards offset), and this is the innermost loop.
    int n = 0;
    if (r.y() > 0.5 * ly) {
      r.y() -= ly;
      r.x() -= offset;
      n = 1;
    } else if (r.y() < -0.5 * ly) {
      r.y() += ly;
      r.x() += offset;
      n = -1;
    }
    if (r.x() > 0.5 * lx) {
      r.x() -= lx;
      if (r.x() > 0.5 * lx) r.x() -= lx;
    } else if (r.x() < -0.5 * lx) {
      r.x() += lx;
      if (r.x() < -0.5 * lx) r.x() += lx;
    }
    if (r.z() > 0.5 * lz) {
      r.z() -= lz;
    } else if (r.z() < -0.5 * lz) {
      r.z() += lz;
    }
    return n;
  }

  // Advance the offset by dx, kept in [0, lx).
  void advance_offset(double dx) noexcept {
    offset += dx;
    offset -= lx * std::floor(offset / lx);
  }
};

}  // namespace rodflow::geometry
