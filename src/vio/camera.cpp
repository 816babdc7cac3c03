#include <hylivo/vio/camera.hpp>

#include <cmath>

#include <Eigen/LU>

#include <hylivo/common/error.hpp>

namespace hylivo::vio {

namespace {

void check_calibration(const CameraCalibration& c) {
  if (c.width <= 0 || c.height <= 0) {
    fail(ErrorCode::kConfig, "sensors.camera: width/height must be positive (got {}x{})", c.width, c.height);
  }
  if (!(c.fx > 0.0) || !(c.fy > 0.0)) {
    fail(ErrorCode::kConfig, "sensors.camera: fx and fy must be positive (got {}, {})", c.fx, c.fy);
  }
  if (!(c.scale > 0.0) || c.scale > 4.0) {
    fail(ErrorCode::kConfig, "sensors.camera.scale must be in (0, 4] (got {})", c.scale);
  }
  const std::size_t n = c.distortion.size();
  if (c.model == CameraModel::kPinholeRadtan && !(n == 0 || n == 4 || n == 5)) {
    fail(ErrorCode::kConfig,
         "sensors.camera.distortion: pinhole_radtan takes 0, 4 (k1 k2 p1 p2) or 5 (.. k3) values, got {}", n);
  }
  if (c.model == CameraModel::kEquidistant && !(n == 0 || n == 4)) {
    fail(ErrorCode::kConfig, "sensors.camera.distortion: equidistant takes 4 values (k1 k2 k3 k4), got {}", n);
  }
}

}  // namespace

Camera::Camera(const CameraCalibration& c) : model_(c.model) {
  check_calibration(c);
  const double s = c.scale;
  width_ = static_cast<int>(std::lround(c.width * s));
  height_ = static_cast<int>(std::lround(c.height * s));
  fx_ = c.fx * s;
  fy_ = c.fy * s;
  cx_ = s * (c.cx + 0.5) - 0.5;
  cy_ = s * (c.cy + 0.5) - 0.5;
  for (std::size_t i = 0; i < c.distortion.size(); ++i) {
    k_[i] = c.distortion[i];
    distorted_ = distorted_ || c.distortion[i] != 0.0;
  }
  if (model_ == CameraModel::kEquidistant) distorted_ = true;  // θ ≠ r even with k = 0
}

void Camera::distort_radtan(const Eigen::Vector2d& xy, Eigen::Vector2d& d, Eigen::Matrix2d& J) const {
  const double x = xy.x(), y = xy.y();
  const double k1 = k_[0], k2 = k_[1], p1 = k_[2], p2 = k_[3], k3 = k_[4];
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const double dradial_dr2 = k1 + r2 * (2.0 * k2 + 3.0 * k3 * r2);
  d.x() = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
  d.y() = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
  const double drx = 2.0 * x * dradial_dr2, dry = 2.0 * y * dradial_dr2;
  J(0, 0) = radial + x * drx + 2.0 * p1 * y + 6.0 * p2 * x;
  J(0, 1) = x * dry + 2.0 * p1 * x + 2.0 * p2 * y;
  J(1, 0) = y * drx + 2.0 * p1 * x + 2.0 * p2 * y;
  J(1, 1) = radial + y * dry + 6.0 * p1 * y + 2.0 * p2 * x;
}

void Camera::distort_equidistant(const Eigen::Vector2d& xy, Eigen::Vector2d& d,
                                 Eigen::Matrix2d& J) const {
  const double r = xy.norm();
  if (r < 1e-9) {
    d = xy;
    J.setIdentity();
    return;
  }
  const double th = std::atan(r);
  const double th2 = th * th;
  const double poly = 1.0 + th2 * (k_[0] + th2 * (k_[1] + th2 * (k_[2] + th2 * k_[3])));
  const double dpoly = 1.0 + th2 * (3.0 * k_[0] + th2 * (5.0 * k_[1] + th2 * (7.0 * k_[2] + th2 * 9.0 * k_[3])));
  const double thd = th * poly;
  const double s = thd / r;
  const double dthd_dr = dpoly / (1.0 + r * r);
  const double ds_dr = (dthd_dr * r - thd) / (r * r);
  d = s * xy;
  J = s * Eigen::Matrix2d::Identity() + (ds_dr / r) * xy * xy.transpose();
}

void Camera::distort(const Eigen::Vector2d& xy, Eigen::Vector2d& d, Eigen::Matrix2d& J) const {
  if (model_ == CameraModel::kEquidistant) {
    distort_equidistant(xy, d, J);
  } else {
    distort_radtan(xy, d, J);
  }
}

bool Camera::project(const Eigen::Vector3d& p, Eigen::Vector2d& uv) const {
  if (p.z() < 1e-6) return false;
  const Eigen::Vector2d xy(p.x() / p.z(), p.y() / p.z());
  if (!distorted_) {
    uv << fx_ * xy.x() + cx_, fy_ * xy.y() + cy_;
    return true;
  }
  Eigen::Vector2d d;
  Eigen::Matrix2d Jd;
  distort(xy, d, Jd);
  uv << fx_ * d.x() + cx_, fy_ * d.y() + cy_;
  return true;
}

bool Camera::project(const Eigen::Vector3d& p, Eigen::Vector2d& uv, Eigen::Matrix<double, 2, 3>& J) const {
  if (p.z() < 1e-6) return false;
  const double iz = 1.0 / p.z();
  const Eigen::Vector2d xy(p.x() * iz, p.y() * iz);
  Eigen::Matrix<double, 2, 3> Jxy;
  Jxy << iz, 0.0, -xy.x() * iz, 0.0, iz, -xy.y() * iz;
  Eigen::Vector2d d = xy;
  Eigen::Matrix2d Jd = Eigen::Matrix2d::Identity();
  if (distorted_) distort(xy, d, Jd);
  uv << fx_ * d.x() + cx_, fy_ * d.y() + cy_;
  J = Eigen::Vector2d(fx_, fy_).asDiagonal() * (Jd * Jxy);
  return true;
}

Eigen::Vector3d Camera::unproject(const Eigen::Vector2d& uv) const {
  const Eigen::Vector2d target((uv.x() - cx_) / fx_, (uv.y() - cy_) / fy_);
  if (model_ == CameraModel::kEquidistant) return unproject_equidistant(target);
  Eigen::Vector2d xy = target;
  if (distorted_) {
    for (int it = 0; it < 20; ++it) {
      Eigen::Vector2d d;
      Eigen::Matrix2d J;
      distort(xy, d, J);
      const Eigen::Vector2d e = d - target;
      if (e.squaredNorm() < 1e-24) break;
      xy -= J.partialPivLu().solve(e);
    }
  }
  return Eigen::Vector3d(xy.x(), xy.y(), 1.0).normalized();
}

Eigen::Vector3d Camera::unproject_equidistant(const Eigen::Vector2d& target) const {
  const double thd = target.norm();
  if (thd < 1e-12) return Eigen::Vector3d::UnitZ();
  // Solve θ (1 + k1 θ² + k2 θ⁴ + k3 θ⁶ + k4 θ⁸) = θd by Newton; valid beyond 90°.
  double th = thd;
  for (int it = 0; it < 20; ++it) {
    const double t2 = th * th;
    const double f = th * (1.0 + t2 * (k_[0] + t2 * (k_[1] + t2 * (k_[2] + t2 * k_[3])))) - thd;
    const double df = 1.0 + t2 * (3.0 * k_[0] + t2 * (5.0 * k_[1] + t2 * (7.0 * k_[2] + t2 * 9.0 * k_[3])));
    const double step = f / df;
    th -= step;
    if (std::abs(step) < 1e-14) break;
  }
  const Eigen::Vector2d dir = target / thd;
  return {std::sin(th) * dir.x(), std::sin(th) * dir.y(), std::cos(th)};
}

}  // namespace hylivo::vio
