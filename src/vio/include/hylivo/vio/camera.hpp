#pragma once
// Camera models of the visual update: pinhole with radial-tangential
// distortion (k1 k2 p1 p2 [k3]) and the equidistant fisheye model (k1..k4,
// Kannala-Brandt). Pixel coordinates have their origin at the centre of the
// top-left pixel. A calibration's `scale` resizes the image and intrinsics
// (u' = s·(u + 0.5) − 0.5), so large sensors run at a fraction of their size.
#include <array>

#include <Eigen/Core>

#include <hylivo/common/calibration.hpp>

namespace hylivo::vio {

class Camera {
 public:
  /// Throws hylivo::Error(kConfig) for an invalid calibration.
  explicit Camera(const CameraCalibration& calibration);

  [[nodiscard]] int width() const { return width_; }
  [[nodiscard]] int height() const { return height_; }
  [[nodiscard]] double fx() const { return fx_; }
  [[nodiscard]] double fy() const { return fy_; }
  [[nodiscard]] double cx() const { return cx_; }
  [[nodiscard]] double cy() const { return cy_; }
  [[nodiscard]] CameraModel model() const { return model_; }

  /// Pixel of a camera-frame point; false when it is behind the camera.
  bool project(const Eigen::Vector3d& p_cam, Eigen::Vector2d& uv) const;
  /// Pixel and its Jacobian ∂uv/∂p_cam (2x3); false when behind the camera.
  bool project(const Eigen::Vector3d& p_cam, Eigen::Vector2d& uv,
               Eigen::Matrix<double, 2, 3>& J) const;
  /// Unit bearing of a pixel (inverts the distortion by Gauss-Newton; for the
  /// equidistant model also beyond 90° from the axis, where project() fails).
  [[nodiscard]] Eigen::Vector3d unproject(const Eigen::Vector2d& uv) const;

  [[nodiscard]] bool in_image(const Eigen::Vector2d& uv, double border) const {
    return uv.x() >= border && uv.y() >= border && uv.x() <= width_ - 1.0 - border &&
           uv.y() <= height_ - 1.0 - border;
  }

 private:
  /// Distorted normalised coordinates of (x, y) = (X/Z, Y/Z), with ∂/∂(x, y).
  void distort(const Eigen::Vector2d& xy, Eigen::Vector2d& d, Eigen::Matrix2d& J) const;
  void distort_radtan(const Eigen::Vector2d& xy, Eigen::Vector2d& d, Eigen::Matrix2d& J) const;
  void distort_equidistant(const Eigen::Vector2d& xy, Eigen::Vector2d& d, Eigen::Matrix2d& J) const;
  [[nodiscard]] Eigen::Vector3d unproject_equidistant(const Eigen::Vector2d& target) const;

  CameraModel model_;
  int width_;
  int height_;
  double fx_, fy_, cx_, cy_;
  std::array<double, 5> k_{};  ///< radtan: k1 k2 p1 p2 k3; equidistant: k1 k2 k3 k4 0
  bool distorted_ = false;
};

}  // namespace hylivo::vio
