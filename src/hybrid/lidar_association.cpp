#include <hylivo/hybrid/lidar_association.hpp>

#include <cmath>
#include <limits>

#include <hylivo/common/error.hpp>

namespace hylivo::hybrid {

void LidarAssociation::build(int width, int height, const std::vector<Eigen::Vector2d>& pixels,
                             const std::vector<double>& depth) {
  if (width <= 0 || height <= 0) {
    fail(ErrorCode::kBadData, "hybrid LiDAR association: image size {}x{} must be positive", width, height);
  }
  if (pixels.size() != depth.size()) {
    fail(ErrorCode::kBadData, "hybrid LiDAR association: {} pixels but {} depths; pass one depth per point",
         pixels.size(), depth.size());
  }
  const auto area = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  if (width != width_ || height != height_ || owner_.size() != area) {
    width_ = width;
    height_ = height;
    owner_.assign(area, kNone);
    depth_.assign(area, std::numeric_limits<double>::infinity());
    touched_.clear();
  }
  for (const int p : touched_) {
    owner_[static_cast<std::size_t>(p)] = kNone;
    depth_[static_cast<std::size_t>(p)] = std::numeric_limits<double>::infinity();
  }
  touched_.clear();
  pixels_.assign(pixels.begin(), pixels.end());
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    const double d = depth[i];
    if (!(d > 0.0) || !pixels[i].allFinite()) continue;
    const long col = std::lround(pixels[i].x());
    const long row = std::lround(pixels[i].y());
    if (col < 0 || row < 0 || col >= width_ || row >= height_) continue;
    const auto p = static_cast<std::size_t>(row * width_ + col);
    if (owner_[p] == kNone) touched_.push_back(static_cast<int>(p));
    if (d < depth_[p]) {
      depth_[p] = d;
      owner_[p] = static_cast<int>(i);
    }
  }
}

int LidarAssociation::at(int col, int row) const {
  if (col < 0 || row < 0 || col >= width_ || row >= height_) return kNone;
  return owner_[static_cast<std::size_t>(row * width_ + col)];
}

int LidarAssociation::lookup(double u, double v, int window) const {
  if (!std::isfinite(u) || !std::isfinite(v)) return kNone;
  const int half = window / 2;
  const auto col0 = static_cast<int>(std::lround(u));
  const auto row0 = static_cast<int>(std::lround(v));
  int best = kNone;
  double best_d2 = std::numeric_limits<double>::infinity();
  for (int row = row0 - half; row <= row0 + half; ++row) {
    for (int col = col0 - half; col <= col0 + half; ++col) {
      const int idx = at(col, row);
      if (idx == kNone) continue;
      const double d2 = (pixels_[static_cast<std::size_t>(idx)] - Eigen::Vector2d(u, v)).squaredNorm();
      if (d2 < best_d2) {
        best_d2 = d2;
        best = idx;
      }
    }
  }
  return best;
}

}  // namespace hylivo::hybrid
