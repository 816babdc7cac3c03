#pragma once
// The hybrid visual update (the paper's method, ../shared/DESIGN.md §6), one
// camera frame:
//   1. retrieveFromVisualSparseMap   map points in view (vio stage API)
//   2. features of the current image (extracted ahead on a background thread
//      when prefetch() was called, see prefetch.hpp) matched to the previous
//      frame's
//   3. matches whose previous keypoint carries a map point -> 2D-3D
//      correspondences -> RANSAC on the reprojection error under the
//      predicted (post-LIO) camera pose -> inliers
//   4. computeJacobianAndUpdateEKF on sparse-direct's own candidates plus the
//      inliers' patches (hybrid.patch_set=union, the default; the keypoints'
//      map points in a map of their own, sparse-direct's map points made by
//      its generate(); too few inliers: sparse-direct's candidates alone), or
//      (patch_set=inliers) on the patches of the inliers' map points only (at
//      most one per grid cell); do no harm there: too few inliers skip the
//      update, and an update that moves the pose beyond `max_update_sigma`
//      prior sigmas or worsens the inliers' reprojection error is undone
//   5. generateVisualMapPoints, descriptor-based: each inlier keypoint, and
//      each new keypoint, takes the closest projected LiDAR point in the 3x3
//      window; an inlier keeps its map point while that point lies on the map
//      point's plane (or there is none), another keypoint takes an existing
//      map point there or becomes a new one (none in the window -> discarded);
//      the association carries to the next frame
//   6. updateVisualMapPoints, updateReferencePatch (vio stage API)
#include <limits>
#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include <hylivo/common/calibration.hpp>
#include <hylivo/features/config.hpp>
#include <hylivo/glue/config.hpp>
#include <hylivo/hybrid/config.hpp>
#include <hylivo/hybrid/frontend.hpp>
#include <hylivo/hybrid/lidar_association.hpp>
#include <hylivo/hybrid/pose_ransac.hpp>
#include <hylivo/hybrid/prefetch.hpp>
#include <hylivo/hybrid/tracks.hpp>
#include <hylivo/lio/visual_updater.hpp>
#include <hylivo/vio/config.hpp>
#include <hylivo/vio/sparse_direct.hpp>

namespace hylivo::hybrid {

/// Why the photometric update of a frame was or was not applied.
/// What the camera step did; written to frames.csv as `hybrid_outcome` (the
/// numeric value, in this order from 0).
enum class UpdateOutcome {
  kApplied,               ///< photometric update on the inliers' patches
  kFallbackSd,            ///< too few inliers; sparse-direct candidates used (hybrid.fallback_to_sd)
  kNoCorrespondences,     ///< nothing to validate (first frame, lost track)
  kTooFewInliers,         ///< validation left too few inliers: no update
  kNoPatches,             ///< no inlier point had a usable patch
  kRevertedJump,          ///< the update moved the pose beyond max_update_sigma: undone
  kRevertedReprojection,  ///< the update worsened the inliers' reprojection: undone
};

struct HybridFrameInfo {
  UpdateOutcome outcome = UpdateOutcome::kNoCorrespondences;
  int correspondences = 0;
  int inliers = 0;
  int patches = 0;
  int gate_rejected = 0;  ///< inliers whose patch failed the patch-error gate (hybrid.patch_error_gate)
  int carried = 0;     ///< keypoint associations carried to the next frame
  int created = 0;     ///< new map points from keypoints
  int reused = 0;      ///< keypoints that took an existing map point (hybrid.reuse_map_points)
  int refined = 0;     ///< correspondences whose keypoint was refined (hybrid.refine_tracks)
  int sd_candidates = 0;  ///< patch_set=union: sparse-direct candidates kept
  int contradicted = 0;   ///< patch_set=union: sparse-direct candidates dropped (their track is a RANSAC outlier)
  int validated = 0;      ///< patch_set=union: patches whose map point is a RANSAC inlier's
  int sd_generated = 0;   ///< patch_set=union: sparse-direct's own new map points (hybrid.sd_map_points)
  double prior_rms_px = 0.0;  ///< inliers' reprojection error under the prior pose
  double post_rms_px = 0.0;   ///< ... under the posterior
  /// After the camera update: the inliers' reprojection RMS (px) and the mean of each residual's
  /// component along its keypoint's direction from the principal point (px; < 0: the keypoints
  /// contract against their map points); NaN without inliers.
  double inlier_rms_px = std::numeric_limits<double>::quiet_NaN();
  double inlier_radial_px = std::numeric_limits<double>::quiet_NaN();
  bool reprojection = false;  ///< the reprojection update ran (hybrid.reprojection_gate_fraction / _spread)
};

class HybridUpdater : public lio::VisualUpdater {
 public:
  /// Throws hylivo::Error(kConfig) for an invalid configuration.
  HybridUpdater(const SensorConfig& sensors, const vio::VioConfig& vio, const HybridConfig& config,
                std::unique_ptr<FeatureFrontend> frontend);

