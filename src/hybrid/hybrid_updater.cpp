// HybridUpdater: the per-frame sequence, feature extraction and matching,
// geometric validation, patch selection and the do-no-harm guard.
#include <hylivo/hybrid/hybrid_updater.hpp>
#include <hylivo/hybrid/track_refinement.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>

#include <hylivo/common/error.hpp>
#include <hylivo/common/so3.hpp>
#include <hylivo/common/timer.hpp>
#include <hylivo/features/pairs.hpp>
#include <hylivo/features/registry.hpp>
#include <hylivo/glue/register.hpp>
#include <hylivo/lio/iterated_update.hpp>

namespace hylivo::hybrid {

namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

void check_config(const HybridConfig& c) {
  if (!(c.ransac_reprojection_px > 0.0)) {
    fail(ErrorCode::kConfig, "hybrid.ransac_reprojection_px must be positive (got {})", c.ransac_reprojection_px);
  }
  if (c.ransac_iterations < 1) fail(ErrorCode::kConfig, "hybrid.ransac_iterations must be >= 1");
  if (!(c.ransac_confidence > 0.0 && c.ransac_confidence < 1.0)) {
    fail(ErrorCode::kConfig, "hybrid.ransac_confidence must be in (0, 1) (got {})", c.ransac_confidence);
  }
  if (c.lidar_window_px < 1 || c.lidar_window_px % 2 == 0) {
    fail(ErrorCode::kConfig, "hybrid.lidar_window_px must be a positive odd number (got {}; the paper uses 3)",
         c.lidar_window_px);
  }
  if (!(c.reprojection_gate_fraction >= 0.0 && c.reprojection_gate_fraction <= 1.0)) {
    fail(ErrorCode::kConfig, "hybrid.reprojection_gate_fraction must be in [0, 1] (got {}; 0: every frame)",
         c.reprojection_gate_fraction);
  }
  if (!(c.refine_min_gradient_dn >= 0.0)) {
    fail(ErrorCode::kConfig, "hybrid.refine_min_gradient_dn must be >= 0 (got {})", c.refine_min_gradient_dn);
  }
  if (!(c.reprojection_spread_time_s > 0.0)) {
    fail(ErrorCode::kConfig, "hybrid.reprojection_spread_time_s must be > 0 (got {})", c.reprojection_spread_time_s);
  }
  if (!(c.reprojection_gate_spread >= 0.0)) {
    fail(ErrorCode::kConfig, "hybrid.reprojection_gate_spread must be >= 0 (got {}; 0: never by the spread)",
         c.reprojection_gate_spread);
  }
  if (!(c.reprojection_sigma_px >= 0.0)) {
    fail(ErrorCode::kConfig, "hybrid.reprojection_sigma_px must be >= 0 (got {}; 0 turns it off)", c.reprojection_sigma_px);
  }
  if (c.min_inliers < 3) fail(ErrorCode::kConfig, "hybrid.min_inliers must be >= 3 (got {})", c.min_inliers);
  if (c.max_map_points < 0) fail(ErrorCode::kConfig, "hybrid.max_map_points must be >= 0");
  if (c.cell_choice != "confidence" && c.cell_choice != "oldest") {
    fail(ErrorCode::kConfig, "hybrid.cell_choice must be confidence or oldest (got '{}')", c.cell_choice);
  }
  if (c.patch_set != "union" && c.patch_set != "inliers") {
    fail(ErrorCode::kConfig, "hybrid.patch_set must be union or inliers (got '{}')", c.patch_set);
  }
  if (c.union_cell != "sd" && c.union_cell != "inlier" && c.union_cell != "both") {
    fail(ErrorCode::kConfig, "hybrid.union_cell must be sd, inlier or both (got '{}')", c.union_cell);
  }
  if (c.inlier_weight < 1 || c.inlier_weight > 8) {
    fail(ErrorCode::kConfig, "hybrid.inlier_weight must be in [1, 8] (got {})", c.inlier_weight);
  }
  if (!(c.lidar_memory_s >= 0.0 && c.lidar_memory_s <= 10.0)) {
    fail(ErrorCode::kConfig, "hybrid.lidar_memory_s must be in [0, 10] s (got {})", c.lidar_memory_s);
  }
}

std::unique_ptr<FeatureFrontend> checked(std::unique_ptr<FeatureFrontend> frontend) {
  if (!frontend) fail(ErrorCode::kConfig, "hybrid: no feature front-end given");
  return frontend;
}

PoseRansacOptions ransac_options(const HybridConfig& c, const vio::Camera& camera) {
  PoseRansacOptions o;
  o.fx = camera.fx();
  o.fy = camera.fy();
  o.threshold_px = c.ransac_reprojection_px;
  o.max_iterations = c.ransac_iterations;
  o.confidence = c.ransac_confidence;
  o.seed = c.ransac_seed;
  o.max_correction_m = c.max_correction_m;
  o.max_correction_rad = c.max_correction_deg * kDegToRad;
  return o;
}

}  // namespace

