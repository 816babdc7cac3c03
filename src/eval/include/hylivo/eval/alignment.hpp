#pragma once
// Umeyama alignment (Umeyama 1991, "Least-squares estimation of transformation
// parameters between two point patterns"), as used by evo:
//   ref_i ≈ s · R · est_i + t.
#include <array>
#include <string>
#include <utility>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <hylivo/common/types.hpp>

namespace hylivo::eval {

/// How the estimate is aligned to the reference before APE.
enum class Alignment { kSe3, kSim3, kOrigin, kNone };
constexpr auto enum_names(Alignment) {
  return std::array{std::pair{Alignment::kSe3, "se3"}, std::pair{Alignment::kSim3, "sim3"},
                    std::pair{Alignment::kOrigin, "origin"}, std::pair{Alignment::kNone, "none"}};
}
/// Parses "se3" | "sim3" | "origin" | "none" (throws hylivo::Error(kUsage)).
Alignment parse_alignment(const std::string& name);
const char* alignment_name(Alignment a);

/// A similarity transform x ↦ s·R·x + t.
struct Sim3 {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  double s = 1.0;

  [[nodiscard]] Eigen::Vector3d apply(const Eigen::Vector3d& x) const { return s * (R * x) + t; }
  /// Applies the transform to a pose: position scaled and moved, orientation rotated.
  [[nodiscard]] StampedPose apply(const StampedPose& pose) const;
};

/// Least-squares s, R, t with ref ≈ s·R·est + t over corresponding columns.
/// with_scale = false fixes s = 1 (SE(3)). Throws hylivo::Error(kBadData) when
/// fewer than 3 points are given or the points are degenerate (collinear).
Sim3 umeyama(const Eigen::Matrix3Xd& est, const Eigen::Matrix3Xd& ref, bool with_scale);

/// The rigid transform that moves the first estimated pose onto the first reference pose.
Sim3 origin_alignment(const StampedPose& est_first, const StampedPose& ref_first);

}  // namespace hylivo::eval