  /// Queues the feature extraction of `image` on the background thread
  /// (lio::VisualUpdater::prefetch). Without it, update() extracts.
  bool prefetch(const ImageFrame& image) override;

  void update(const ImageFrame& image, const lio::LidarFrameContext& lidar, lio::State& state,
              FrameStats& stats) override;

  [[nodiscard]] const HybridFrameInfo& last_info() const { return info_; }
  [[nodiscard]] const TrackedFrame& current_frame() const { return previous_; }
  [[nodiscard]] const vio::SparseDirectUpdater& sparse_direct() const { return sd_; }
  /// The map the keypoints' map points live in (sparse_direct() unless patch_set=union with separate_maps).
  [[nodiscard]] const vio::SparseDirectUpdater& feature_map() const { return fmap(); }

 private:
  [[nodiscard]] CameraPose camera_pose(const lio::State& state) const;
  void extract_current(const ImageFrame& image, FrameStats& stats);
  void match_previous(FrameStats& stats);
  void validate(const lio::State& state, FrameStats& stats);
  void select_targets(std::span<const vio::PatchTarget> in_view, const lio::State& state);
  /// patch_set=union: sparse-direct's candidates less the contradicted ones, plus the inliers' patches.
  void select_union(std::span<const vio::PatchTarget> in_view, const lio::State& state);
  void union_update(lio::State& state);
  [[nodiscard]] bool enough_inliers() const;
  void photometric_update(std::span<const vio::PatchTarget> in_view, lio::State& state);
  /// Iterated update on the inliers' reprojection errors (hybrid.reprojection_sigma_px > 0).
  void geometric_update(lio::State& state) const;
  bool reject_update(const lio::State& prior, const lio::State& posterior, bool check_inliers);
  void local_mapping(const lio::LidarFrameContext& lidar, const lio::State& state);
  void collect_lidar(const lio::LidarFrameContext& lidar, const lio::State& state);
  void remember_lidar(TimeNs stamp);
  [[nodiscard]] bool anchor_valid(MapPointId id, const Eigen::Vector3d& anchor) const;
  double inlier_rms(const CameraPose& pose) const;
  void inlier_residuals(const lio::State& state);
  /// hybrid.refine_tracks: the current keypoints of correspondences_ aligned with the previous image.
  void refine_correspondences();
  /// Whether this frame takes the reprojection update (hybrid.reprojection_gate_fraction, or
  /// reprojection_gate_spread over sparse-direct's candidates `sd_targets`).
  bool reprojection_wanted(std::span<const vio::PatchTarget> sd_targets);

  /// The visual map the keypoints' map points live in: feature_map_ (patch_set=union, separate_maps) or sd_.
  [[nodiscard]] vio::SparseDirectUpdater& fmap() { return feature_map_ ? *feature_map_ : sd_; }
  [[nodiscard]] const vio::SparseDirectUpdater& fmap() const { return feature_map_ ? *feature_map_ : sd_; }

  HybridConfig config_;
  vio::SparseDirectUpdater sd_;
  std::unique_ptr<vio::SparseDirectUpdater> feature_map_;  ///< the keypoints' map (separate_maps)
  std::unique_ptr<FeatureFrontend> frontend_;
  PoseRansac ransac_;
  LidarAssociation association_;
  int grid_cell_px_ = 1;
  int grid_cols_ = 1;

  TrackedFrame previous_;
  TrackedFrame current_;
  std::vector<Eigen::Vector3d> previous_anchor_;  ///< map point position per previous keypoint
  std::vector<Eigen::Vector3d> current_anchor_;
  FeaturePrefetcher prefetcher_;  ///< uses frontend_ (declared before it)
  double extraction_ms_ = 0.0;   ///< feature extraction of the current image, wherever it ran
  double extraction_wait_ms_ = 0.0;  ///< time update() spent in prefetcher_.take()