HybridUpdater::HybridUpdater(const SensorConfig& sensors, const vio::VioConfig& vio, const HybridConfig& config,
                             std::unique_ptr<FeatureFrontend> frontend)
    : config_((check_config(config), config)),
      sd_(sensors, vio),
      frontend_(checked(std::move(frontend))),
      prefetcher_(*frontend_) {
  if (config_.patch_set == "union" && config_.separate_maps) {
    feature_map_ = std::make_unique<vio::SparseDirectUpdater>(sensors, vio);
  }
  ransac_.set_options(ransac_options(config_, sd_.camera()));
  grid_cell_px_ = std::max(1, sd_.camera().height() / std::max(1, vio.grid_divisor));
  grid_cols_ = (sd_.camera().width() + grid_cell_px_ - 1) / grid_cell_px_;
  const int grid_rows = (sd_.camera().height() + grid_cell_px_ - 1) / grid_cell_px_;
  cell_taken_.assign(static_cast<std::size_t>(grid_cols_ * grid_rows), 0);
  cell_target_.assign(cell_taken_.size(), -1);
  targets_.reserve(2 * cell_taken_.size());
  target_validated_.reserve(2 * cell_taken_.size());
  weighted_.reserve(2 * cell_taken_.size() * static_cast<std::size_t>(config_.inlier_weight));
  sd_used_.reserve(cell_taken_.size());
  feature_used_.reserve(cell_taken_.size());
}

CameraPose HybridUpdater::camera_pose(const lio::State& state) const {
  const vio::CameraExtrinsics& e = sd_.extrinsics();
  CameraPose pose;
  pose.R_cam_world = e.R_cam_imu * state.R_world_imu.transpose();
  pose.t_cam_world = e.t_cam_imu - pose.R_cam_world * state.p_world_imu;
  return pose;
}

bool HybridUpdater::prefetch(const ImageFrame& image) { return prefetcher_.push(image.stamp, image.image); }

void HybridUpdater::extract_current(const ImageFrame& image, FrameStats& stats) {
  Stopwatch wait;
  extraction_ms_ = prefetcher_.take(image.stamp, image.image, current_.features);
  extraction_wait_ms_ = wait.elapsed_ms();
  const cv::Size camera_size(sd_.camera().width(), sd_.camera().height());
  rescale_keypoints(current_.features, current_.features.image_size, camera_size);
  current_.stamp = image.stamp;
  current_.valid = true;
  current_.reset_associations();
  current_anchor_.assign(current_.features.keypoints.size(), Eigen::Vector3d::Zero());
  stats.set(Column::kFeatureExtractionMs, extraction_ms_);
  // How long the step waited for its features: ≈ 0 when the extraction ahead kept up, the whole extraction
  // when it ran here (not queued), in between when the extraction thread is the bottleneck.
  stats.set(Column::kFeatureWaitMs, extraction_wait_ms_);
  stats.set(Column::kFeatureNum, static_cast<double>(current_.features.keypoints.size()));
}

bool HybridUpdater::anchor_valid(MapPointId id, const Eigen::Vector3d& anchor) const {
  if (id < 0 || id >= fmap().map().capacity_used()) return false;
  const vio::VisualPoint& p = fmap().map().point(static_cast<int>(id));
  return p.alive && p.position == anchor;
}

