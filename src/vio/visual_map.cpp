#include <hylivo/vio/visual_map.hpp>

#include <algorithm>
#include <cmath>

#include <hylivo/common/error.hpp>

namespace hylivo::vio {

namespace {

constexpr int kWindowHalf = kWindowSize / 2 - 1;  ///< window origin = floor(px) − 7

int origin_of(double x_level) { return static_cast<int>(std::floor(x_level)) - kWindowHalf; }

}  // namespace

Eigen::Vector2d Observation::origin(int k) const {
  const double s = 1.0 / static_cast<double>(1 << k);
  return {static_cast<double>(origin_of(px.x() * s)), static_cast<double>(origin_of(px.y() * s))};
}

void Observation::patch(int k, float* out) const {
  const double s = 1.0 / static_cast<double>(1 << k);
  const Eigen::Vector2d local = px * s - origin(k);
  const std::uint8_t* w = window(k);
  for (int y = 0; y < kPatchSize; ++y) {
    for (int x = 0; x < kPatchSize; ++x) {
      const double qx = local.x() + patch_offset(x);
      const double qy = local.y() + patch_offset(y);
      const int ix = static_cast<int>(qx), iy = static_cast<int>(qy);
      const auto ax = static_cast<float>(qx - ix), ay = static_cast<float>(qy - iy);
      const std::uint8_t* p = w + iy * kWindowSize + ix;
      out[y * kPatchSize + x] =
          (1.F - ay) * ((1.F - ax) * static_cast<float>(p[0]) + ax * static_cast<float>(p[1])) +
          ay * ((1.F - ax) * static_cast<float>(p[kWindowSize]) + ax * static_cast<float>(p[kWindowSize + 1]));
    }
  }
}

Observation make_observation(const ImagePyramid& pyramid, const Eigen::Vector2d& px,
                             const Eigen::Matrix3d& R_world_cam, const Eigen::Vector3d& p_world_cam,
                             double inv_exposure, TimeNs stamp) {
  Observation o;
  o.R_world_cam = R_world_cam;
  o.p_world_cam = p_world_cam;
  o.px = px;
  o.inv_exposure = inv_exposure;
  o.stamp = stamp;
  for (int k = 0; k < pyramid.levels(); ++k) {
    const cv::Mat& img = pyramid.level(k);
    const Eigen::Vector2d org = o.origin(k);
    const int ox = static_cast<int>(org.x()), oy = static_cast<int>(org.y());
    const bool inside = ox >= 0 && oy >= 0 && ox + kWindowSize <= img.cols && oy + kWindowSize <= img.rows;
    std::uint8_t* w = o.windows.data() + static_cast<std::size_t>(k) * kWindowArea;
    for (int y = 0; y < kWindowSize; ++y) {
      const int sy = std::clamp(oy + y, 0, img.rows - 1);
      const std::uint8_t* row = img.ptr<std::uint8_t>(sy);
      for (int x = 0; x < kWindowSize; ++x) w[y * kWindowSize + x] = row[std::clamp(ox + x, 0, img.cols - 1)];
    }
    if (inside) o.valid_levels = static_cast<std::uint8_t>(o.valid_levels | (1U << k));
  }
  return o;
}

VisualMap::VisualMap(double voxel_size_m, int max_observations, int max_points)
    : inv_voxel_(1.0 / voxel_size_m), max_observations_(max_observations), max_points_(max_points) {
  if (!(voxel_size_m > 0.0)) fail(ErrorCode::kConfig, "vio.visual_voxel_size_m must be positive");
  if (max_observations < 2) fail(ErrorCode::kConfig, "vio.max_observations must be at least 2");
  if (max_points < 1) fail(ErrorCode::kConfig, "vio.max_map_points must be positive");
  points_.reserve(static_cast<std::size_t>(std::min(max_points, 1 << 16)));
}

std::uint64_t VisualMap::key_of(const Eigen::Vector3d& p) const {
  auto axis = [this](double v) {
    const auto i = static_cast<std::int64_t>(std::floor(v * inv_voxel_));
    return static_cast<std::uint64_t>(i + (1 << 20)) & 0x1FFFFFULL;
  };
  return (axis(p.x()) << 42U) | (axis(p.y()) << 21U) | axis(p.z());
}

int VisualMap::add(const Eigen::Vector3d& position, const Eigen::Vector3d& normal, Observation observation,
                   std::int64_t frame) {
  int index = 0;
  if (!free_.empty()) {
    index = free_.back();
    free_.pop_back();
  } else {
    index = static_cast<int>(points_.size());
    points_.emplace_back();
  }
  VisualPoint& p = point(index);
  p.position = position;
  p.normal = normal.normalized();
  p.observations.clear();
  p.observations.reserve(static_cast<std::size_t>(max_observations_));
  p.observations.push_back(std::move(observation));
  p.reference = -1;
  p.last_seen = frame;
  p.voxel = key_of(position);
  p.alive = true;
  voxels_[p.voxel].push_back(index);
  ++alive_;
  return index;
}

void VisualMap::add_observation(int index, Observation observation) {
  VisualPoint& p = point(index);
  if (static_cast<int>(p.observations.size()) >= max_observations_) {
    const int drop = p.reference == 0 ? 1 : 0;  // observations are in time order
    p.observations.erase(p.observations.begin() + drop);
    if (p.reference > drop) --p.reference;
  }
  p.observations.push_back(std::move(observation));
}

const std::vector<int>* VisualMap::voxel(std::uint64_t key) const {
  const auto it = voxels_.find(key);
  return it == voxels_.end() || it->second.empty() ? nullptr : &it->second;
}

void VisualMap::remove(int index) {
  VisualPoint& p = point(index);
  auto it = voxels_.find(p.voxel);
  if (it != voxels_.end()) {
    auto& v = it->second;
    v.erase(std::remove(v.begin(), v.end(), index), v.end());
    if (v.empty()) voxels_.erase(it);
  }
  p.alive = false;
  p.observations.clear();
  p.observations.shrink_to_fit();
  free_.push_back(index);
  --alive_;
}

void VisualMap::evict(const Eigen::Vector3d& center, double radius_m, std::int64_t frame,
                      std::int64_t max_unseen_frames) {
  const double r2 = radius_m * radius_m;
  for (int i = 0; i < static_cast<int>(points_.size()); ++i) {
    const VisualPoint& p = point(i);
    if (!p.alive) continue;
    if ((p.position - center).squaredNorm() > r2 || frame - p.last_seen > max_unseen_frames) remove(i);
  }
  if (alive_ <= max_points_) return;
  std::vector<std::pair<std::int64_t, int>> order;
  order.reserve(static_cast<std::size_t>(alive_));
  for (int i = 0; i < static_cast<int>(points_.size()); ++i) {
    if (point(i).alive) order.emplace_back(point(i).last_seen, i);
  }
  const auto excess = static_cast<std::size_t>(alive_ - max_points_);
  std::nth_element(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(excess), order.end());
  for (std::size_t j = 0; j < excess; ++j) remove(order[j].second);
}

}  // namespace hylivo::vio