  std::vector<features::Match> matches_;
  std::vector<int> tracked_rows_;  ///< previous keypoints that carry a map point
  std::vector<Correspondence> correspondences_;
  std::vector<Eigen::Vector3d> corr_points_;
  std::vector<Eigen::Vector2d> corr_normalized_;
  std::vector<unsigned char> corr_inlier_;
  std::vector<unsigned char> corr_refined_;  ///< per correspondence: its keypoint was refined (refine_tracks)
  cv::Mat previous_image_;  ///< refine_tracks / reprojection_gate_spread: level 0 of the previous frame's pyramid
  double spread_smoothed_ = 0.0;  ///< reprojection_gate_spread: sparse-direct's brightness spread, smoothed
  TimeNs spread_stamp_ = -1;      ///< of the last frame that measured it
  bool spread_on_ = false;        ///< the smoothed spread holds the reprojection update on
  bool refining_ = false;         ///< this frame's tracks are refined (refine_tracks, or spread_on_ before it)
  std::vector<vio::PatchTarget> targets_;
  std::vector<unsigned char> cell_taken_;
  std::vector<int> cell_target_;              ///< patch_set=union: index in targets_ of a cell's patch (-1: none)
  std::vector<signed char> point_verdict_;    ///< per map point: +1 inlier's, -1 outlier's track, 0 none
  std::vector<unsigned char> target_validated_;  ///< per targets_ entry: its map point is an inlier's
  std::vector<vio::PatchTarget> weighted_;    ///< patch_set=union: targets_ with validated ones repeated
  int sd_in_view_ = 0;  ///< sparse-direct's candidates that passed its patch gate this frame
  std::vector<vio::PatchTarget> sd_used_, feature_used_;  ///< targets_ by the map they come from (separate_maps)
  /// A LiDAR point for the keypoint association: world position after the
  /// frame's camera update, and its plane normal (zero: none).
  struct LidarSample {
    Eigen::Vector3d p;
    Eigen::Vector3d n;
  };
  /// The LiDAR points of the recent steps (hybrid.lidar_memory_s): a step at
  /// a camera time holds only the part of the sweep since the previous step,
  /// which for a spinning LiDAR may lie entirely outside the camera's view.
  struct Sweep {
    TimeNs stamp = 0;
    std::vector<LidarSample> points;
  };
  std::vector<Sweep> sweeps_;       ///< ring, oldest first from sweep_head_
  std::size_t sweep_head_ = 0;
  std::size_t sweep_count_ = 0;
  std::vector<LidarSample> lidar_points_;  ///< this frame's candidates: memory, then the current step
  std::size_t current_begin_ = 0;          ///< first current-step point in lidar_points_
  std::vector<Eigen::Vector2d> lidar_pixels_;
  std::vector<double> lidar_depth_;
  std::vector<unsigned char> lidar_used_;
  LidarAssociation map_index_;             ///< the visible map points by pixel (hybrid.reuse_map_points)
  std::vector<Eigen::Vector2d> map_pixels_;
  std::vector<double> map_depth_;
  std::vector<TimeNs> point_claimed_;  ///< per map point: stamp of the frame whose keypoint took it
  std::vector<int> order_;
  std::vector<TimeNs> order_key_;
  vio::SparseDirectResult sd_result_;
  lio::State lidar_prior_;  ///< the state the LiDAR points were placed with (before the camera update)
  HybridFrameInfo info_;
};

/// The hybrid updater of a frontend pair name (orb_hd, sp_sg, sp_lg,
/// xfeat_mnn, xfeat_lg; see hylivo/features/pairs.hpp). Registers the
/// built-in extractors/matchers and the transformer matchers (with `glue`).
/// Throws hylivo::Error(kConfig) for an unknown pair, kModelMissing when
/// the pair's weights are missing.
std::unique_ptr<HybridUpdater> make_hybrid_updater(std::string_view frontend, const SensorConfig& sensors,
                                                   const vio::VioConfig& vio,
                                                   const features::FeaturesConfig& features,
                                                   const HybridConfig& config, const glue::GlueConfig& glue = {});

}  // namespace hylivo::hybrid
