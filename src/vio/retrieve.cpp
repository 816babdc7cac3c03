// retrieveFromVisualSparseMap: grid selection, occlusion check, reference
// observation, affine warp and patch-error gate.
#include <algorithm>
#include <cmath>
#include <limits>

#include <hylivo/common/error.hpp>
#include <hylivo/common/radix_sort.hpp>
#include <hylivo/vio/sparse_direct.hpp>
#include <hylivo/vio/warp.hpp>

namespace hylivo::vio {

namespace {

std::size_t lidar_size(const lio::LidarFrameContext& lidar) {
  if (lidar.points_world == nullptr) return 0;
  const std::size_t n = lidar.points_world->size();
  if ((lidar.normals_world != nullptr && lidar.normals_world->size() != n) ||
      (lidar.on_plane != nullptr && lidar.on_plane->size() != n)) {
    fail(ErrorCode::kInternal, "vio: LidarFrameContext has {} points but normals/on_plane of another size", n);
  }
  return n;
}

/// Index of the observation whose viewing direction is closest to the current one.
int closest_view(const VisualPoint& p, const Eigen::Vector3d& p_world_cam) {
  const Eigen::Vector3d cur = (p_world_cam - p.position).normalized();
  int best = 0;
  double best_cos = -2.0;
  for (int i = 0; i < static_cast<int>(p.observations.size()); ++i) {
    const double c = cur.dot((p.observations[static_cast<std::size_t>(i)].p_world_cam - p.position).normalized());
    if (c > best_cos) {
      best_cos = c;
      best = i;
    }
  }
  return best;
}

}  // namespace

int SparseDirectUpdater::cell_of(const Eigen::Vector2d& px) const {
  const int cx = std::clamp(static_cast<int>(px.x()) / cell_size_, 0, grid_cols_ - 1);
  const int cy = std::clamp(static_cast<int>(px.y()) / cell_size_, 0, grid_rows_ - 1);
  return cy * grid_cols_ + cx;
}

void SparseDirectUpdater::index_lidar(const lio::LidarFrameContext& lidar, const lio::State& state) {
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  camera_pose(state, R, t);
  std::fill(depth_.begin(), depth_.end(), 0.F);
  lidar_keys_.clear();
  const std::size_t n = lidar_size(lidar);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d& p = (*lidar.points_world)[i];
    lidar_keys_.emplace_back(map_.key_of(p), static_cast<int>(i));
    const Eigen::Vector3d pc = R * p + t;
    Eigen::Vector2d uv;
    if (!camera_.project(pc, uv) || !camera_.in_image(uv, 0.0)) continue;
    float& d = depth_[static_cast<std::size_t>(static_cast<int>(uv.y()) * camera_.width() + static_cast<int>(uv.x()))];
    if (d == 0.F || pc.z() < d) d = static_cast<float>(pc.z());
  }
  radix_sort_by_key(lidar_keys_, lidar_keys_scratch_);  // stable from index order: as std::sort of the pairs
  voxel_keys_.clear();
  for (const auto& kv : lidar_keys_) {
    if (voxel_keys_.empty() || voxel_keys_.back() != kv.first) voxel_keys_.push_back(kv.first);
  }
  voxel_keys_.insert(voxel_keys_.end(), previous_keys_.begin(), previous_keys_.end());
  std::sort(voxel_keys_.begin(), voxel_keys_.end());
  voxel_keys_.erase(std::unique(voxel_keys_.begin(), voxel_keys_.end()), voxel_keys_.end());
}

void SparseDirectUpdater::select_cells(const lio::State& state) {
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  camera_pose(state, R, t);
  std::fill(cell_depth_.begin(), cell_depth_.end(), std::numeric_limits<float>::infinity());
  std::fill(cell_point_.begin(), cell_point_.end(), -1);
  std::fill(cell_occupied_.begin(), cell_occupied_.end(), 0);
  visible_.clear();
  for (const std::uint64_t key : voxel_keys_) {
    const std::vector<int>* indices = map_.voxel(key);
    if (indices == nullptr) continue;
    for (const int idx : *indices) {
      const Eigen::Vector3d pc = R * map_.point(idx).position + t;
      Eigen::Vector2d uv;
      if (!camera_.project(pc, uv) || !camera_.in_image(uv, config_.border_px)) continue;
      visible_.push_back(idx);
      const auto c = static_cast<std::size_t>(cell_of(uv));
      cell_occupied_[c] = 1;
      if (pc.z() < cell_depth_[c]) {
        cell_depth_[c] = static_cast<float>(pc.z());
        cell_point_[c] = idx;
      }
    }
  }
}