void HybridUpdater::match_previous(FrameStats& stats) {
  matches_.clear();
  correspondences_.clear();
  double ms = 0.0;
  if (previous_.valid) {
    // Map point slots are reused after eviction: drop associations whose point changed.
    tracked_rows_.clear();
    for (std::size_t k = 0; k < previous_.map_point.size(); ++k) {
      if (previous_.map_point[k] != kNoMapPoint && !anchor_valid(previous_.map_point[k], previous_anchor_[k])) {
        previous_.map_point[k] = kNoMapPoint;
      }
      if (previous_.map_point[k] != kNoMapPoint) tracked_rows_.push_back(static_cast<int>(k));
    }
    // Only a match of a keypoint with a map point becomes a correspondence.
    ms = frontend_->match_rows(previous_.features, tracked_rows_, current_.features, matches_);
    correspondences_from_matches(matches_, previous_, static_cast<int>(current_.features.keypoints.size()),
                                 correspondences_);
  }
  Stopwatch refine;
  refine_correspondences();
  ms += refine.elapsed_ms();  // sub-pixel refinement of the matches belongs to matching
  stats.set(Column::kMatchingMs, ms);
  stats.set(Column::kInitialMatches, static_cast<double>(correspondences_.size()));
  info_.correspondences = static_cast<int>(correspondences_.size());
}

void HybridUpdater::refine_correspondences() {
  corr_refined_.assign(correspondences_.size(), 0);
  info_.refined = 0;
  // Refined with refine_tracks, and while the brightness spread holds the reprojection update on (decided in
  // the previous frame; it changes slowly): under uneven light the detections' lag is what the update would
  // integrate, and a patch's gain and offset are what the refinement models.
  refining_ = config_.refine_tracks || spread_on_;
  if (!refining_ || previous_image_.empty()) return;
  const cv::Mat& image = sd_.pyramid().level(0);
  if (image.size != previous_image_.size) return;
  TrackRefinementOptions options;
  options.min_gradient_dn = config_.refine_min_gradient_dn;
  for (std::size_t i = 0; i < correspondences_.size(); ++i) {
    const Correspondence& c = correspondences_[i];
    const features::Keypoint& from = previous_.features.keypoints[static_cast<std::size_t>(c.previous)];
    features::Keypoint& to = current_.features.keypoints[static_cast<std::size_t>(c.keypoint)];
    Eigen::Vector2d p(to.x, to.y);
    if (!refine_track(previous_image_, image, Eigen::Vector2d(from.x, from.y), p, options)) continue;
    to.x = static_cast<float>(p.x());
    to.y = static_cast<float>(p.y());
    corr_refined_[i] = 1;
    ++info_.refined;
  }
}

void HybridUpdater::validate(const lio::State& state, FrameStats& stats) {
  Stopwatch watch;
  corr_points_.clear();
  corr_normalized_.clear();
  for (const Correspondence& c : correspondences_) {
    const features::Keypoint& k = current_.features.keypoints[static_cast<std::size_t>(c.keypoint)];
    const Eigen::Vector3d b = sd_.camera().unproject(Eigen::Vector2d(k.x, k.y));
    // A bearing at or behind 90 deg cannot be an inlier: put it far away.
    const Eigen::Vector2d n = b.z() > 1e-3 ? Eigen::Vector2d(b.x() / b.z(), b.y() / b.z()) : Eigen::Vector2d(1e6, 1e6);
    corr_points_.push_back(fmap().map().point(static_cast<int>(c.map_point)).position);
    corr_normalized_.push_back(n);
  }
  const PoseRansacResult r = ransac_.run(camera_pose(state), corr_points_, corr_normalized_, corr_inlier_);
  info_.inliers = r.inliers;
  stats.set(Column::kGeometricValidationMs, watch.elapsed_ms());
  stats.set(Column::kInlierMatches, static_cast<double>(r.inliers));
}

