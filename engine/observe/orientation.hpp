// Orientation statistics of the particle axes (directors, u ~ -u).
//
// theta: angle between x and the projection of the axis onto the x-y plane,
// in degrees in [-90, 90). Nematic order S: the largest eigenvalue of the
// order tensor <(3 u u - 1) / 2>, with its eigenvector the director.
#pragma once

#include <cmath>
#include <numbers>
#include <vector>

#include "geometry/vec.hpp"

namespace rodflow::observe {

// Angle in degrees of the axis projected on x-y, folded into [-90, 90).
inline double flow_angle_deg(const Vec3& u) noexcept {
  double th = std::atan2(u.y(), u.x()) * (180.0 / std::numbers::pi);
  if (th >= 90.0) th -= 180.0;
  if (th < -90.0) th += 180.0;
  return th;
}

struct OrientationSample {
  // Mean flow angle of the directors: half the circular mean of 2 theta, in
  // (-90, 90] degrees (the arithmetic mean would depend on the cut at +-90).
  double theta_mean_deg = 0.0;
  double order_s = 0.0;             // nematic order parameter S
  double director_angle_deg = 0.0;  // flow angle of the director
};

// Statistics of one configuration; adds each particle's theta to histogram
// (bins of equal width over [-90, 90)) when histogram is not empty.
OrientationSample orientation_sample(const std::vector<Vec3>& axes, std::vector<double>& histogram);

}  // namespace rodflow::observe