bool SparseDirectUpdater::occluded(const Eigen::Vector2d& px, double depth) const {
  constexpr int kHalf = kPatchSize / 2;
  const int u0 = static_cast<int>(px.x()), v0 = static_cast<int>(px.y());
  for (int v = std::max(0, v0 - kHalf); v <= std::min(camera_.height() - 1, v0 + kHalf); ++v) {
    for (int u = std::max(0, u0 - kHalf); u <= std::min(camera_.width() - 1, u0 + kHalf); ++u) {
      const float d = depth_[static_cast<std::size_t>(v * camera_.width() + u)];
      if (d > 0.F && std::abs(d - depth) > config_.occlusion_depth_jump_m) return true;
    }
  }
  return false;
}

bool SparseDirectUpdater::make_target(int index, const lio::State& state, PatchTarget& t) const {
  const VisualPoint& p = map_.point(index);
  if (!p.alive || p.observations.empty()) return false;
  Eigen::Matrix3d R;
  Eigen::Vector3d tc;
  camera_pose(state, R, tc);
  const Eigen::Vector3d pc = R * p.position + tc;
  Eigen::Vector2d uv;
  if (!camera_.project(pc, uv) || !camera_.in_image(uv, config_.border_px)) return false;
  const Eigen::Vector3d p_world_cam = -(R.transpose() * tc);
  const int ref = p.reference >= 0 ? p.reference : closest_view(p, p_world_cam);
  const Observation& obs = p.observations[static_cast<std::size_t>(ref)];
  Eigen::Matrix2d A_cur_ref;
  if (!affine_warp(camera_, obs, p.position, p.normal, R, tc, A_cur_ref)) return false;
  t.valid_levels = warp_patches(obs, A_cur_ref, pyramid_.levels(), t.ref_patch.data());
  if (t.valid_levels == 0) return false;
  t.point = index;
  t.cell = cell_of(uv);
  t.p_world = p.position;
  t.px = uv;
  t.depth = pc.z();
  t.inv_exposure_ref = obs.inv_exposure;
  t.error = patch_error(t, state.inv_exposure);
  return true;
}

double SparseDirectUpdater::error_gate() const { return config_.outlier_threshold * kPatchArea; }

float SparseDirectUpdater::patch_error(const PatchTarget& t, double inv_exposure) const {
  int level = 0;
  while (level < pyramid_.levels() && ((t.valid_levels >> level) & 1U) == 0) ++level;
  const cv::Mat& img = pyramid_.level(level);
  const Eigen::Vector2d c = t.px * std::ldexp(1.0, -level);
  if (!can_sample(img, c.x(), c.y(), kPatchHalf + 0.5)) return std::numeric_limits<float>::infinity();
  const float* ref = t.ref_patch.data() + static_cast<std::ptrdiff_t>(level) * kPatchArea;
  const auto tau = static_cast<float>(inv_exposure);
  const auto tau_ref = static_cast<float>(t.inv_exposure_ref);
  float e = 0.F;
  for (int y = 0; y < kPatchSize; ++y) {
    for (int x = 0; x < kPatchSize; ++x) {
      const float r = tau * interpolate(img, c.x() + patch_offset(x), c.y() + patch_offset(y)) -
                      tau_ref * ref[y * kPatchSize + x];
      e += r * r;
    }
  }
  return e;
}