void HybridUpdater::select_targets(std::span<const vio::PatchTarget> in_view, const lio::State& state) {
  targets_.clear();
  std::fill(cell_taken_.begin(), cell_taken_.end(), 0);
  // The most confident inliers first (hybrid.cell_choice=oldest: the oldest map points first); at most one
  // patch per grid cell; with hybrid.fill_from_map, cells left empty take the sparse-direct candidate there.
  order_.clear();
  for (int i = 0; i < static_cast<int>(correspondences_.size()); ++i) {
    if (corr_inlier_[static_cast<std::size_t>(i)] != 0) order_.push_back(i);
  }
  if (config_.cell_choice == "oldest") {
    const TimeNs now = sd_.stamp();
    order_key_.resize(correspondences_.size());
    for (const int i : order_) {
      const auto point = static_cast<int>(correspondences_[static_cast<std::size_t>(i)].map_point);
      order_key_[static_cast<std::size_t>(i)] = sd_.map().point(point).oldest_stamp(now);
    }
    std::sort(order_.begin(), order_.end(), [&](int a, int b) {
      const TimeNs ta = order_key_[static_cast<std::size_t>(a)];
      const TimeNs tb = order_key_[static_cast<std::size_t>(b)];
      return ta != tb ? ta < tb : a < b;
    });
  } else {
    std::sort(order_.begin(), order_.end(), [&](int a, int b) {
      const float ca = correspondences_[static_cast<std::size_t>(a)].confidence;
      const float cb = correspondences_[static_cast<std::size_t>(b)].confidence;
      return ca != cb ? ca > cb : a < b;
    });
  }
  for (const int i : order_) {
    vio::PatchTarget& t = targets_.emplace_back();
    const auto point = static_cast<int>(correspondences_[static_cast<std::size_t>(i)].map_point);
    if (!sd_.make_target(point, state, t) || t.cell < 0 || cell_taken_[static_cast<std::size_t>(t.cell)] != 0) {
      targets_.pop_back();
      continue;
    }
    if (config_.patch_error_gate && !(t.error <= sd_.error_gate())) {
      targets_.pop_back();
      ++info_.gate_rejected;
      continue;
    }
    cell_taken_[static_cast<std::size_t>(t.cell)] = 1;
  }
  if (config_.fill_from_map && !targets_.empty()) {
    for (const vio::PatchTarget& t : in_view) {
      if (t.cell < 0 || cell_taken_[static_cast<std::size_t>(t.cell)] != 0) continue;
      cell_taken_[static_cast<std::size_t>(t.cell)] = 1;
      targets_.push_back(t);
    }
  }
  info_.patches = static_cast<int>(targets_.size());
}

bool HybridUpdater::enough_inliers() const {
  const int needed = std::max(config_.min_inliers,
                              static_cast<int>(std::ceil(config_.min_inlier_ratio * info_.correspondences)));
  return info_.correspondences > 0 && info_.inliers >= needed;
}

void HybridUpdater::select_union(std::span<const vio::PatchTarget> in_view, const lio::State& state) {
  targets_.clear();
  target_validated_.clear();
  std::fill(cell_taken_.begin(), cell_taken_.end(), 0);
  std::fill(cell_target_.begin(), cell_target_.end(), -1);
  // The verdict of validation on each tracked map point; only a validation that succeeded says anything.
  const bool trusted = enough_inliers();
  const bool shared = !feature_map_;  // the tracks' map points are sparse-direct's (one map)
  const auto capacity = static_cast<std::size_t>(sd_.map().capacity_used());
  if (point_verdict_.size() < capacity) point_verdict_.resize(capacity, 0);
  if (trusted && shared) {
    for (std::size_t i = 0; i < correspondences_.size(); ++i) {
      const auto point = static_cast<std::size_t>(correspondences_[i].map_point);
      if (point < point_verdict_.size()) point_verdict_[point] = corr_inlier_[i] != 0 ? 1 : -1;
    }
  }
  auto verdict = [&](int point) {
    return point >= 0 && static_cast<std::size_t>(point) < point_verdict_.size()
               ? point_verdict_[static_cast<std::size_t>(point)]
               : static_cast<signed char>(0);
  };
  // Sparse-direct's candidates (one per cell, already through the patch gate), less the contradicted ones.
  for (const vio::PatchTarget& t : in_view) {
    const signed char v = verdict(t.point);
    if (v < 0 && config_.reject_outlier_tracks) {
      ++info_.contradicted;
      continue;
    }
    if (t.cell >= 0) {
      cell_taken_[static_cast<std::size_t>(t.cell)] = 1;
      cell_target_[static_cast<std::size_t>(t.cell)] = static_cast<int>(targets_.size());
    }
    targets_.push_back(t);
    target_validated_.push_back(v > 0 ? 1 : 0);
  }
  info_.sd_candidates = static_cast<int>(targets_.size());
  if (trusted) {
    // The inliers' patches, most confident first, under the same patch gate.
    order_.clear();
    for (int i = 0; i < static_cast<int>(correspondences_.size()); ++i) {
      if (corr_inlier_[static_cast<std::size_t>(i)] != 0) order_.push_back(i);
    }
    std::sort(order_.begin(), order_.end(), [&](int a, int b) {
      const float ca = correspondences_[static_cast<std::size_t>(a)].confidence;
      const float cb = correspondences_[static_cast<std::size_t>(b)].confidence;
      return ca != cb ? ca > cb : a < b;
    });
    vio::PatchTarget t;
    for (const int i : order_) {
      const auto point = static_cast<int>(correspondences_[static_cast<std::size_t>(i)].map_point);
      if (!fmap().make_target(point, state, t) || t.cell < 0) continue;
      const auto cell = static_cast<std::size_t>(t.cell);
      const int held = cell_target_[cell];
      if (shared && held >= 0 && targets_[static_cast<std::size_t>(held)].point == point) continue;  // sd's too
      if (cell_taken_[cell] == 2) continue;  // an inlier has the cell
      if (cell_taken_[cell] == 1 && config_.union_cell == "sd") continue;
      if (config_.patch_error_gate && !(t.error <= sd_.error_gate())) {
        ++info_.gate_rejected;
        continue;
      }
      if (cell_taken_[cell] == 1 && config_.union_cell == "inlier") {
        targets_[static_cast<std::size_t>(held)] = t;
        target_validated_[static_cast<std::size_t>(held)] = 2;
        --info_.sd_candidates;
      } else {
        cell_target_[cell] = static_cast<int>(targets_.size());
        targets_.push_back(t);
        target_validated_.push_back(2);  // 2: an inlier's patch (of the feature map when separate)
      }
      cell_taken_[cell] = 2;
    }
    if (shared) {
      for (std::size_t i = 0; i < correspondences_.size(); ++i) {
        const auto point = static_cast<std::size_t>(correspondences_[i].map_point);
        if (point < point_verdict_.size()) point_verdict_[point] = 0;
      }
    }
  }
  sd_used_.clear();
  feature_used_.clear();
  for (std::size_t i = 0; i < targets_.size(); ++i) {
    (shared || target_validated_[i] != 2 ? sd_used_ : feature_used_).push_back(targets_[i]);
  }
  weighted_.assign(targets_.begin(), targets_.end());
  for (std::size_t i = 0; i < targets_.size(); ++i) {
    if (target_validated_[i] == 0) continue;
    ++info_.validated;
    for (int k = 1; k < config_.inlier_weight; ++k) weighted_.push_back(targets_[i]);
  }
  info_.patches = static_cast<int>(targets_.size());
}

