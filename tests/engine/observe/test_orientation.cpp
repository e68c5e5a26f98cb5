// Orientation statistics of directors.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "observe/orientation.hpp"
#include "system/random.hpp"

namespace rodflow::observe {
namespace {

Vec3 in_plane(double deg) {
  const double r = deg * std::numbers::pi / 180.0;
  return {std::cos(r), std::sin(r), 0.0};
}

TEST(Orientation, AlignedAxesGiveTheirAngleAndFullOrder) {
  std::vector<Vec3> axes(100, in_plane(30.0));
  for (std::size_t k = 0; k < axes.size(); k += 2) axes[k] = -axes[k];  // directors: u ~ -u
  std::vector<double> hist(36, 0.0);
  const auto o = orientation_sample(axes, hist);
  EXPECT_NEAR(o.theta_mean_deg, 30.0, 1e-9);
  EXPECT_NEAR(o.order_s, 1.0, 1e-12);
  EXPECT_NEAR(o.director_angle_deg, 30.0, 1e-9);
  EXPECT_EQ(hist[static_cast<std::size_t>((30.0 + 90.0) / 5.0)], 100.0);
}

TEST(Orientation, MeanOfDirectorsIgnoresTheCutAtNinetyDegrees) {
  // Axes at +80 and -80 degrees are 20 degrees apart around 90: the mean is
  // 90 (the arithmetic mean of the folded angles would be 0).
  std::vector<Vec3> axes = {in_plane(80.0), in_plane(-80.0)};
  std::vector<double> hist;
  const double m = orientation_sample(axes, hist).theta_mean_deg;
  EXPECT_NEAR(std::abs(m), 90.0, 1e-9);
}

TEST(Orientation, IsotropicAxesHaveNoOrder) {
  Random rng(4);
  std::vector<Vec3> axes(20000);
  for (auto& u : axes) u = rng.unit_vector();
  std::vector<double> hist;
  // S of N isotropic directors is positive, of order 1/sqrt(N) (the largest
  // eigenvalue of a noisy zero matrix).
  const double s = orientation_sample(axes, hist).order_s;
  EXPECT_GT(s, 0.0);
  EXPECT_LT(s, 5.0 / std::sqrt(static_cast<double>(axes.size())));
}

}  // namespace
}  // namespace rodflow::observe
