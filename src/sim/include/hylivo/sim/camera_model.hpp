#pragma once
// Camera projection of the simulator: pinhole with radial-tangential
// distortion or equidistant (Kannala-Brandt) fisheye, the models
// hylivo's config describes (sensors.camera). Pixel (x, y) = (column, row),
// origin at the centre of the top-left pixel.
#include <optional>
#include <vector>

#include <Eigen/Core>

#include <hylivo/sim/sim_config.hpp>

namespace hylivo::sim {

class CameraProjection {
 public:
  /// Throws hylivo::Error(kConfig) for a wrong number of distortion coefficients or bad size.
  explicit CameraProjection(const CameraSimConfig& config);

  /// Pixel of a point in the camera frame (z forward); nullopt behind / outside the image.
  [[nodiscard]] std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& p_cam) const;
  /// Unit bearing of pixel (x, y) (numerical inverse of the distortion).
  [[nodiscard]] Eigen::Vector3d unproject(const Eigen::Vector2d& px) const;
  /// Bearings of all pixel centres, row-major (computed once).
  [[nodiscard]] const std::vector<Eigen::Vector3f>& bearings() const { return bearings_; }
  [[nodiscard]] int width() const { return width_; }
  [[nodiscard]] int height() const { return height_; }

 private:
  [[nodiscard]] Eigen::Vector2d distort(const Eigen::Vector2d& xy) const;  ///< normalised -> distorted normalised
  int width_, height_;
  double fx_, fy_, cx_, cy_;
  hylivo::CameraModel model_;
  std::vector<double> d_;
  std::vector<Eigen::Vector3f> bearings_;
};

}  // namespace hylivo::sim
