// generateVisualMapPoints, updateVisualMapPoints and updateReferencePatch.
#include <algorithm>
#include <cmath>

#include <hylivo/common/so3.hpp>
#include <hylivo/lio/iterated_update.hpp>
#include <hylivo/vio/sparse_direct.hpp>

namespace hylivo::vio {

int SparseDirectUpdater::add_map_point(const Eigen::Vector3d& p_world, const Eigen::Vector3d& n_world,
                                       const lio::State& state) {
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  camera_pose(state, R, t);
  Eigen::Vector2d uv;
  if (n_world.squaredNorm() < 1e-12 || !camera_.project(R * p_world + t, uv) ||
      !camera_.in_image(uv, config_.border_px)) {
    return -1;
  }
  const Eigen::Matrix3d R_world_cam = R.transpose();
  return map_.add(p_world, n_world,
                  make_observation(pyramid_, uv, R_world_cam, -(R_world_cam * t), state.inv_exposure, stamp_),
                  frame_);
}

void SparseDirectUpdater::maintain_map(const lio::State& state) {
  if (frame_ % config_.evict_every_frames == 0) {
    map_.evict(state.p_world_imu, config_.local_map_radius_m, frame_, config_.max_unseen_frames);
  }
}

int SparseDirectUpdater::generate(const lio::LidarFrameContext& lidar, const lio::State& lidar_state,
                                  const lio::State& state) {
  if (lidar.points_world == nullptr || lidar.normals_world == nullptr || lidar.on_plane == nullptr) return 0;
  // World points of the LiDAR posterior moved by the camera update.
  const lio::Se3 moved = config_.anchor_on_camera_pose ? lio::pose_correction(lidar_state, state) : lio::Se3{};
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  camera_pose(state, R, t);
  const lio::Se3 cam_from_lidar_world = lio::Se3{R, t} * moved;
  std::fill(cell_score_.begin(), cell_score_.end(), -1.F);
  std::fill(cell_lidar_.begin(), cell_lidar_.end(), -1);
  const cv::Mat& img = pyramid_.level(0);
  const auto& points = *lidar.points_world;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if ((*lidar.on_plane)[i] == 0) continue;
    Eigen::Vector2d uv;
    if (!camera_.project(cam_from_lidar_world * points[i], uv) ||
        !camera_.in_image(uv, config_.border_px)) {
      continue;
    }
    const auto c = static_cast<std::size_t>(cell_of(uv));
    if (cell_occupied_[c] != 0) continue;
    const float score = shi_tomasi_score(img, static_cast<int>(std::lround(uv.x())), static_cast<int>(std::lround(uv.y())));
    if (score > cell_score_[c]) {
      cell_score_[c] = score;
      cell_lidar_[c] = static_cast<int>(i);
    }
  }
  int added = 0;
  for (std::size_t c = 0; c < cell_lidar_.size(); ++c) {
    const int i = cell_lidar_[c];
    if (i < 0 || cell_score_[c] < config_.min_shi_tomasi) continue;
    const auto k = static_cast<std::size_t>(i);
    if (add_map_point(moved * points[k], moved.R * (*lidar.normals_world)[k], state) >= 0) {
      cell_occupied_[c] = 1;
      ++added;
    }
  }
  return added;
}

void SparseDirectUpdater::update_map_points(std::span<const PatchTarget> targets, const lio::State& state) {
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  camera_pose(state, R, t);
  const Eigen::Matrix3d R_world_cam = R.transpose();
  const Eigen::Vector3d p_world_cam = -(R_world_cam * t);
  for (const PatchTarget& target : targets) {
    if (target.point < 0) continue;
    VisualPoint& p = map_.point(target.point);
    if (!p.alive) continue;
    p.last_seen = frame_;
    Eigen::Vector2d uv;
    if (!camera_.project(R * p.position + t, uv) || !camera_.in_image(uv, config_.border_px)) continue;
    const Observation& last = p.observations.back();
    const double moved = (p_world_cam - last.p_world_cam).norm();
    const double turned = so3::log(last.R_world_cam.transpose() * R_world_cam).norm();
    const double shifted = (uv - last.px).norm();
    if (moved <= config_.new_obs_distance_m && turned <= config_.new_obs_angle_rad &&
        shifted <= config_.new_obs_pixels) {
      continue;
    }
    map_.add_observation(target.point,
                         make_observation(pyramid_, uv, R_world_cam, p_world_cam, state.inv_exposure, stamp_));
    if (refresh_.size() < refresh_.capacity()) refresh_.push_back(target.point);
  }
}

void SparseDirectUpdater::refine_normal(VisualPoint& p, const lio::LidarFrameContext& lidar) const {
  if (lidar.normals_world == nullptr || lidar.on_plane == nullptr) return;
  const std::pair<std::uint64_t, int> lo{map_.key_of(p.position), -1};
  const double r2 = config_.normal_refine_radius_m * config_.normal_refine_radius_m;
  int best = -1;
  double best_d2 = r2;
  for (auto it = std::lower_bound(lidar_keys_.begin(), lidar_keys_.end(), lo);
       it != lidar_keys_.end() && it->first == lo.first; ++it) {
    const auto i = static_cast<std::size_t>(it->second);
    if ((*lidar.on_plane)[i] == 0) continue;
    const double d2 = ((*lidar.points_world)[i] - p.position).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best = it->second;
    }
  }
  if (best < 0) return;
  const auto k = static_cast<std::size_t>(best);
  const Eigen::Vector3d& n = (*lidar.normals_world)[k];
  if (n.squaredNorm() < 0.5) return;
  // Only a plane through the point refines its normal.
  if (std::abs(n.dot(p.position - (*lidar.points_world)[k])) < 0.25 * config_.normal_refine_radius_m) {
    p.normal = n.normalized();
  }
}

void SparseDirectUpdater::score_observations(VisualPoint& p) {
  const int n = static_cast<int>(p.observations.size());
  if (n < 2) {
    p.reference = n - 1;
    return;
  }
  for (int i = 0; i < n; ++i) p.observations[static_cast<std::size_t>(i)].patch(0, scratch_.data() + i * kPatchArea);
  float best = -1e9F;
  for (int i = 0; i < n; ++i) {
    float sum = 0.F;
    for (int j = 0; j < n; ++j) {
      if (j != i) sum += ncc(scratch_.data() + i * kPatchArea, scratch_.data() + j * kPatchArea, kPatchArea);
    }
    Observation& o = p.observations[static_cast<std::size_t>(i)];
    const Eigen::Vector3d view = (o.p_world_cam - p.position).normalized();
    const auto angle_score = static_cast<float>(std::abs(view.dot(p.normal)));
    o.score = sum / static_cast<float>(n - 1) + static_cast<float>(config_.view_score_weight) * angle_score;
    if (o.score > best) {
      best = o.score;
      p.reference = i;
    }
  }
}

void SparseDirectUpdater::update_reference_patches(const lio::LidarFrameContext& lidar) {
  for (const int idx : refresh_) {
    VisualPoint& p = map_.point(idx);
    if (!p.alive) continue;
    refine_normal(p, lidar);
    score_observations(p);
  }
  refresh_.clear();
}

}  // namespace hylivo::vio
