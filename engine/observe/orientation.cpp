#include "observe/orientation.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>

namespace rodflow::observe {

OrientationSample orientation_sample(const std::vector<Vec3>& axes,
                                     std::vector<double>& histogram) {
  OrientationSample out;
  if (axes.empty()) return out;
  Mat3 order = Mat3::Zero();
  double sum_theta = 0.0;
  const auto bins = static_cast<double>(histogram.size());
  for (const Vec3& u : axes) {
    order += 1.5 * u * u.transpose();
    const double th = flow_angle_deg(u);
    sum_theta += th;
    if (!histogram.empty()) {
      const auto b = static_cast<std::size_t>(std::clamp((th + 90.0) / 180.0 * bins, 0.0, bins - 1));
      histogram[b] += 1.0;
    }
  }
  order /= static_cast<double>(axes.size());
  order -= 0.5 * Mat3::Identity();
  Eigen::SelfAdjointEigenSolver<Mat3> eig(order);
  out.order_s = eig.eigenvalues()(2);
  out.director_angle_deg = flow_angle_deg(eig.eigenvectors().col(2));
  out.theta_mean_deg = sum_theta / static_cast<double>(axes.size());
  return out;
}

}  // namespace rodflow::observe
