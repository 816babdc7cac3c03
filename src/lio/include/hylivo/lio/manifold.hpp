#pragma once
// The small Lie-group layer of the LIO core: SO(3) and SE(3) exponential and
// logarithm maps, the right Jacobian of SO(3) and its inverse, and the
// boxplus/boxminus operators with the right perturbation R·Exp(δθ) used by the
// filter state (../shared/DESIGN.md §3). Every Jacobian is tested against
// numerical differentiation in tests/test_manifold.cpp.
//
//   Jr(φ): Exp(φ + δ) ≈ Exp(φ)·Exp(Jr(φ) δ)
//   Jr⁻¹(φ): Log(Exp(φ)·Exp(δ)) ≈ φ + Jr⁻¹(φ) δ
#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <hylivo/common/so3.hpp>

namespace hylivo::lio {

using so3::hat;

inline Eigen::Matrix3d exp_so3(const Eigen::Vector3d& phi) { return so3::exp(phi); }

/// Log of a rotation matrix; re-orthonormalises through a quaternion so that
/// slightly non-orthogonal inputs (accumulated round-off) are handled.
inline Eigen::Vector3d log_so3(const Eigen::Matrix3d& R) {
  Eigen::Quaterniond q(R);
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  const Eigen::Vector3d v = q.vec();
  const double s = v.norm();
  if (s < 1e-10) return 2.0 * v / q.w();
  return (2.0 * std::atan2(s, q.w()) / s) * v;
}

/// Right Jacobian of SO(3).
inline Eigen::Matrix3d right_jacobian(const Eigen::Vector3d& phi) {
  const double t2 = phi.squaredNorm();
  const Eigen::Matrix3d W = hat(phi);
  if (t2 < 1e-10) return Eigen::Matrix3d::Identity() - 0.5 * W + W * W / 6.0;
  const double t = std::sqrt(t2);
  return Eigen::Matrix3d::Identity() - ((1.0 - std::cos(t)) / t2) * W +
         ((t - std::sin(t)) / (t2 * t)) * W * W;
}

/// Inverse of the right Jacobian of SO(3).
inline Eigen::Matrix3d right_jacobian_inverse(const Eigen::Vector3d& phi) {
  const double t2 = phi.squaredNorm();
  const Eigen::Matrix3d W = hat(phi);
  if (t2 < 1e-10) return Eigen::Matrix3d::Identity() + 0.5 * W + W * W / 12.0;
  const double t = std::sqrt(t2);
  const double c = 1.0 / t2 - (1.0 + std::cos(t)) / (2.0 * t * std::sin(t));
  return Eigen::Matrix3d::Identity() + 0.5 * W + c * W * W;
}

/// Left Jacobian of SO(3) (= Jr(−φ)), used by the SE(3) maps.
inline Eigen::Matrix3d left_jacobian(const Eigen::Vector3d& phi) { return right_jacobian(-phi); }
inline Eigen::Matrix3d left_jacobian_inverse(const Eigen::Vector3d& phi) {
  return right_jacobian_inverse(-phi);
}

/// A rigid transform T = (R, t), p' = R p + t.
struct Se3 {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();

  [[nodiscard]] Se3 operator*(const Se3& o) const { return {R * o.R, R * o.t + t}; }
  [[nodiscard]] Eigen::Vector3d operator*(const Eigen::Vector3d& p) const { return R * p + t; }
  [[nodiscard]] Se3 inverse() const { return {R.transpose(), -(R.transpose() * t)}; }
  [[nodiscard]] static Se3 from_matrix(const Eigen::Matrix4d& T) {
    return {T.topLeftCorner<3, 3>(), T.topRightCorner<3, 1>()};
  }
};

/// SE(3) exponential of the twist ξ = (ρ, φ) (translation part first).
inline Se3 exp_se3(const Eigen::Matrix<double, 6, 1>& xi) {
  const Eigen::Vector3d rho = xi.head<3>();
  const Eigen::Vector3d phi = xi.tail<3>();
  return {exp_so3(phi), left_jacobian(phi) * rho};
}

inline Eigen::Matrix<double, 6, 1> log_se3(const Se3& T) {
  const Eigen::Vector3d phi = log_so3(T.R);
  Eigen::Matrix<double, 6, 1> xi;
  xi.head<3>() = left_jacobian_inverse(phi) * T.t;
  xi.tail<3>() = phi;
  return xi;
}

/// SE(3) boxplus / boxminus with the right perturbation T·Exp(ξ).
inline Se3 boxplus_se3(const Se3& T, const Eigen::Matrix<double, 6, 1>& xi) { return T * exp_se3(xi); }
inline Eigen::Matrix<double, 6, 1> boxminus_se3(const Se3& a, const Se3& b) {
  return log_se3(b.inverse() * a);
}

}  // namespace hylivo::lio
