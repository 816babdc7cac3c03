#pragma once
// The sparse-direct visual update (FAST-LIVO2's visual module, the "SD-only"
// configuration; ../shared/DESIGN.md §5). update() runs the five stages in
// order, each timed under the paper's name in FrameStats:
//   retrieveFromVisualSparseMap   retrieve()
//   computeJacobianAndUpdateEKF   update_on()
//   generateVisualMapPoints       generate()
//   updateVisualMapPoints         update_map_points()
//   updateReferencePatch          update_reference_patches()
// The stages are public so that the hybrid module can run the photometric
// update on a subset of the retrieved patches and add map points of its own:
//   begin_frame(image, state); auto targets = retrieve(lidar, state);
//   ... select a subset ...; update_on(subset, state); add_map_point(p, n, state);
#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <hylivo/common/calibration.hpp>
#include <hylivo/lio/visual_updater.hpp>
#include <hylivo/vio/camera.hpp>
#include <hylivo/vio/config.hpp>
#include <hylivo/vio/image.hpp>
#include <hylivo/vio/photometric.hpp>
#include <hylivo/vio/visual_map.hpp>

namespace hylivo::vio {

struct SparseDirectResult {
  int patches_used = 0;      ///< patches in the finest level's last iteration
  int iterations = 0;        ///< iterations over all levels
  int rejected_steps = 0;    ///< steps undone because the photometric cost increased
  double residual_dn = 0.0;  ///< RMS photometric residual per pixel at the finest level (τ-scaled grey levels)
  double brightness_spread = 0.0;  ///< robust σ of the patches' log brightness ratios to their references
  bool updated = false;
};

/// The PatchBrightness named by vio.patch_brightness; a config error for any other name.
PatchBrightness patch_brightness(const std::string& name);

class SparseDirectUpdater : public lio::VisualUpdater {
 public:
  SparseDirectUpdater(const SensorConfig& sensors, const VioConfig& config);

  void update(const ImageFrame& image, const lio::LidarFrameContext& lidar, lio::State& state,
              FrameStats& stats) override;

  // --- stage API ---------------------------------------------------------
  /// Converts/scales the image and builds the pyramid (throws kBadData on a wrong size).
  void begin_frame(const ImageFrame& image);
  /// retrieveFromVisualSparseMap: one target per grid cell (nearest in-view,
  /// unoccluded map point), reference patch warped into the current view;
  /// targets whose patch error exceeds the threshold are dropped (counted). Before the gate, with
  /// vio.exposure_reset_sigma > 0, reset_exposure_on_jump() may reset state.inv_exposure; with
  /// vio.exposure_reset_on_gate, so may a gate that would reject most targets.
  std::span<const PatchTarget> retrieve(const lio::LidarFrameContext& lidar, lio::State& state);
  /// The frame's inverse exposure from the targets' brightness: the median over targets of
  /// τ_ref·Σ ref / Σ cur (finest valid level, 8x8 at the predicted pixel). When its log differs from
  /// log τ by more than `sigmas` × the combined spread (prediction, median, a 2 % floor), sets τ to it
  /// and decouples it in P (a jump the random walk does not model). Needs 20 usable targets.
  /// Returns true on a reset.
  bool reset_exposure_on_jump(std::span<const PatchTarget> targets, double sigmas, lio::State& state);
  /// The median over targets of log(τ_ref·Σ ref / Σ cur) and the variance of that median; false with
  /// fewer than 20 usable targets.
  bool measure_exposure(std::span<const PatchTarget> targets, double& log_tau, double& variance);
  /// Robust spread (MAD σ) over the targets of log(τ_ref·Σref / Σcur): how far the patches' brightness
  /// changes since their reference depart from one global factor. false with fewer than 20 targets.
  bool brightness_spread(std::span<const PatchTarget> targets, double& spread);
  /// vio.exposure_step: the global brightness change since the previous frame, the median over `targets`
  /// whose map point was a candidate there too of log(mean grey then / now); when it exceeds log(exposure_step)
  /// and 4 sigmas, τ is multiplied by its exponential (P's τ row and column with it, plus the measurement's
  /// variance). Records every target's mean grey for the next frame. Returns true on a step.
  bool follow_exposure_step(std::span<const PatchTarget> targets, lio::State& state);
  /// computeJacobianAndUpdateEKF on `targets`, coarse to fine, through lio::iterated_update.
  SparseDirectResult update_on(std::span<const PatchTarget> targets, lio::State& state);
  /// generateVisualMapPoints: best Shi-Tomasi LiDAR plane point in each empty cell. The LiDAR points are
  /// in the world frame of `lidar_state` (the LiDAR posterior); with vio.anchor_on_camera_pose they are
  /// first moved by the camera update (T_state T_lidar_state⁻¹), so that a new point agrees with the
  /// pose its patch is taken at.
  int generate(const lio::LidarFrameContext& lidar, const lio::State& lidar_state, const lio::State& state);
  /// updateVisualMapPoints: new observation of a used point after enough view change.
  void update_map_points(std::span<const PatchTarget> targets, const lio::State& state);
  /// updateReferencePatch: normal refinement from the LiDAR planes, then the
  /// reference observation (NCC + viewing angle) of every point that changed.
  void update_reference_patches(const lio::LidarFrameContext& lidar);
  /// Adds a map point observed in the current frame at `state`; -1 when not visible.
  int add_map_point(const Eigen::Vector3d& p_world, const Eigen::Vector3d& n_world, const lio::State& state);
  /// Map upkeep of update() for callers of the stage API: every
  /// `evict_every_frames` frames, evicts far and long-unseen map points.
  void maintain_map(const lio::State& state);
  /// Builds the update target of map point `index` for the current frame; `target.error` is its
  /// patch error under `state` (not gated: compare it with error_gate()).
  bool make_target(int index, const lio::State& state, PatchTarget& target) const;
  /// Median age of the targets' map points (s): the current frame's stamp minus that of the oldest
  /// observation each keeps (frames.csv `patch_age_s`; how long the map anchors the patches). 0 when none.
  double median_age_s(std::span<const PatchTarget> targets);
  /// retrieve()'s patch-error threshold (vio.outlier_threshold × patch area).
  [[nodiscard]] double error_gate() const;

