#pragma once
// Minimal SO(3) helpers used across modules. The LIO module's manifold layer
// (hylivo/lio/manifold.hpp) builds on these and adds Jacobians.
#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace hylivo::so3 {

inline Eigen::Matrix3d hat(const Eigen::Vector3d& w) {
  Eigen::Matrix3d m;
  m << 0.0, -w.z(), w.y(), w.z(), 0.0, -w.x(), -w.y(), w.x(), 0.0;
  return m;
}

/// Exponential map (Rodrigues), exact with a Taylor expansion near zero.
inline Eigen::Matrix3d exp(const Eigen::Vector3d& w) {
  const double theta2 = w.squaredNorm();
  const Eigen::Matrix3d W = hat(w);
  if (theta2 < 1e-12) {
    return Eigen::Matrix3d::Identity() + W + 0.5 * W * W;
  }
  const double theta = std::sqrt(theta2);
  return Eigen::Matrix3d::Identity() + (std::sin(theta) / theta) * W +
         ((1.0 - std::cos(theta)) / theta2) * W * W;
}

/// Logarithm map, robust near 0 and pi (via the angle-axis decomposition).
inline Eigen::Vector3d log(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

}  // namespace hylivo::so3
