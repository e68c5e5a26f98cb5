#include "observe/orientation.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>

namespace rodflow::observe {

OrientationSample orientation_sample(const std::vector<Vec3>& axes,
                                     std::vector<double>& histogram) {
  OrientationSample out;
  if (axes.empty()) return out;
  Mat3 order = Mat3::Zero();
  // Axes are directors (theta ~ theta + 180): their mean angle is the
  // circular mean of the doubled angle, halved, independent of where the
  // interval is cut.
  double sum_cos2 = 0.0, sum_sin2 = 0.0;
  const auto bins = static_cast<double>(histogram.size());
  for (const Vec3& u : axes) {
    order += 1.5 * u * u.transpose();
    const double th = flow_angle_deg(u);
    const double rad = th * (std::numbers::pi / 180.0);
    sum_cos2 += std::cos(2.0 * rad);
    sum_sin2 += std::sin(2.0 * rad);
    if (!histogram.empty()) {
      const auto b =
          static_cast<std::size_t>(std::clamp((th + 90.0) / 180.0 * bins, 0.0, bins - 1));
      histogram[b] += 1.0;
    }
  }
  order /= static_cast<double>(axes.size());
  order -= 0.5 * Mat3::Identity();
  Eigen::SelfAdjointEigenSolver<Mat3> eig(order);
  out.order_s = eig.eigenvalues()(2);
  out.director_angle_deg = flow_angle_deg(eig.eigenvectors().col(2));
  out.theta_mean_deg = 0.5 * std::atan2(sum_sin2, sum_cos2) * (180.0 / std::numbers::pi);
  return out;
}

}  // namespace rodflow::observe
