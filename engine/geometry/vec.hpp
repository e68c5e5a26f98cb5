// Basic vector types of the engine. Eigen fixed-size types, no heap.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace rodflow {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;

}  // namespace rodflow