void HybridUpdater::union_update(lio::State& state) {
  const bool trusted = enough_inliers();
  if (targets_.empty()) {
    info_.outcome = info_.correspondences == 0 ? UpdateOutcome::kNoCorrespondences : UpdateOutcome::kNoPatches;
    return;
  }
  const lio::State prior = state;
  const bool wanted = reprojection_wanted(sd_used_);  // every frame: it follows the brightness spread
  const bool geometric = trusted && wanted;
  if (geometric) geometric_update(state);
  const vio::SparseDirectResult r = sd_.update_on(weighted_, state);
  sd_result_ = r;
  if (!r.updated && !geometric) {
    info_.outcome = UpdateOutcome::kNoPatches;
    return;
  }
  // Applied with a validation that succeeded; otherwise sparse-direct's candidates alone (outcome 1).
  info_.outcome = trusted ? UpdateOutcome::kApplied : UpdateOutcome::kFallbackSd;
  if (config_.union_guard && reject_update(prior, state, trusted)) state = prior;
}

bool HybridUpdater::reprojection_wanted(std::span<const vio::PatchTarget> sd_targets) {
  if (!(config_.reprojection_sigma_px > 0.0)) return false;
  const int rejected = sd_.rejected_last_retrieve();
  const int candidates = rejected + sd_in_view_;
  const double fraction = candidates > 0 ? static_cast<double>(rejected) / candidates : 1.0;
  info_.reprojection = fraction >= config_.reprojection_gate_fraction;
  if (config_.reprojection_gate_spread > 0.0) {
    // The spread smoothed over reprojection_spread_time_s, with hysteresis (on at the threshold, off below
    // 0.75 of it): a held state rather than one that flips with each frame's spread (raw cave: 15 switches
    // in 60 s on seed 1, against 182 for the fraction gate).
    double spread = 0.0;
    if (sd_.brightness_spread(sd_targets, spread)) {
      const double dt = spread_stamp_ >= 0 ? static_cast<double>(sd_.stamp() - spread_stamp_) * 1e-9 : 0.0;
      const double alpha = spread_stamp_ >= 0 ? 1.0 - std::exp(-std::max(dt, 0.0) / config_.reprojection_spread_time_s)
                                              : 1.0;
      spread_smoothed_ += alpha * (spread - spread_smoothed_);
      spread_stamp_ = sd_.stamp();
    }
    const double off_below = 0.75 * config_.reprojection_gate_spread;
    spread_on_ = spread_smoothed_ >= config_.reprojection_gate_spread || (spread_on_ && spread_smoothed_ >= off_below);
    info_.reprojection = info_.reprojection || spread_on_;
  }
  return info_.reprojection;
}