bool SparseDirectUpdater::log_brightness_ratio(const PatchTarget& t, double& out) const {
  int level = 0;
  while (level < pyramid_.levels() && ((t.valid_levels >> level) & 1U) == 0) ++level;
  if (level == pyramid_.levels()) return false;
  const cv::Mat& img = pyramid_.level(level);
  const Eigen::Vector2d c = t.px * std::ldexp(1.0, -level);
  if (!can_sample(img, c.x(), c.y(), kPatchHalf + 0.5)) return false;
  const float* ref = t.ref_patch.data() + static_cast<std::ptrdiff_t>(level) * kPatchArea;
  double cur_sum = 0.0, ref_sum = 0.0;
  for (int y = 0; y < kPatchSize; ++y) {
    for (int x = 0; x < kPatchSize; ++x) {
      cur_sum += interpolate(img, c.x() + patch_offset(x), c.y() + patch_offset(y));
      ref_sum += ref[y * kPatchSize + x];
    }
  }
  constexpr double kDarkest = 2.0 * kPatchArea;  // a mean below 2 grey levels says nothing
  if (cur_sum < kDarkest || ref_sum < kDarkest || !(t.inv_exposure_ref > 0.0)) return false;
  out = std::log(t.inv_exposure_ref * ref_sum / cur_sum);
  return true;
}

bool SparseDirectUpdater::brightness_spread(std::span<const PatchTarget> targets, double& spread) {
  double log_tau = 0.0, variance = 0.0;
  if (!measure_exposure(targets, log_tau, variance)) return false;
  spread = std::sqrt(variance * static_cast<double>(log_ratios_.size()) / 1.57);
  return true;
}

bool SparseDirectUpdater::measure_exposure(std::span<const PatchTarget> targets, double& log_tau,
                                           double& variance) {
  constexpr std::size_t kMinTargets = 20;
  if (targets.size() < kMinTargets) return false;
  log_ratios_.clear();
  for (const PatchTarget& t : targets) {
    double r = 0.0;
    if (log_brightness_ratio(t, r)) log_ratios_.push_back(r);
  }
  const std::size_t n = log_ratios_.size();
  if (n < kMinTargets) return false;
  const auto mid = log_ratios_.begin() + static_cast<std::ptrdiff_t>(n / 2);
  std::nth_element(log_ratios_.begin(), mid, log_ratios_.end());
  log_tau = *mid;
  for (double& r : log_ratios_) r = std::abs(r - log_tau);
  std::nth_element(log_ratios_.begin(), mid, log_ratios_.end());
  const double spread = 1.4826 * *mid;                         // robust sigma of one patch (MAD)
  variance = 1.57 * spread * spread / static_cast<double>(n);  // of the median (≈ π/2 σ²/n)
  return true;
}

namespace {

constexpr double kExposureFloor = 0.02;  // relative: vignetting, light falling off across the view

void set_exposure(lio::State& state, double log_tau, double median_var) {
  state.inv_exposure = std::exp(log_tau);
  state.P.row(lio::kExp).setZero();
  state.P.col(lio::kExp).setZero();
  state.P(lio::kExp, lio::kExp) =
      state.inv_exposure * state.inv_exposure * (median_var + kExposureFloor * kExposureFloor);
}

}  // namespace

bool SparseDirectUpdater::reset_exposure_on_jump(std::span<const PatchTarget> targets, double sigmas,
                                                 lio::State& state) {
  if (!(sigmas > 0.0) || !(state.inv_exposure > 0.0)) return false;
  double median = 0.0, median_var = 0.0;
  if (!measure_exposure(targets, median, median_var)) return false;
  const double predicted_var = state.P(lio::kExp, lio::kExp) / (state.inv_exposure * state.inv_exposure);
  const double var = predicted_var + median_var + kExposureFloor * kExposureFloor;
  const double d = median - std::log(state.inv_exposure);
  if (d * d <= sigmas * sigmas * var) return false;
  set_exposure(state, median, median_var);
  return true;
}

