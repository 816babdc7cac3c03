// Descriptor-based local mapping (../shared/DESIGN.md §6 step 4): keypoints
// take the closest projected LiDAR point in a small window and keep or become
// visual map points; the association carries to the next frame.
#include <algorithm>

#include <hylivo/hybrid/hybrid_updater.hpp>

namespace hylivo::hybrid {

void HybridUpdater::project_lidar(const lio::LidarFrameContext& lidar) {
  lidar_pixels_.clear();
  lidar_depth_.clear();
  if (lidar.points_world != nullptr) {
    // The scan was placed in the world with the LiDAR posterior; it is rigid
    // with the body, so it is seen from the camera with that pose.
    const CameraPose pose = camera_pose(lidar_prior_);
    for (const Eigen::Vector3d& p : *lidar.points_world) {
      const Eigen::Vector3d pc = pose.R_cam_world * p + pose.t_cam_world;
      Eigen::Vector2d uv;
      const bool visible = sd_.camera().project(pc, uv);
      lidar_pixels_.push_back(visible ? uv : Eigen::Vector2d(-1.0, -1.0));
      lidar_depth_.push_back(visible ? pc.z() : -1.0);
    }
  }
  association_.build(sd_.camera().width(), sd_.camera().height(), lidar_pixels_, lidar_depth_);
  lidar_used_.assign(lidar_pixels_.size(), 0);
}

namespace {

/// The body motion of the camera update applied to the scan, p' = T_post · T_prior⁻¹ · p
/// (identity when the camera update was skipped or undone).
struct Replace {
  Eigen::Matrix3d dR;
  Eigen::Vector3d dt;
  Replace(const lio::State& prior, const lio::State& post)
      : dR(post.R_world_imu * prior.R_world_imu.transpose()), dt(post.p_world_imu - dR * prior.p_world_imu) {}
  [[nodiscard]] Eigen::Vector3d point(const Eigen::Vector3d& p) const { return dR * p + dt; }
};

/// The plane normal of LiDAR point i, or (no plane) the direction to the camera.
Eigen::Vector3d point_normal(const lio::LidarFrameContext& lidar, std::size_t i, const Eigen::Vector3d& p_world,
                             const Eigen::Vector3d& camera, const Eigen::Matrix3d& dR) {
  if (lidar.normals_world != nullptr && lidar.on_plane != nullptr && (*lidar.on_plane)[i] != 0 &&
      (*lidar.normals_world)[i].squaredNorm() > 0.5) {
    return dR * (*lidar.normals_world)[i];
  }
  return (camera - p_world).normalized();
}

}  // namespace

void HybridUpdater::local_mapping(const lio::LidarFrameContext& lidar, const lio::State& state) {
  project_lidar(lidar);
  if (lidar_pixels_.empty()) return;
  const CameraPose pose = camera_pose(state);
  const Eigen::Vector3d camera_centre = -pose.R_cam_world.transpose() * pose.t_cam_world;
  const Replace replace(lidar_prior_, state);
  const auto& keypoints = current_.features.keypoints;
  auto assign = [&](int keypoint, int map_index) {
    current_.map_point[static_cast<std::size_t>(keypoint)] = map_index;
    current_anchor_[static_cast<std::size_t>(keypoint)] = sd_.map().point(map_index).position;
  };
  auto create = [&](int keypoint, int lidar_index) {
    const auto i = static_cast<std::size_t>(lidar_index);
    const Eigen::Vector3d p = replace.point((*lidar.points_world)[i]);
    const int id = sd_.add_map_point(p, point_normal(lidar, i, p, camera_centre, replace.dR), state);
    if (id < 0) return;
    assign(keypoint, id);
    ++info_.created;
  };
  // Inliers keep their map point when their LiDAR point agrees with it, are
  // re-anchored on the LiDAR point when it does not, and are discarded
  // without a LiDAR point in the window.
  for (std::size_t c = 0; c < correspondences_.size(); ++c) {
    if (corr_inlier_[c] == 0) continue;
    const Correspondence& corr = correspondences_[c];
    const features::Keypoint& k = keypoints[static_cast<std::size_t>(corr.keypoint)];
    const int idx = association_.lookup(k.x, k.y, config_.lidar_window_px);
    if (idx == LidarAssociation::kNone) continue;
    lidar_used_[static_cast<std::size_t>(idx)] = 1;
    const auto map_index = static_cast<int>(corr.map_point);
    const Eigen::Vector3d p = replace.point((*lidar.points_world)[static_cast<std::size_t>(idx)]);
    if ((p - sd_.map().point(map_index).position).norm() <= config_.refresh_distance_m) {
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
}

}  // namespace hylivo::hybrid