void HybridUpdater::inlier_residuals(const lio::State& state) {
  // Pixel residuals keypoint - projection of its map point under the posterior; the radial part about
  // the principal point shows a bias of the tracks (< 0: the keypoints contract against their map points).
  const CameraPose pose = camera_pose(state);
  double radial = 0.0;
  double squares = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < correspondences_.size(); ++i) {
    if (corr_inlier_[i] == 0) continue;
    const Eigen::Vector3d pc = pose.R_cam_world * corr_points_[i] + pose.t_cam_world;
    if (pc.z() < 0.05) continue;
    const Eigen::Vector2d& kp = corr_normalized_[i];
    const Eigen::Vector2d r = sd_.camera().fx() * (kp - pc.head<2>() / pc.z());
    squares += r.squaredNorm();
    ++n;
    if (kp.norm() > 1e-6) radial += r.dot(kp.normalized());
  }
  info_.inlier_radial_px = n > 0 ? radial / n : std::numeric_limits<double>::quiet_NaN();
  info_.inlier_rms_px = n > 0 ? std::sqrt(squares / n) : std::numeric_limits<double>::quiet_NaN();
}

double HybridUpdater::inlier_rms(const CameraPose& pose) const {
  double sum = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < correspondences_.size(); ++i) {
    if (corr_inlier_[i] == 0) continue;
    const double e2 = ransac_.squared_error(pose, corr_points_[i], corr_normalized_[i]);
    sum += std::isfinite(e2) ? e2 : 1e6;
    ++n;
  }
  return n > 0 ? std::sqrt(sum / n) : 0.0;
}

bool HybridUpdater::reject_update(const lio::State& prior, const lio::State& posterior, bool check_inliers) {
  const lio::StateVector dx = lio::boxminus(posterior, prior);
  if (!dx.allFinite()) {
    info_.outcome = UpdateOutcome::kRevertedJump;
    return true;
  }
  if (config_.max_update_sigma > 0.0) {
    const Eigen::Matrix<double, 6, 6> P = prior.P.topLeftCorner<6, 6>();
    const Eigen::Matrix<double, 6, 1> d = dx.head<6>();
    const double m2 = d.dot(P.ldlt().solve(d));
    if (!(m2 <= config_.max_update_sigma * config_.max_update_sigma)) {
      info_.outcome = UpdateOutcome::kRevertedJump;
      return true;
    }
  }
  info_.prior_rms_px = inlier_rms(camera_pose(prior));
  info_.post_rms_px = inlier_rms(camera_pose(posterior));
  if (check_inliers && config_.check_reprojection &&
      info_.post_rms_px > std::max(1.5 * info_.prior_rms_px, info_.prior_rms_px + 1.0)) {
    info_.outcome = UpdateOutcome::kRevertedReprojection;
    return true;
  }
  return false;
}