bool SparseDirectUpdater::follow_exposure_step(std::span<const PatchTarget> targets, lio::State& state) {
  constexpr std::size_t kMinCommon = 20;
  constexpr float kDarkest = 2.F;  // a mean below 2 grey levels says nothing
  log_ratios_.clear();
  const cv::Mat& img = pyramid_.level(0);
  for (const PatchTarget& t : targets) {
    if (!can_sample(img, t.px.x(), t.px.y(), kPatchHalf + 0.5)) continue;
    float sum = 0.F;
    for (int y = 0; y < kPatchSize; ++y) {
      for (int x = 0; x < kPatchSize; ++x) {
        sum += interpolate(img, t.px.x() + patch_offset(x), t.px.y() + patch_offset(y));
      }
    }
    const float mean = sum / static_cast<float>(kPatchArea);
    VisualPoint& p = map_.point(t.point);
    if (p.mean_frame == frame_ - 1 && p.last_mean > kDarkest && mean > kDarkest) {
      log_ratios_.push_back(std::log(static_cast<double>(p.last_mean) / mean));
    }
    p.last_mean = mean;
    p.mean_frame = frame_;
  }
  const std::size_t n = log_ratios_.size();
  if (!(config_.exposure_step > 1.0) || n < kMinCommon || !(state.inv_exposure > 0.0)) return false;
  const auto mid = log_ratios_.begin() + static_cast<std::ptrdiff_t>(n / 2);
  std::nth_element(log_ratios_.begin(), mid, log_ratios_.end());
  const double step = *mid;
  for (double& r : log_ratios_) r = std::abs(r - step);
  std::nth_element(log_ratios_.begin(), mid, log_ratios_.end());
  const double spread = 1.4826 * *mid;                                      // of one point (MAD)
  const double variance = 1.57 * spread * spread / static_cast<double>(n);  // of the median
  if (std::abs(step) < std::log(config_.exposure_step) || step * step < 16.0 * variance) return false;
  const double f = std::exp(step);
  state.inv_exposure *= f;
  state.P.row(lio::kExp) *= f;
  state.P.col(lio::kExp) *= f;
  state.P(lio::kExp, lio::kExp) += state.inv_exposure * state.inv_exposure * variance;
  return true;
}

std::span<const PatchTarget> SparseDirectUpdater::retrieve(const lio::LidarFrameContext& lidar,
                                                          lio::State& state) {
  rejected_ = 0;
  targets_.clear();
  index_lidar(lidar, state);
  select_cells(state);
  for (std::size_t c = 0; c < cell_point_.size(); ++c) {
    const int idx = cell_point_[c];
    if (idx < 0) continue;
    PatchTarget& t = targets_.emplace_back();
    if (!make_target(idx, state, t) || occluded(t.px, t.depth)) targets_.pop_back();
  }
  if (config_.exposure_estimation) {
    follow_exposure_step(targets_, state);
    reset_exposure_on_jump(targets_, config_.exposure_reset_sigma, state);
  }
  const double max_error = error_gate();
  const auto passing = [&](double tau) {
    std::size_t n = 0;
    for (PatchTarget& t : targets_) {
      t.error = patch_error(t, tau);
      n += t.error <= max_error ? 1U : 0U;
    }
    return n;
  };
  const std::size_t pass = passing(state.inv_exposure);
  if (config_.exposure_estimation && config_.exposure_reset_on_gate && 2 * pass < targets_.size()) {
    // Most patches fail at the predicted τ: a brightness step the random walk cannot follow?
    double log_tau = 0.0, median_var = 0.0;
    if (measure_exposure(targets_, log_tau, median_var)) {
      if (passing(std::exp(log_tau)) > pass) {
        set_exposure(state, log_tau, median_var);
      } else {
        (void)passing(state.inv_exposure);  // the errors at the τ kept
      }
    }
  }
  std::size_t kept = 0;
  for (PatchTarget& t : targets_) {
    if (t.error <= max_error) {
      targets_[kept++] = t;
    } else {
      ++rejected_;
    }
  }
  targets_.resize(kept);
  previous_keys_.clear();
  for (const PatchTarget& t : targets_) previous_keys_.push_back(map_.point(t.point).voxel);
  std::sort(previous_keys_.begin(), previous_keys_.end());
  previous_keys_.erase(std::unique(previous_keys_.begin(), previous_keys_.end()), previous_keys_.end());
  return targets_;
}

}  // namespace hylivo::vio
