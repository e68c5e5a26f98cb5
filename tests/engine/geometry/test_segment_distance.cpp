// Unit tests of geometry::closest_points. Every expectation is either an
// analytic answer or an independent brute-force minimisation of |P(s)-Q(t)|.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <utility>
#include <vector>

#include "geometry/segment_distance.hpp"

namespace {

using rodflow::Vec3;
using rodflow::geometry::closest_points;
using rodflow::geometry::kParallelSin2;
using rodflow::geometry::SegmentClosest;

// Golden-section minimum of a convex function on [lo, hi]. 100 steps shrink
// the bracket by 0.618^100 ~ 1e-21: converged to rounding.
template <class F>
double convex_min(F f, double lo, double hi) {
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double a = lo, b = hi;
  double x1 = b - g * (b - a), x2 = a + g * (b - a);
  double f1 = f(x1), f2 = f(x2);
  for (int k = 0; k < 100; ++k) {
    if (f1 < f2) {
      b = x2, x2 = x1, f2 = f1, x1 = b - g * (b - a), f1 = f(x1);
    } else {
      a = x1, x1 = x2, f1 = f2, x2 = a + g * (b - a), f2 = f(x2);
    }
  }
  return std::min({f1, f2, f(lo), f(hi)});
}

// Brute force: |d|^2 is jointly convex in (s, t), so min_t |d|^2 is convex in
// s and a nested 1D search finds the global minimum. Returns the distance.
double brute_force_distance(const Vec3& r, const Vec3& u_i, double h_i, const Vec3& u_j,
                            double h_j) {
  const auto over_t = [&](double s) {
    return convex_min([&](double t) { return (r + s * u_i - t * u_j).squaredNorm(); }, -h_j, h_j);
  };
  return std::sqrt(convex_min(over_t, -h_i, h_i));
}

// Invariants every result must satisfy.
void expect_consistent(const SegmentClosest& c, const Vec3& r, const Vec3& u_i, double h_i,
                       const Vec3& u_j, double h_j) {
  ASSERT_TRUE(std::isfinite(c.s) && std::isfinite(c.t) && std::isfinite(c.dist2));
  EXPECT_LE(std::abs(c.s), h_i);
  EXPECT_LE(std::abs(c.t), h_j);
  const Vec3 d = r + c.s * u_i - c.t * u_j;
  EXPECT_LT((c.d - d).norm(), 1e-13 * (1.0 + r.norm()));
  EXPECT_NEAR(c.dist2, c.d.squaredNorm(), 1e-14 * (1.0 + c.dist2));
}

// Checks a known configuration: distance and both parameters.
void expect_case(const Vec3& r, const Vec3& u_i, double h_i, const Vec3& u_j, double h_j,
                 double dist, double s, double t) {
  const SegmentClosest c = closest_points(r, u_i, h_i, u_j, h_j);
  expect_consistent(c, r, u_i, h_i, u_j, h_j);
  EXPECT_NEAR(std::sqrt(c.dist2), dist, 1e-12);
  EXPECT_NEAR(c.s, s, 1e-12);
  EXPECT_NEAR(c.t, t, 1e-12);
}

const Vec3 ex = Vec3::UnitX(), ey = Vec3::UnitY(), ez = Vec3::UnitZ();

struct Pair {
  Vec3 r, u_i, u_j;
  double h_i, h_j;
};

// Random pairs: r in [-3, 3]^3, isotropic axes, h in [0, 2]. Mixed in: h = 0
// exactly (points), exactly (anti)parallel axes and axes tilted by 1e-7..1e-14.
std::vector<Pair> random_pairs(int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::normal_distribution<double> gauss;
  const auto unit = [&] { return Vec3(gauss(rng), gauss(rng), gauss(rng)).normalized(); };
  std::vector<Pair> pairs;
  for (int k = 0; k < n; ++k) {
    Pair p;
    p.r = Vec3(6 * uni(rng) - 3, 6 * uni(rng) - 3, 6 * uni(rng) - 3);
    p.u_i = unit();
    p.u_j = unit();
    p.h_i = 2 * uni(rng);
    p.h_j = 2 * uni(rng);
    if (k % 10 == 1) p.h_i = 0.0;
    if (k % 7 == 2) p.h_j = 0.0;
    if (k % 11 == 3) p.u_j = (k % 2 ? 1.0 : -1.0) * p.u_i;
    if (k % 13 == 4) {
      const double angle = std::pow(10.0, -7.0 - 7.0 * uni(rng));
      const Vec3 w = p.u_i.cross(unit()).normalized();
      p.u_j = (k % 2 ? 1.0 : -1.0) * (std::cos(angle) * p.u_i + std::sin(angle) * w);
    }
    // More close (overlapping) pairs than a uniform box gives.
    if (k % 5 == 0) p.r *= 0.4;
    pairs.push_back(p);
  }
  return pairs;
}

TEST(SegmentDistance, RandomPairsMatchBruteForce) {
  for (const Pair& p : random_pairs(5000, 12345)) {
    const SegmentClosest c = closest_points(p.r, p.u_i, p.h_i, p.u_j, p.h_j);
    expect_consistent(c, p.r, p.u_i, p.h_i, p.u_j, p.h_j);
    const double bf = brute_force_distance(p.r, p.u_i, p.h_i, p.u_j, p.h_j);
    EXPECT_NEAR(std::sqrt(c.dist2), bf, 1e-9);
    // The brute-force value is attained at a feasible point: we may never be
    // worse (beyond the parallel midpoint rule's < 1e-13 h).
    EXPECT_LE(std::sqrt(c.dist2), bf + 1e-12);
  }
}

TEST(SegmentDistance, SwapGivesSameDistanceAndSwappedParameters) {
  for (const Pair& p : random_pairs(2000, 777)) {
    const SegmentClosest c = closest_points(p.r, p.u_i, p.h_i, p.u_j, p.h_j);
    const SegmentClosest w = closest_points(-p.r, p.u_j, p.h_j, p.u_i, p.h_i);
    EXPECT_NEAR(c.dist2, w.dist2, 1e-12);
    EXPECT_LT((c.d + w.d).norm(), 1e-9);
    // s and t are unique unless the axes are nearly parallel; exactly parallel
    // ones must give the symmetric midpoint.
    const double sin2 = p.u_i.cross(p.u_j).squaredNorm();
    if (sin2 > 1e-4 || sin2 == 0.0) {
      EXPECT_NEAR(c.s, w.t, 1e-9);
      EXPECT_NEAR(c.t, w.s, 1e-9);
    }
  }
}

TEST(SegmentDistance, CrossedPerpendicular) {
  expect_case(Vec3(0, 0, 1.5), ex, 1.0, ey, 1.0, 1.5, 0.0, 0.0);
  // d = (0.3 + s, -0.4 - t, 1.5): s = -0.3, t = -0.4.
  expect_case(Vec3(0.3, -0.4, 1.5), ex, 1.0, ey, 1.0, 1.5, -0.3, -0.4);
  // Foot beyond the end of i: d = (2 + s, -t, 1), s = -1, t = 0.
  expect_case(Vec3(2, 0, 1), ex, 1.0, ey, 1.0, std::sqrt(2.0), -1.0, 0.0);
  // Both clamped: d = (3 + s, 3 - t, 1) at s = -1, t = 1 is (2, 2, 1).
  expect_case(Vec3(3, 3, 1), ex, 1.0, ey, 1.0, 3.0, -1.0, 1.0);
}

TEST(SegmentDistance, ParallelSideBySideSymmetricIsExactlyCentred) {
  const SegmentClosest c = closest_points(Vec3(1.2, 0, 0), ez, 1.0, ez, 1.0);
  EXPECT_EQ(c.s, 0.0);
  EXPECT_EQ(c.t, 0.0);
  EXPECT_NEAR(std::sqrt(c.dist2), 1.2, 1e-15);
  const SegmentClosest a = closest_points(Vec3(0, -0.7, 0), ex, 1.5, -ex, 1.5);
  EXPECT_EQ(a.s, 0.0);
  EXPECT_EQ(a.t, 0.0);
  EXPECT_NEAR(std::sqrt(a.dist2), 0.7, 1e-15);
}

TEST(SegmentDistance, ParallelShiftedGivesMidpointOfOverlap) {
  // Axial coordinates (frame of c_j): i covers 0.5 + s in [-0.5, 1.5], j covers
  // t in [-1, 1]; overlap [-0.5, 1], midpoint 0.25.
  expect_case(Vec3(1.2, 0, 0.5), ez, 1.0, ez, 1.0, 1.2, -0.25, 0.25);
  // Antiparallel: j's axial coordinate is -t.
  expect_case(Vec3(1.2, 0, 0.5), ez, 1.0, -ez, 1.0, 1.2, -0.25, -0.25);
}

TEST(SegmentDistance, ParallelAxialShiftSweepFollowsOverlapMidpoint) {
  const double h_i = 1.3, h_j = 0.6, lateral = 0.9;
  for (int k = -300; k <= 300; ++k) {  // z from -3 to 3 in steps of 0.01, both ends
    const double z = 0.01 * k;
    // Axial intervals in the frame of c_j: i is [z - h_i, z + h_i], j is [-h_j, h_j].
    const double lo = std::max(z - h_i, -h_j), hi = std::min(z + h_i, h_j);
    double t, gap;
    if (lo <= hi) {
      t = 0.5 * (lo + hi), gap = 0.0;
    } else {
      t = z > 0 ? h_j : -h_j, gap = lo - hi;
    }
    const double s = std::clamp(t - z, -h_i, h_i);
    const double dist = std::hypot(lateral, gap);
    expect_case(Vec3(lateral, 0, z), ez, h_i, ez, h_j, dist, s, t);
    expect_case(Vec3(lateral, 0, z), ez, h_i, -ez, h_j, dist, s, -t);
  }
}

TEST(SegmentDistance, CollinearEndToEndWithGap) {
  // i covers [1.5, 3.5] on the x axis, j covers [-1, 1]: gap 0.5 at s = -1, t = 1.
  expect_case(Vec3(2.5, 0, 0), ex, 1.0, ex, 1.0, 0.5, -1.0, 1.0);
  expect_case(Vec3(2.5, 0, 0), ex, 1.0, -ex, 1.0, 0.5, -1.0, -1.0);
  expect_case(Vec3(-2.5, 0, 0), -ex, 1.0, ex, 1.0, 0.5, -1.0, -1.0);
}

TEST(SegmentDistance, CollinearOverlapping) {
  // i covers [-0.5, 1.5], j covers [-1, 1]: overlap [-0.5, 1], midpoint 0.25.
  expect_case(Vec3(0.5, 0, 0), ex, 1.0, ex, 1.0, 0.0, -0.25, 0.25);
  expect_case(Vec3(0, 0, 0), ey, 1.0, -ey, 0.5, 0.0, 0.0, 0.0);
}

TEST(SegmentDistance, ParallelWithoutAxialOverlap) {
  // i covers z in [2, 4], j covers [-1, 1]: facing ends z = 2 and z = 1,
  // d = (1, 0, 1).
  expect_case(Vec3(1, 0, 3), ez, 1.0, ez, 1.0, std::sqrt(2.0), -1.0, 1.0);
  expect_case(Vec3(1, 0, -3), ez, 1.0, -ez, 1.0, std::sqrt(2.0), 1.0, 1.0);
}

TEST(SegmentDistance, TConfiguration) {
  // j along y with its upper end 0.3 below the centre of i (along x).
  expect_case(Vec3(0, 1.3, 0), ex, 1.0, ey, 1.0, 0.3, 0.0, 1.0);
  // Same with the stem 0.4 off centre: d = (-0.4 + s, 1.3 - t, 0).
  expect_case(Vec3(-0.4, 1.3, 0), ex, 1.0, ey, 1.0, 0.3, 0.4, 1.0);
  // Stem end of i against the middle of j.
  expect_case(Vec3(0, 0, 1.3), ez, 1.0, ex, 1.0, 0.3, -1.0, 0.0);
}

TEST(SegmentDistance, PointAndSegment) {
  const Vec3 u = Vec3(1, 2, -2) / 3.0;  // arbitrary: irrelevant for a point
  // Point i at (0.6, 0.8, 0.5) from the centre of j (along z): foot t = 0.5.
  expect_case(Vec3(0.6, 0.8, 0.5), u, 0.0, ez, 1.0, 1.0, 0.0, 0.5);
  // Beyond the end: nearest is t = 1, d = (0.6, 0, 1).
  expect_case(Vec3(0.6, 0, 2), u, 0.0, ez, 1.0, std::sqrt(1.36), 0.0, 1.0);
  // Mirrored: point j. d = r + s e_z with r = (-0.6, -0.8, -0.5).
  expect_case(Vec3(-0.6, -0.8, -0.5), ez, 1.0, u, 0.0, 1.0, 0.5, 0.0);
  // Point on the axis of a parallel "segment": parallel branch with h = 0.
  expect_case(Vec3(0.3, 0, 0.2), ez, 0.0, ez, 1.0, 0.3, 0.0, 0.2);
}

TEST(SegmentDistance, PointAndPoint) {
  expect_case(Vec3(1, 2, 2), ex, 0.0, ey, 0.0, 3.0, 0.0, 0.0);
  expect_case(Vec3(1, 2, 2), ex, 0.0, ex, 0.0, 3.0, 0.0, 0.0);
  expect_case(Vec3(0, 0, 0), ex, 0.0, -ex, 0.0, 0.0, 0.0, 0.0);
}

TEST(SegmentDistance, UnequalLengths) {
  // Parallel: j's [-0.5, 0.5] lies inside i's [-1.7, 2.3]: midpoint 0.
  expect_case(Vec3(1, 0, 0.3), ez, 2.0, ez, 0.5, 1.0, -0.3, 0.0);
  // Crossed: d = (-1.5 + s, 1.2 - t, 0.7), s = 1.5 free, t clamped to 0.5.
  expect_case(Vec3(-1.5, 1.2, 0.7), ex, 2.0, ey, 0.5, std::sqrt(0.98), 1.5, 0.5);
  // Collinear: i covers [-5, -1], j covers [-0.5, 0.5]: gap 0.5.
  expect_case(Vec3(-3, 0, 0), ex, 2.0, ex, 0.5, 0.5, 2.0, -0.5);
  // Short i across the middle of a long j.
  expect_case(Vec3(0.2, 0, 0.8), ey, 0.1, ex, 2.0, 0.8, 0.0, 0.2);
}

// Sweep the angle between side-by-side rods through zero. In the coplanar
// configuration the true minimum sits at the converging end, which is the
// worst case for the parallel midpoint rule.
TEST(SegmentDistance, NearParallelSweepIsContinuousAndExact) {
  std::vector<double> angles = {0.0};
  for (int k = 0; k <= 64; ++k) {
    const double a = 1e-3 * std::pow(10.0, -0.25 * k);  // 1e-3 down to 1e-19
    angles.insert(angles.end(), {a, -a});
  }
  const double a_tol = std::sqrt(kParallelSin2);
  for (double f : {0.5, 0.999, 0.99999, 1.00001, 1.001, 2.0}) {
    angles.insert(angles.end(), {f * a_tol, -f * a_tol});
  }
  std::sort(angles.begin(), angles.end());

  const double h_i = 1.0, h_j = 0.8;
  const std::pair<Vec3, double> setups[] = {
      {Vec3(0, 1.1, 0.3), 1.0},   // coplanar, parallel
      {Vec3(0, 1.1, 0.3), -1.0},  // coplanar, antiparallel
      {Vec3(1.1, 0, 0.3), 1.0},   // skew
      {Vec3(0.4, -0.9, -1.5), -1.0},
  };
  for (const auto& [r, sign] : setups) {
    double prev_angle = 0.0, prev_dist = 0.0;
    for (std::size_t k = 0; k < angles.size(); ++k) {
      const double phi = angles[k];
      const Vec3 u_j = sign * (std::cos(phi) * ez + std::sin(phi) * ey);
      const SegmentClosest c = closest_points(r, ez, h_i, u_j, h_j);
      expect_consistent(c, r, ez, h_i, u_j, h_j);
      const double dist = std::sqrt(c.dist2);
      EXPECT_NEAR(dist, brute_force_distance(r, ez, h_i, u_j, h_j), 1e-12) << "angle " << phi;
      // Lipschitz: tilting u_j by dphi moves any point of j by <= h_j dphi.
      if (k > 0) {
        EXPECT_LE(std::abs(dist - prev_dist), h_j * (phi - prev_angle) + 1e-12) << "angle " << phi;
      }
      prev_angle = phi, prev_dist = dist;
    }
  }
}

}  // namespace