void HybridUpdater::geometric_update(lio::State& state) const {
  // What the model needs, behind one pointer: the std::function then holds the lambda without allocating.
  struct Context {
    const HybridUpdater* self;
    const vio::CameraExtrinsics* e;
    double fx, fy, w;
  };
  const Context ctx{this, &sd_.extrinsics(), sd_.camera().fx(), sd_.camera().fy(),
                    1.0 / (config_.reprojection_sigma_px * config_.reprojection_sigma_px)};
  const Context* c = &ctx;
  const lio::MeasurementModel model = [c](const lio::State& x, lio::NormalEquations& eq) {
    int used = 0;
    for (std::size_t i = 0; i < c->self->correspondences_.size(); ++i) {
      if (c->self->corr_inlier_[i] == 0) continue;
      if (c->self->refining_ && c->self->corr_refined_[i] == 0) continue;
      const Eigen::Vector3d p_imu = x.R_world_imu.transpose() * (c->self->corr_points_[i] - x.p_world_imu);
      const Eigen::Vector3d pc = c->e->R_cam_imu * p_imu + c->e->t_cam_imu;
      if (pc.z() < 0.05) continue;
      const double iz = 1.0 / pc.z();
      const Eigen::Vector2d& n = c->self->corr_normalized_[i];
      const Eigen::Vector2d r(c->fx * (pc.x() * iz - n.x()), c->fy * (pc.y() * iz - n.y()));
      Eigen::Matrix<double, 2, 3> dproj;
      dproj << c->fx * iz, 0.0, -c->fx * pc.x() * iz * iz, 0.0, c->fy * iz, -c->fy * pc.y() * iz * iz;
      const Eigen::Matrix<double, 2, 3> J_cam = dproj * c->e->R_cam_imu;
      Eigen::Matrix<double, 2, 6> J;
      J.leftCols<3>() = J_cam * so3::hat(p_imu);
      J.rightCols<3>() = -J_cam * x.R_world_imu.transpose();
      eq.HtRinvH.block<6, 6>(lio::kRot, lio::kRot).noalias() += c->w * (J.transpose() * J);
      eq.HtRinvz.segment<6>(lio::kRot).noalias() -= c->w * (J.transpose() * r);
      eq.cost += c->w * r.squaredNorm();
      eq.count += 2;
      ++used;
    }
    return used > 0;
  };
  lio::IteratedUpdateOptions options;
  options.max_iterations = 4;
  lio::iterated_update(state, model, options);
}

void HybridUpdater::photometric_update(std::span<const vio::PatchTarget> in_view, lio::State& state) {
  const int needed = std::max(config_.min_inliers,
                              static_cast<int>(std::ceil(config_.min_inlier_ratio * info_.correspondences)));
  if (info_.correspondences == 0) {
    info_.outcome = UpdateOutcome::kNoCorrespondences;
  } else if (info_.inliers < needed) {
    info_.outcome = UpdateOutcome::kTooFewInliers;
  } else if (targets_.empty()) {
    info_.outcome = UpdateOutcome::kNoPatches;
  } else {
    const lio::State prior = state;
    const bool geometric = reprojection_wanted(in_view);
    if (geometric) geometric_update(state);
    const vio::SparseDirectResult r = sd_.update_on(targets_, state);
    info_.outcome = r.updated || geometric ? UpdateOutcome::kApplied : UpdateOutcome::kNoPatches;
    if (info_.outcome == UpdateOutcome::kApplied && reject_update(prior, state, true)) state = prior;
    sd_result_ = r;
  }
  if (info_.outcome != UpdateOutcome::kApplied && config_.fallback_to_sd && !in_view.empty()) {
    // Fallback: the sparse-direct candidates (photometric gate under the
    // LiDAR prior), guarded by the jump test only.
    targets_.assign(in_view.begin(), in_view.end());
    const lio::State prior = state;
    const vio::SparseDirectResult r = sd_.update_on(targets_, state);
    info_.outcome = r.updated ? UpdateOutcome::kFallbackSd : info_.outcome;
    if (r.updated && reject_update(prior, state, false)) state = prior;
    sd_result_ = r;
  }
  if (info_.outcome != UpdateOutcome::kApplied && info_.outcome != UpdateOutcome::kFallbackSd) targets_.clear();
}

