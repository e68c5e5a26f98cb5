// Closest points of two line segments (the axes of two spherocylinders).
//
// Segment i is  P(s) = c_i + s u_i,  s in [-h_i, h_i]
// Segment j is  Q(t) = c_j + t u_j,  t in [-h_j, h_j]
// with u_i, u_j unit vectors and h_i, h_j >= 0 the half lengths of the
// cylindrical parts (h = 0 is a point: a sphere). Lengths in units of the
// mean diameter.
//
// The input is r = c_i - c_j, the centre-to-centre vector, already taken
// through the periodic / Lees-Edwards image. Only r matters, so the function
// is translation invariant by construction.
//
// Algorithm: Vega & Lago, Comput. Chem. 18, 55 (1994): minimise over the
// infinite lines, clamp s to segment i, re-project onto segment j and clamp t,
// re-project onto segment i and clamp s again. For a convex quadratic on a
// rectangle this two-stage clamp is exact: crossed, skew, collinear and
// end-to-end rods of unequal lengths, points (h = 0) included.
// (Anti)parallel axes (|u_i x u_j|^2 below kParallelSin2) have a whole set of
// closest pairs; we seed the same two-stage clamp with the midpoint of the
// overlap of the two projections onto the common axis, so that the contact
// point is symmetric (no torque for exactly parallel rods side by side) and
// slides continuously with an axial shift. Without axial overlap the clamps
// end at the facing ends.
//
// The tolerance is tiny on purpose. Above it the line solution is divided by
// a small sin^2, but its error only moves the seed along the nearly flat
// valley of |d|^2 and the clamps keep it on the segments, so the distance
// stays exact to rounding. Below it the midpoint seed is off the true minimum
// by at most angle * min(h_i, h_j) in distance (rods tilted in a common plane
// touch at an end), i.e. < 1e-13 * h: the distance is exact and continuous
// across the switch. A large tolerance (say 1 - (u_i.u_j)^2 < 1e-10) would
// make that error 1e-5 * h. The closest *points* of nearly parallel rods do
// jump as the angle passes through zero: that is the geometry, not rounding.
#pragma once

#include <algorithm>

#include "geometry/vec.hpp"

namespace rodflow::geometry {

struct SegmentClosest {
  double s;      // parameter on segment i, in [-h_i, h_i]
  double t;      // parameter on segment j, in [-h_j, h_j]
  Vec3 d;        // P(s) - Q(t): from the closest point of j to that of i
  double dist2;  // |d|^2
};

// Axes with sin^2(angle) = |u_i x u_j|^2 below this count as parallel (angle < 1e-13 rad).
inline constexpr double kParallelSin2 = 1e-26;

// Closest points of two segments; see the header comment for conventions.
inline SegmentClosest closest_points(const Vec3& r, const Vec3& u_i, double h_i, const Vec3& u_j,
                                     double h_j) noexcept {
  const auto clamp = [](double x, double h) noexcept { return std::min(std::max(x, -h), h); };
  const double a = u_i.dot(u_j);
  const double r_i = r.dot(u_i);
  const double r_j = r.dot(u_j);
  // sin^2 from the cross product, not 1 - a^2: the latter is pure rounding
  // noise (~1e-16) for nearly parallel axes.
  const double sin2 = u_i.cross(u_j).squaredNorm();
  const bool parallel = sin2 < kParallelSin2;
  // Minimiser on the infinite lines. The max() keeps the discarded parallel
  // value finite (no 0/0, no FE_INVALID).
  const double s_line = (a * r_j - r_i) / std::max(sin2, kParallelSin2);
  // Parallel seed: midpoint of the overlap of [-h_i, h_i] and the projection
  // of segment j, [-r_i - h_j, -r_i + h_j] (|a| = 1 to 1e-26 here). Without
  // overlap it is the middle of the gap and the clamps below move it to the
  // facing ends.
  const double s_mid = 0.5 * (std::max(-h_i, -r_i - h_j) + std::min(h_i, -r_i + h_j));
  const double s_0 = clamp(parallel ? s_mid : s_line, h_i);
  const double t = clamp(a * s_0 + r_j, h_j);
  const double s = clamp(a * t - r_i, h_i);
  const Vec3 d = r + s * u_i - t * u_j;
  return {s, t, d, d.squaredNorm()};
}

}  // namespace rodflow::geometry
