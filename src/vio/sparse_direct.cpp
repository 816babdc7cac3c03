// SparseDirectUpdater: construction, the per-frame sequence and the
// photometric EKF update (computeJacobianAndUpdateEKF).
#include <hylivo/vio/sparse_direct.hpp>

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <opencv2/imgproc.hpp>

#include <hylivo/common/error.hpp>
#include <hylivo/common/timer.hpp>
#include <hylivo/lio/iterated_update.hpp>

namespace hylivo::vio {

namespace {
/// vio.illumination_window_px is given for a 640-pixel-wide image and scales with the width (the same
/// field of view at another resolution), kept odd and at least 3 pixels; 0 stays off.
int scaled_window(int window_px, int width) {
  if (window_px <= 0) return 0;
  const int w = static_cast<int>(std::lround(window_px * width / 640.0)) | 1;
  return std::max(w, 3);
}

CameraExtrinsics camera_from_imu(const SensorConfig& s) {
  const Eigen::Matrix4d T_cam_imu = s.camera.T_cam_lidar * s.lidar.T_imu_lidar.inverse();
  CameraExtrinsics e;
  e.R_cam_imu = T_cam_imu.topLeftCorner<3, 3>();
  e.t_cam_imu = T_cam_imu.topRightCorner<3, 1>();
  return e;
}

void check_config(const VioConfig& c) {
  if (c.patch_size != kPatchSize) {
    fail(ErrorCode::kConfig, "vio.patch_size: only {} is supported (got {})", kPatchSize, c.patch_size);
  }
  if (c.pyramid_levels < 1 || c.pyramid_levels > kMaxLevels) {
    fail(ErrorCode::kConfig, "vio.pyramid_levels must be in [1, {}] (got {})", kMaxLevels, c.pyramid_levels);
  }
  if (c.grid_divisor < 1) fail(ErrorCode::kConfig, "vio.grid_divisor must be positive (got {})", c.grid_divisor);
  if (c.max_iterations < 1) fail(ErrorCode::kConfig, "vio.max_iterations must be positive");
  if (!(c.img_point_cov > 0.0)) fail(ErrorCode::kConfig, "vio.img_point_cov must be positive");
  if (!(c.patch_variance_scale > 0.0)) fail(ErrorCode::kConfig, "vio.patch_variance_scale must be positive");
  if (c.illumination_window_px < 0 || c.illumination_window_px == 1 || c.illumination_window_px == 2) {
    fail(ErrorCode::kConfig, "vio.illumination_window_px must be 0 (off) or at least 3 pixels (got {})",
         c.illumination_window_px);
  }
  if (c.evict_every_frames < 1) fail(ErrorCode::kConfig, "vio.evict_every_frames must be positive");
  (void)patch_brightness(c.patch_brightness);
}

}  // namespace

PatchBrightness patch_brightness(const std::string& name) {
  if (name == "global") return PatchBrightness::kGlobal;
  if (name == "gain") return PatchBrightness::kGain;
  if (name == "affine") return PatchBrightness::kAffine;
  if (name == "ramp") return PatchBrightness::kRamp;
  fail(ErrorCode::kConfig, "vio.patch_brightness must be global, gain, affine or ramp (got '{}')", name);
}

SparseDirectUpdater::SparseDirectUpdater(const SensorConfig& sensors, const VioConfig& config)
    : config_((check_config(config), config)),
      camera_(sensors.camera),
      extrinsics_(camera_from_imu(sensors)),
      map_(config.visual_voxel_size_m, config.max_observations, config.max_map_points) {
  cell_size_ = std::max(1, camera_.height() / config_.grid_divisor);
  grid_cols_ = (camera_.width() + cell_size_ - 1) / cell_size_;
  grid_rows_ = (camera_.height() + cell_size_ - 1) / cell_size_;
  const auto cells = static_cast<std::size_t>(grid_cols_ * grid_rows_);
  cell_depth_.resize(cells);
  cell_point_.resize(cells);
  cell_occupied_.resize(cells);
  cell_score_.resize(cells);
  cell_lidar_.resize(cells);
  depth_.resize(static_cast<std::size_t>(camera_.width() * camera_.height()));
  targets_.reserve(cells);
  log_ratios_.reserve(cells);  // one per target at most (follow_exposure_step, measure_exposure)
  refresh_.reserve(cells);
  scratch_.resize(static_cast<std::size_t>(config_.max_observations * kPatchArea));
  lidar_keys_.reserve(1 << 14);
  lidar_keys_scratch_.reserve(1 << 14);
  voxel_keys_.reserve(1 << 14);
  visible_.reserve(static_cast<std::size_t>(std::max(config_.max_map_points, 0)));  // every map point at most
  previous_keys_.reserve(cells);
  brightness_ = patch_brightness(config_.patch_brightness);
  raw_width_ = sensors.camera.width;
  raw_height_ = sensors.camera.height;
  vignetting_ = Vignetting(sensors.camera.vignetting, camera_.width(), camera_.height(), camera_.cx(), camera_.cy());
  normalise_.window = scaled_window(config_.illumination_window_px, camera_.width());
}

void SparseDirectUpdater::update(const ImageFrame& image, const lio::LidarFrameContext& lidar, lio::State& state,
                                 FrameStats& stats) {
  Stopwatch total;
  Stopwatch lap;
  begin_frame(image);
  const std::span<const PatchTarget> targets = retrieve(lidar, state);
  stats.set(Column::kRetrieveMs, lap.lap_ms());
  const lio::State lidar_state = state;
  const SparseDirectResult result = update_on(targets, state);
  stats.set(Column::kJacobianUpdateMs, lap.lap_ms());
  generate(lidar, lidar_state, state);
  stats.set(Column::kGenerateMs, lap.lap_ms());
  update_map_points(targets, state);
  maintain_map(state);
  stats.set(Column::kUpdateMapPointsMs, lap.lap_ms());
  update_reference_patches(lidar);
  stats.set(Column::kUpdateRefPatchMs, lap.lap_ms());
  stats.set(Column::kSparseMapSize, static_cast<double>(targets.size()));
  stats.set(Column::kVisualMapPoints, static_cast<double>(map_.size()));
  stats.set(Column::kVioPatchesUsed, result.patches_used);
  stats.set(Column::kVioPatchesRejected, rejected_);
  stats.set(Column::kVioIterations, result.iterations);
  stats.set(Column::kVioStepRejected, result.rejected_steps);
  if (!targets.empty()) stats.set(Column::kPatchAgeS, median_age_s(targets));
  stats.set(Column::kExposureInv, state.inv_exposure);
  stats.set(Column::kVioResidual, result.residual_dn);
  stats.set(Column::kVioBrightnessSpread, result.brightness_spread);
  stats.set(Column::kVioTotalMs, total.elapsed_ms());
}

double SparseDirectUpdater::median_age_s(std::span<const PatchTarget> targets) {
  ages_.clear();
  for (const PatchTarget& t : targets) {
    if (t.point < 0) continue;
    ages_.push_back(to_seconds(stamp_ - map_.point(t.point).oldest_stamp(stamp_)));
  }
  if (ages_.empty()) return 0.0;
  const auto middle = ages_.begin() + static_cast<std::ptrdiff_t>(ages_.size() / 2);
  std::nth_element(ages_.begin(), middle, ages_.end());
  return *middle;
}

void SparseDirectUpdater::begin_frame(const ImageFrame& image) {
  const cv::Mat& in = image.image;
  if (in.empty()) fail(ErrorCode::kBadData, "vio: empty image at t={} ns", image.stamp);
  if (in.depth() != CV_8U || (in.channels() != 1 && in.channels() != 3)) {
    fail(ErrorCode::kUnsupported, "vio: image at t={} ns must be 8-bit mono or BGR", image.stamp);
  }
  const cv::Mat* gray = &in;
  if (in.channels() == 3) {
    cv::cvtColor(in, gray_, cv::COLOR_BGR2GRAY);
    gray = &gray_;
  }
  if (gray->cols != camera_.width() || gray->rows != camera_.height()) {
    if (gray->cols != raw_width_ || gray->rows != raw_height_) {
      fail(ErrorCode::kBadData, "vio: image is {}x{} but sensors.camera says {}x{}; fix width/height",
           gray->cols, gray->rows, raw_width_, raw_height_);
    }
    cv::resize(*gray, scaled_, cv::Size(camera_.width(), camera_.height()), 0.0, 0.0, cv::INTER_AREA);
    gray = &scaled_;
  }
  pyramid_.build(*gray, config_.pyramid_levels, &vignetting_, normalise_);
  stamp_ = image.stamp;
  ++frame_;
}

void SparseDirectUpdater::camera_pose(const lio::State& state, Eigen::Matrix3d& R_cam_world,
                                      Eigen::Vector3d& t_cam_world) const {
  R_cam_world = extrinsics_.R_cam_imu * state.R_world_imu.transpose();
  t_cam_world = extrinsics_.t_cam_imu - R_cam_world * state.p_world_imu;
}

bool SparseDirectUpdater::project(const Eigen::Vector3d& p_world, const lio::State& state,
                                  Eigen::Vector2d& uv) const {
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  camera_pose(state, R, t);
  return camera_.project(R * p_world + t, uv);
}

namespace {

/// What the measurement model needs (kept behind one pointer so that the
/// std::function holding the lambda does not allocate).
struct LevelModel {
  const Camera* camera;
  const ImagePyramid* pyramid;
  const CameraExtrinsics* extrinsics;
  std::span<const PatchTarget> targets;
  PhotometricOptions options;
  int level = 0;
  int used = 0;
  double pixels = 0.0;  ///< pixels of the last evaluation
  lio::StateVector prior_shift = lio::StateVector::Zero();  ///< P⁻¹ (x_level_start ⊟ x_prior)
};

}  // namespace

SparseDirectResult SparseDirectUpdater::update_on(std::span<const PatchTarget> targets, lio::State& state) {
  SparseDirectResult result;
  if (targets.empty()) return result;
  (void)brightness_spread(targets, result.brightness_spread);  // 0 with fewer than 20 targets
  const double variance = config_.img_point_cov * config_.patch_variance_scale;
  LevelModel ctx{&camera_, &pyramid_, &extrinsics_, targets,
                 PhotometricOptions{variance, config_.exposure_estimation, brightness_}};
  LevelModel* model_ctx = &ctx;
  const lio::MeasurementModel model = [model_ctx](const lio::State& x, lio::NormalEquations& eq) {
    model_ctx->used = accumulate_level(*model_ctx->camera, *model_ctx->pyramid, *model_ctx->extrinsics,
                                       model_ctx->targets, model_ctx->level, x, model_ctx->options, eq);
    model_ctx->pixels = eq.count;
    eq.HtRinvz -= model_ctx->prior_shift;
    return model_ctx->used > 0;
  };
  lio::IteratedUpdateOptions options;
  options.max_iterations = config_.max_iterations;
  options.reject_increasing_cost = true;
  // Coarse to fine, ≤ max_iterations per level, as FAST-LIVO2: every level
  // keeps the prior of the LiDAR posterior. lio::iterated_update anchors its
  // prior term at the state it starts from (x_k, the previous level's result),
  // so the model adds the correction −P⁻¹(x_k ⊟ x_prior) to HᵀR⁻¹z, which
  // turns P⁻¹(x ⊟ x_k) into P⁻¹(x ⊟ x_prior). The covariance is the finest level's.
  const lio::State prior = state;
  const lio::StateMatrix P_prior = state.P;
  const lio::StateMatrix P_prior_inv = P_prior.ldlt().solve(lio::StateMatrix::Identity());
  lio::StateMatrix P_post = P_prior;
  for (int level = pyramid_.levels() - 1; level >= 0; --level) {
    ctx.level = level;
    ctx.prior_shift = P_prior_inv * lio::boxminus(state, prior);
    state.P = P_prior;
    const lio::IteratedUpdateResult r = lio::iterated_update(state, model, options);
    result.iterations += r.iterations;
    result.rejected_steps += r.rejected_steps;
    if (r.updated) {
      result.updated = true;
      P_post = state.P;
      result.patches_used = ctx.used;
      if (level == 0 && ctx.pixels > 0.0) {
        result.residual_dn = std::sqrt(r.final_cost * variance / ctx.pixels);
      }
    }
  }
  state.P = P_post;
  return result;
}

}  // namespace hylivo::vio