void HybridUpdater::update(const ImageFrame& image, const lio::LidarFrameContext& lidar, lio::State& state,
                           FrameStats& stats) {
  Stopwatch total;
  info_ = HybridFrameInfo{};
  sd_result_ = vio::SparseDirectResult{};
  extract_current(image, stats);
  Stopwatch lap;
  sd_.begin_frame(image);
  const std::span<const vio::PatchTarget> in_view = sd_.retrieve(lidar, state);
  sd_in_view_ = static_cast<int>(in_view.size());
  if (feature_map_) {
    // The keypoints' map: its points in view (for reuse and the tracks' patches) and the LiDAR index of
    // update_reference_patches(); sparse-direct's retrieve above has already followed the exposure.
    feature_map_->begin_frame(image);
    lio::State copy = state;
    (void)feature_map_->retrieve(lidar, copy);
  }
  stats.set(Column::kRetrieveMs, lap.lap_ms());
  match_previous(stats);
  lap.restart();
  validate(state, stats);
  lap.restart();
  const bool as_union = config_.patch_set == "union";
  if (as_union) {
    select_union(in_view, state);
  } else {
    select_targets(in_view, state);
  }
  lidar_prior_ = state;
  if (as_union) {
    union_update(state);
  } else {
    photometric_update(in_view, state);
  }
  stats.set(Column::kJacobianUpdateMs, lap.lap_ms());
  inlier_residuals(state);
  local_mapping(lidar, state);
  if (as_union && config_.sd_map_points) info_.sd_generated = sd_.generate(lidar, lidar_prior_, state);
  stats.set(Column::kGenerateMs, lap.lap_ms());
  if (feature_map_) {
    sd_.update_map_points(sd_used_, state);
    feature_map_->update_map_points(feature_used_, state);
    feature_map_->maintain_map(state);
  } else {
    sd_.update_map_points(targets_, state);
  }
  sd_.maintain_map(state);
  stats.set(Column::kUpdateMapPointsMs, lap.lap_ms());
  sd_.update_reference_patches(lidar);
  if (feature_map_) feature_map_->update_reference_patches(lidar);
  stats.set(Column::kUpdateRefPatchMs, lap.lap_ms());
  stats.set(Column::kSparseMapSize, static_cast<double>(targets_.size()));
  stats.set(Column::kVisualMapPoints, static_cast<double>(sd_.map().size()));
  stats.set(Column::kVioPatchesUsed, sd_result_.patches_used);
  stats.set(Column::kVioPatchesRejected, info_.gate_rejected);
  stats.set(Column::kVioIterations, sd_result_.iterations);
  stats.set(Column::kVioStepRejected, sd_result_.rejected_steps);
  if (feature_map_) {
    if (!sd_used_.empty()) stats.set(Column::kPatchAgeS, sd_.median_age_s(sd_used_));
  } else if (!targets_.empty()) {
    stats.set(Column::kPatchAgeS, sd_.median_age_s(targets_));
  }
  stats.set(Column::kExposureInv, state.inv_exposure);
  stats.set(Column::kVioResidual, sd_result_.residual_dn);
  stats.set(Column::kVioBrightnessSpread, sd_result_.brightness_spread);
  stats.set(Column::kHybridOutcome, static_cast<double>(info_.outcome));
  stats.set(Column::kMapPointsCarried, info_.carried);
  stats.set(Column::kMapPointsReused, info_.reused);
  stats.set(Column::kMapPointsCreated, info_.created);
  if (config_.reprojection_sigma_px > 0.0) stats.set(Column::kHybridReprojection, info_.reprojection ? 1.0 : 0.0);
  if (std::isfinite(info_.inlier_rms_px)) {
    stats.set(Column::kInlierRmsPx, info_.inlier_rms_px);
    stats.set(Column::kInlierRadialPx, info_.inlier_radial_px);
  }
  if (as_union) {
    stats.set(Column::kHybridSdCandidates, info_.sd_candidates);
    stats.set(Column::kHybridContradicted, info_.contradicted);
    stats.set(Column::kHybridValidated, info_.validated);
  }
  if (config_.refine_tracks || config_.reprojection_gate_spread > 0.0) {
    sd_.pyramid().level(0).copyTo(previous_image_);  // the next frame's tracks start in this image
  }
  if (refining_) stats.set(Column::kTracksRefined, info_.refined);
  std::swap(previous_, current_);
  std::swap(previous_anchor_, current_anchor_);
  // VIO time of the frame, feature extraction included wherever it ran (the
  // wait for a prefetched extraction is not VIO work).
  stats.set(Column::kVioTotalMs, total.elapsed_ms() - extraction_wait_ms_ + extraction_ms_);
}

std::unique_ptr<HybridUpdater> make_hybrid_updater(std::string_view frontend, const SensorConfig& sensors,
                                                   const vio::VioConfig& vio,
                                                   const features::FeaturesConfig& features,
                                                   const HybridConfig& config, const glue::GlueConfig& glue) {
  features::register_builtin();
  glue::register_glue(glue);
  const features::PairSpec& pair = features::find_pair(frontend);
  auto front = std::make_unique<FeatureFrontend>(features::make_extractor(std::string(pair.extractor), features),
                                                 features::make_matcher(std::string(pair.matcher), features),
                                                 config);
  return std::make_unique<HybridUpdater>(sensors, vio, config, std::move(front));
}

}  // namespace hylivo::hybrid
