// Descriptor-based local mapping (../shared/DESIGN.md §6 step 4): keypoints
// take the closest projected LiDAR point in a small window and keep or become
// visual map points; the association carries to the next frame.
#include <algorithm>
#include <cmath>

#include <hylivo/hybrid/hybrid_updater.hpp>
#include <hylivo/lio/iterated_update.hpp>

namespace hylivo::hybrid {

namespace {

/// Appends the pixel and depth of world point `p` under `pose` (-1, -1 and depth -1 when not visible:
/// LidarAssociation::build ignores it).
void append_projection(const vio::Camera& camera, const CameraPose& pose, const Eigen::Vector3d& p,
                       std::vector<Eigen::Vector2d>& pixels, std::vector<double>& depth) {
  const Eigen::Vector3d pc = pose.R_cam_world * p + pose.t_cam_world;
  Eigen::Vector2d uv;
  const bool visible = camera.project(pc, uv);
  pixels.push_back(visible ? uv : Eigen::Vector2d(-1.0, -1.0));
  depth.push_back(visible ? pc.z() : -1.0);
}

}  // namespace

void HybridUpdater::collect_lidar(const lio::LidarFrameContext& lidar, const lio::State& state) {
  lidar_points_.clear();
  const TimeNs oldest = lidar.stamp - static_cast<TimeNs>(config_.lidar_memory_s * 1e9);
  for (std::size_t k = 0; k < sweep_count_; ++k) {
    const Sweep& s = sweeps_[(sweep_head_ + k) % sweeps_.size()];
    if (s.stamp >= oldest && s.stamp < lidar.stamp) lidar_points_.insert(lidar_points_.end(), s.points.begin(), s.points.end());
  }
  current_begin_ = lidar_points_.size();
  if (lidar.points_world != nullptr) {
    // The scan was placed in the world with the LiDAR posterior and is rigid
    // with the body: the camera update moves it along, p' = T_post T_prior⁻¹ p.
    // (identity when the camera update was skipped or undone)
    const lio::Se3 replace = lio::pose_correction(lidar_prior_, state);
    for (std::size_t i = 0; i < lidar.points_world->size(); ++i) {
      const bool plane = lidar.normals_world != nullptr && lidar.on_plane != nullptr && (*lidar.on_plane)[i] != 0 &&
                         (*lidar.normals_world)[i].squaredNorm() > 0.5;
      lidar_points_.push_back({replace * (*lidar.points_world)[i],
                               plane ? Eigen::Vector3d(replace.R * (*lidar.normals_world)[i]) : Eigen::Vector3d::Zero()});
    }
  }
  const CameraPose pose = camera_pose(state);
  lidar_pixels_.clear();
  lidar_depth_.clear();
  for (const LidarSample& s : lidar_points_) append_projection(sd_.camera(), pose, s.p, lidar_pixels_, lidar_depth_);
  association_.build(sd_.camera().width(), sd_.camera().height(), lidar_pixels_, lidar_depth_);
  lidar_used_.assign(lidar_pixels_.size(), 0);
}

void HybridUpdater::remember_lidar(TimeNs stamp) {
  if (config_.lidar_memory_s <= 0.0) return;
  if (sweeps_.empty()) sweeps_.resize(16);
  const TimeNs oldest = stamp - static_cast<TimeNs>(config_.lidar_memory_s * 1e9);
  while (sweep_count_ > 0 && (sweeps_[sweep_head_].stamp < oldest || sweep_count_ == sweeps_.size())) {
    sweep_head_ = (sweep_head_ + 1) % sweeps_.size();
    --sweep_count_;
  }
  Sweep& s = sweeps_[(sweep_head_ + sweep_count_) % sweeps_.size()];
  ++sweep_count_;
  s.stamp = stamp;
  s.points.assign(lidar_points_.begin() + static_cast<std::ptrdiff_t>(current_begin_), lidar_points_.end());
}

void HybridUpdater::local_mapping(const lio::LidarFrameContext& lidar, const lio::State& state) {
  collect_lidar(lidar, state);
  if (lidar_points_.empty()) return;
  const CameraPose pose = camera_pose(state);
  const Eigen::Vector3d camera_centre = -pose.R_cam_world.transpose() * pose.t_cam_world;
  const auto& keypoints = current_.features.keypoints;
  auto assign = [&](int keypoint, int map_index) {
    current_.map_point[static_cast<std::size_t>(keypoint)] = map_index;
    current_anchor_[static_cast<std::size_t>(keypoint)] = fmap().map().point(map_index).position;
    if (static_cast<std::size_t>(map_index) >= point_claimed_.size()) {
      point_claimed_.resize(static_cast<std::size_t>(fmap().map().capacity_used()), -1);
    }
    point_claimed_[static_cast<std::size_t>(map_index)] = current_.stamp;
  };
  auto claimed = [&](int map_index) {
    return static_cast<std::size_t>(map_index) < point_claimed_.size() &&
           point_claimed_[static_cast<std::size_t>(map_index)] == current_.stamp;
  };
  // The LiDAR point lies on the map point's surface (distance along its normal).
  auto on_surface = [&](const Eigen::Vector3d& p, int map_index) {
    const vio::VisualPoint& m = fmap().map().point(map_index);
    return std::abs(m.normal.dot(p - m.position)) <= config_.refresh_distance_m;
  };
  // The map points in view, projected under the posterior: a keypoint may take
  // the one closest to it in its window when it lies on the keypoint's LiDAR
  // point's surface (one per pixel, the nearest along the ray).
  if (config_.reuse_map_points) {
    map_pixels_.clear();
    map_depth_.clear();
    for (const int q : fmap().visible_points()) {
      append_projection(sd_.camera(), pose, fmap().map().point(q).position, map_pixels_, map_depth_);
    }
    map_index_.build(sd_.camera().width(), sd_.camera().height(), map_pixels_, map_depth_);
  }
  auto existing = [&](const features::Keypoint& k, const Eigen::Vector3d& p) {
    const int j = map_index_.lookup(k.x, k.y, config_.lidar_window_px);
    if (j == LidarAssociation::kNone) return -1;
    const int q = fmap().visible_points()[static_cast<std::size_t>(j)];
    return fmap().map().point(q).alive && !claimed(q) && on_surface(p, q) ? q : -1;
  };
  auto create = [&](int keypoint, int lidar_index) {
    const LidarSample& l = lidar_points_[static_cast<std::size_t>(lidar_index)];
    if (config_.reuse_map_points) {
      const int q = existing(keypoints[static_cast<std::size_t>(keypoint)], l.p);
      if (q >= 0) {
        assign(keypoint, q);
        ++info_.reused;
        return;
      }
    }
    // Without a plane normal the point faces the camera.
    const Eigen::Vector3d normal = l.n.squaredNorm() > 0.5 ? l.n : Eigen::Vector3d((camera_centre - l.p).normalized());
    const int id = fmap().add_map_point(l.p, normal, state);
    if (id < 0) return;
    assign(keypoint, id);
    ++info_.created;
  };
  // Inliers keep their map point when their LiDAR point lies on its plane, are
  // re-anchored on the LiDAR point when it does not, and keep it without a
  // LiDAR point in the window (hybrid.carry_without_lidar; off: the track ends).
  for (std::size_t c = 0; c < correspondences_.size(); ++c) {
    if (corr_inlier_[c] == 0) continue;
    const Correspondence& corr = correspondences_[c];
    const features::Keypoint& k = keypoints[static_cast<std::size_t>(corr.keypoint)];
    const auto map_index = static_cast<int>(corr.map_point);
    const int idx = association_.lookup(k.x, k.y, config_.lidar_window_px);
    if (idx == LidarAssociation::kNone) {
      if (config_.carry_without_lidar && !claimed(map_index)) {
        assign(corr.keypoint, map_index);
        ++info_.carried;
      }
      continue;
    }
    lidar_used_[static_cast<std::size_t>(idx)] = 1;
    if (on_surface(lidar_points_[static_cast<std::size_t>(idx)].p, map_index) && !claimed(map_index)) {
      assign(corr.keypoint, map_index);
      ++info_.carried;
    } else {
      create(corr.keypoint, idx);
    }
  }
  // Every other keypoint (new, unmatched, or an outlier), best score first.
  order_.clear();
  for (int j = 0; j < static_cast<int>(keypoints.size()); ++j) {
    if (current_.map_point[static_cast<std::size_t>(j)] == kNoMapPoint) order_.push_back(j);
  }
  std::sort(order_.begin(), order_.end(), [&](int a, int b) {
    const float sa = keypoints[static_cast<std::size_t>(a)].score;
    const float sb = keypoints[static_cast<std::size_t>(b)].score;
    return sa != sb ? sa > sb : a < b;
  });
  for (const int j : order_) {
    if (info_.created >= config_.max_map_points) break;
    const features::Keypoint& k = keypoints[static_cast<std::size_t>(j)];
    const int idx = association_.lookup(k.x, k.y, config_.lidar_window_px);
    if (idx == LidarAssociation::kNone || lidar_used_[static_cast<std::size_t>(idx)] != 0) continue;
    lidar_used_[static_cast<std::size_t>(idx)] = 1;
    create(j, idx);
  }
  remember_lidar(lidar.stamp);
}

}  // namespace hylivo::hybrid
