#include <cmath>

#include <hylivo/common/error.hpp>
#include <hylivo/sim/camera_model.hpp>

namespace hylivo::sim {

CameraProjection::CameraProjection(const CameraSimConfig& c)
    : width_(c.width), height_(c.height), fx_(c.fx), fy_(c.fy), cx_(c.cx), cy_(c.cy), model_(c.model),
      d_(c.distortion) {
  if (width_ < 8 || height_ < 8 || fx_ <= 0 || fy_ <= 0) {
    fail(ErrorCode::kConfig, "sim: camera size {}x{} / focal {} {} is invalid (need >= 8 px and f > 0)", width_,
         height_, fx_, fy_);
  }
  if (model_ == hylivo::CameraModel::kPinholeRadtan) {
    if (d_.size() != 4 && d_.size() != 5) {
      fail(ErrorCode::kConfig, "sim: camera.distortion needs 4 or 5 radtan coefficients (k1 k2 p1 p2 [k3]), got {}",
           d_.size());
    }
  } else if (d_.size() != 4) {
    fail(ErrorCode::kConfig, "sim: camera.distortion needs 4 equidistant coefficients (k1..k4), got {}", d_.size());
  }
  d_.resize(5, 0.0);
  bearings_.resize(static_cast<std::size_t>(width_) * height_);
  for (int y = 0; y < height_; ++y) {
    for (int x = 0; x < width_; ++x) {
      bearings_[static_cast<std::size_t>(y) * width_ + x] = unproject({x, y}).cast<float>();
    }
  }
}

Eigen::Vector2d CameraProjection::distort(const Eigen::Vector2d& xy) const {
  const double x = xy.x(), y = xy.y(), r2 = x * x + y * y;
  if (model_ == hylivo::CameraModel::kPinholeRadtan) {
    const double radial = 1.0 + d_[0] * r2 + d_[1] * r2 * r2 + d_[4] * r2 * r2 * r2;
    return {x * radial + 2.0 * d_[2] * x * y + d_[3] * (r2 + 2.0 * x * x),
            y * radial + d_[2] * (r2 + 2.0 * y * y) + 2.0 * d_[3] * x * y};
  }
  const double r = std::sqrt(r2);
  if (r < 1e-12) return xy;
  const double th = std::atan(r), th2 = th * th;
  const double thd = th * (1.0 + th2 * (d_[0] + th2 * (d_[1] + th2 * (d_[2] + th2 * d_[3]))));
  return xy * (thd / r);
}

std::optional<Eigen::Vector2d> CameraProjection::project(const Eigen::Vector3d& p) const {
  if (p.z() <= 1e-6) return std::nullopt;
  const Eigen::Vector2d m = distort({p.x() / p.z(), p.y() / p.z()});
  const Eigen::Vector2d px(fx_ * m.x() + cx_, fy_ * m.y() + cy_);
  if (px.x() < -0.5 || px.y() < -0.5 || px.x() > width_ - 0.5 || px.y() > height_ - 0.5) return std::nullopt;
  return px;
}

Eigen::Vector3d CameraProjection::unproject(const Eigen::Vector2d& px) const {
  const Eigen::Vector2d target((px.x() - cx_) / fx_, (px.y() - cy_) / fy_);
  // Gauss-Newton on distort(xy) = target with a numerical Jacobian.
  Eigen::Vector2d xy = target;
  for (int it = 0; it < 30; ++it) {
    const Eigen::Vector2d r = distort(xy) - target;
    if (r.norm() < 1e-13) break;
    constexpr double h = 1e-7;
    Eigen::Matrix2d J;
    J.col(0) = (distort(xy + Eigen::Vector2d(h, 0)) - distort(xy)) / h;
    J.col(1) = (distort(xy + Eigen::Vector2d(0, h)) - distort(xy)) / h;
    xy -= J.inverse() * r;
  }
  return Eigen::Vector3d(xy.x(), xy.y(), 1.0).normalized();
}

}  // namespace hylivo::sim