  // --- accessors ---------------------------------------------------------
  [[nodiscard]] const Camera& camera() const { return camera_; }
  [[nodiscard]] const CameraExtrinsics& extrinsics() const { return extrinsics_; }
  [[nodiscard]] const VisualMap& map() const { return map_; }
  [[nodiscard]] TimeNs stamp() const { return stamp_; }  ///< of the frame begin_frame() started
  [[nodiscard]] const ImagePyramid& pyramid() const { return pyramid_; }
  [[nodiscard]] int rejected_last_retrieve() const { return rejected_; }
  /// Every map point the last retrieve() found in view (inside the image border, in the voxels it
  /// searched), before the per-cell selection, occlusion check and error gate.
  [[nodiscard]] std::span<const int> visible_points() const { return visible_; }
  /// Pixel of a world point under `state`; false when behind the camera.
  bool project(const Eigen::Vector3d& p_world, const lio::State& state, Eigen::Vector2d& uv) const;

 private:
  void camera_pose(const lio::State& state, Eigen::Matrix3d& R_cam_world, Eigen::Vector3d& t_cam_world) const;
  void index_lidar(const lio::LidarFrameContext& lidar, const lio::State& state);
  void select_cells(const lio::State& state);
  bool occluded(const Eigen::Vector2d& px, double depth) const;
  [[nodiscard]] int cell_of(const Eigen::Vector2d& px) const;
  float patch_error(const PatchTarget& t, double inv_exposure) const;
  /// log(τ_ref·Σ ref / Σ cur) of a target; false when the patch is too dark or out of the image.
  bool log_brightness_ratio(const PatchTarget& t, double& out) const;
  void refine_normal(VisualPoint& p, const lio::LidarFrameContext& lidar) const;
  void score_observations(VisualPoint& p);

  std::vector<double> log_ratios_;  ///< reset_exposure_on_jump() / follow_exposure_step() scratch
  std::vector<double> ages_;        ///< median_age_s() scratch
  VioConfig config_;
  Camera camera_;
  CameraExtrinsics extrinsics_;
  VisualMap map_;
  ImagePyramid pyramid_;
  cv::Mat gray_, scaled_;
  Vignetting vignetting_;
  LocalNormalisation normalise_;  ///< vio.illumination_window_px scaled to the image width
  TimeNs stamp_ = 0;
  std::int64_t frame_ = 0;

  int cell_size_ = 1, grid_cols_ = 1, grid_rows_ = 1;
  std::vector<float> cell_depth_;
  std::vector<int> cell_point_;
  std::vector<unsigned char> cell_occupied_;
  std::vector<float> cell_score_;
  std::vector<int> cell_lidar_;
  std::vector<float> depth_;  ///< sparse LiDAR depth image (0: none)
  std::vector<std::pair<std::uint64_t, int>> lidar_keys_;  ///< (visual voxel, LiDAR point), sorted
  std::vector<std::pair<std::uint64_t, int>> lidar_keys_scratch_;
  std::vector<std::uint64_t> voxel_keys_, previous_keys_;
  std::vector<PatchTarget> targets_;
  std::vector<int> visible_;  ///< map points projected in view by the last retrieve()
  std::vector<int> refresh_;
  std::vector<float> scratch_;
  int rejected_ = 0;
  int raw_width_ = 0, raw_height_ = 0;  ///< image size before calibration.scale
  PatchBrightness brightness_ = PatchBrightness::kGlobal;
};

}  // namespace hylivo::vio
