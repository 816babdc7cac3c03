#pragma once
// Tuning of the hybrid visual module (YAML section `hybrid:`). Defaults follow
// the paper (../shared/DESIGN.md §6, Table III: 640x480 input, 3x3 LiDAR
// window; 4 px reprojection / matching distance).
#include <cstdint>
#include <string>

namespace hylivo::hybrid {

struct HybridConfig {
  int input_width = 640;                ///< image size given to the extractor (0: camera size)
  int input_height = 480;
  double ransac_reprojection_px = 4.0;  ///< max reprojection error of an inlier (px)
  int ransac_iterations = 100;          ///< RANSAC hypotheses at most
  double ransac_confidence = 0.999;     ///< stop early once this confidence is reached
  std::uint32_t ransac_seed = 42;       ///< RNG seed (deterministic runs)
  double max_correction_m = 0.3;        ///< hypotheses moving the predicted pose farther are rejected
  double max_correction_deg = 5.0;      ///< ... or rotating it more than this
  int min_inliers = 8;                  ///< fewer inliers: skip the photometric update this frame
  double min_inlier_ratio = 0.3;        ///< ... or fewer than this fraction of the correspondences
  int lidar_window_px = 3;              ///< window for the keypoint-LiDAR association
  int max_map_points = 100;             ///< new map points created per frame at most
  double max_update_sigma = 5.0;        ///< revert a camera update that moves the pose beyond this (prior σ)
  bool check_reprojection = true;       ///< revert an update that worsens the inliers' reprojection
  bool fallback_to_sd = false;          ///< too few inliers: update on the sparse-direct candidates instead
  double refresh_distance_m = 0.1;      ///< an inlier's LiDAR point farther than this from its map point's plane re-anchors it
  bool carry_without_lidar = true;      ///< an inlier without a LiDAR point in its window keeps its map point
  bool patch_error_gate = true;         ///< drop an inlier's patch whose error exceeds vio.outlier_threshold (as retrieve)
  bool reuse_map_points = true;         ///< a keypoint takes an existing map point at its LiDAR point before creating one
  double lidar_memory_s = 0.1;          ///< LiDAR points of the last this-many seconds serve the keypoint association
  /// > 0: the RANSAC inliers also update the pose through their reprojection error with this sigma (px),
  /// before the sparse-direct update, in the frames reprojection_gate_fraction picks (a hylivo extension,
  /// issue 26); 0: the paper's method (features select patches only).
  double reprojection_sigma_px = 3.0;
  /// The reprojection update runs only in frames where at least this fraction of sparse-direct's candidates
  /// failed its patch gate (the photometric update is losing its patches: light switches, exposure steps);
  /// 0: in every frame. In frames where the patches hold, the keypoint tracks' small biases would only be
  /// integrated (XFeat's tracks contract by 0.2 px per frame under forward motion: a 1 % scale drift).
  double reprojection_gate_fraction = 0.2;
  /// The reprojection update also runs while sparse-direct's candidates disagree in brightness: the robust
  /// spread of their log brightness ratios to their references (under the prior; frames.csv
  /// vio_brightness_spread), smoothed over reprojection_spread_time_s, reaches this; it stays on until the
  /// smoothed spread falls below 0.75 of it. The light changed by a different factor at each patch, which one
  /// exposure factor cannot absorb (a headlamp on raw images: the raw cave's median is 0.086, every normalised
  /// scenario's 90th percentile <= 0.054). While it is on, the tracks are refined (as refine_tracks) and only
  /// refined ones enter the update. 0: never by the spread.
  double reprojection_gate_spread = 0.07;
  /// Time constant (s) of the smoothing of the spread for reprojection_gate_spread (raw cave: 0.094 m with 1 s,
  /// 0.098 frame by frame).
  double reprojection_spread_time_s = 1.0;
  /// Matched keypoints are refined by aligning the previous image's patch around the previous position with
  /// the current image (hylivo/hybrid/track_refinement.hpp): detections under small motion favour the previous
  /// pixel (XFeat + MNN lag 0.3-0.5 px at 1-2 px of motion), which the reprojection update would integrate.
  bool refine_tracks = false;
  /// A track is refined (and takes part in the reprojection update when refine_tracks is on) only where its
  /// patch's RMS gradient along the weakest direction reaches this (DN/px): elsewhere the image does not fix
  /// the position and the detection's lag stays.
  double refine_min_gradient_dn = 3.0;
  /// Grid cells without an inlier's patch take the sparse-direct candidate retrieveFromVisualSparseMap found
  /// there (a visual map point whose track ended, under the same patch-error gate): a hylivo extension; false:
  /// the paper's method, inliers only.
  bool fill_from_map = false;
  /// Which inlier a grid cell takes: "confidence" (the most confident match) or "oldest" (the map point with
  /// the oldest observation: the longest-lived anchor).
  std::string cell_choice = "confidence";
  /// Which patches the sparse-direct update of a frame runs on (issue 26). "union": sparse-direct's own
  /// candidates (retrieveFromVisualSparseMap, the same patch gate) less those the features contradict (a map
  /// point whose track RANSAC rejected), plus the inliers' patches in the cells left empty; with too few
  /// inliers, sparse-direct's candidates alone. "inliers": the paper's text read literally, the inliers'
  /// patches only (no update with too few inliers).
  std::string patch_set = "union";
  /// patch_set=union: the map also takes sparse-direct's own new points (generateVisualMapPoints, best
  /// Shi-Tomasi LiDAR point per empty cell), beside the keypoints' (false: the keypoints' only).
  bool sd_map_points = true;
  /// patch_set=union: the keypoints' map points live in a visual map of their own, so that they do not take
  /// sparse-direct's cells in retrieveFromVisualSparseMap (its map and candidates stay sparse-direct's); false:
  /// one map for both (then reject_outlier_tracks can act on sparse-direct's candidates that a track carries).
  bool separate_maps = true;
  /// patch_set=union: drop the sparse-direct candidates whose map point's track RANSAC found an outlier.
  bool reject_outlier_tracks = true;
  /// patch_set=union: where an inlier's map point and sparse-direct's candidate share a cell: "sd" (the
  /// candidate keeps the cell; inliers fill the empty ones), "inlier" (the inlier replaces it), "both".
  std::string union_cell = "both";
  /// patch_set=union: a validated patch (an inlier's map point) counts this many times in the update (1: as
  /// any other patch).
  int inlier_weight = 1;
  /// patch_set=union: undo an update that moves the pose beyond max_update_sigma or worsens the inliers'
  /// reprojection error (the do-no-harm guard of the inliers-only update; false: as sparse-direct, none).
  bool union_guard = false;
};

template <class V>
void fields(V& v, HybridConfig& c) {
  v("input_width", c.input_width, "image width given to the feature extractor (0: camera width)");
  v("input_height", c.input_height, "image height given to the feature extractor (0: camera height)");
  v("ransac_reprojection_px", c.ransac_reprojection_px, "inlier reprojection threshold (px)");
  v("ransac_iterations", c.ransac_iterations, "maximum RANSAC hypotheses per frame");
  v("ransac_confidence", c.ransac_confidence, "RANSAC early-stop confidence");
  v("ransac_seed", c.ransac_seed, "RANSAC random seed");
  v("max_correction_m", c.max_correction_m, "largest translation of a RANSAC pose hypothesis from the predicted pose (m)");
  v("max_correction_deg", c.max_correction_deg, "largest rotation of a RANSAC pose hypothesis from the predicted pose (deg)");
  v("min_inliers", c.min_inliers, "fewer RANSAC inliers: skip the photometric update");
  v("min_inlier_ratio", c.min_inlier_ratio, "smaller inlier fraction: skip the photometric update");
  v("lidar_window_px", c.lidar_window_px, "window for the keypoint-LiDAR point association (px)");
  v("max_map_points", c.max_map_points, "new visual map points from keypoints per frame at most");
  v("max_update_sigma", c.max_update_sigma, "revert a camera update larger than this many prior sigmas");
  v("check_reprojection", c.check_reprojection, "revert a camera update that worsens the inliers' reprojection error");
  v("fallback_to_sd", c.fallback_to_sd, "with too few inliers, update on the sparse-direct candidates instead of skipping");
  v("refresh_distance_m", c.refresh_distance_m,
    "re-anchor a tracked map point whose LiDAR point is farther than this from the point's plane (m)");
  v("carry_without_lidar", c.carry_without_lidar,
    "an inlier without a LiDAR point in its window keeps its map point (false: the track ends)");
  v("patch_error_gate", c.patch_error_gate,
    "drop an inlier's patch whose photometric error under the prior exceeds vio.outlier_threshold, the gate "
    "retrieveFromVisualSparseMap applies to the sparse-direct candidates (false: every inlier's patch is used)");
  v("reuse_map_points", c.reuse_map_points,
    "a keypoint takes an existing map point that lies on its LiDAR point's surface and projects into its window, "
    "before a new one is created (false: always a new point)");
  v("lidar_memory_s", c.lidar_memory_s,
    "keypoints associate with the LiDAR points of the last this-many seconds (>= one sweep period: a camera step "
    "between sweeps holds only part of the sweep)");
  v("reprojection_sigma_px", c.reprojection_sigma_px,
    "> 0: the RANSAC inliers also update the pose through their reprojection error with this sigma (px) before "
    "the sparse-direct update, in the frames reprojection_gate_fraction picks (a hylivo extension); 0: the "
    "paper's method, features only select the patches");
  v("reprojection_gate_fraction", c.reprojection_gate_fraction,
    "the reprojection update runs only in frames where at least this fraction of sparse-direct's candidates failed "
    "its patch gate (its patches are failing: light switches, exposure steps); 0: in every frame");
  v("reprojection_gate_spread", c.reprojection_gate_spread,
    "the reprojection update also runs, on refined tracks, while the robust spread of sparse-direct's candidates' "
    "log brightness ratios to their references, smoothed over reprojection_spread_time_s, reaches this (the light "
    "changed unevenly: a headlamp on raw images); off below 0.75 of it; 0: never by the spread");
  v("reprojection_spread_time_s", c.reprojection_spread_time_s,
    "time constant (s) of the smoothing of the spread reprojection_gate_spread compares");
  v("refine_tracks", c.refine_tracks,
    "refine matched keypoints by aligning the previous image's patch with the current image (detections under "
    "small motion lag towards the previous pixel); the reprojection update then uses the refined tracks only");
  v("refine_min_gradient_dn", c.refine_min_gradient_dn,
    "refine_tracks: a track is refined only where its 9x9 patch's RMS gradient along its weakest direction "
    "reaches this (DN/px)");
  v("fill_from_map", c.fill_from_map,
    "grid cells without an inlier's patch take the sparse-direct candidate found there (a hylivo extension; "
    "false: the paper's method, inliers' patches only)");
  v("cell_choice", c.cell_choice,
    "which inlier a grid cell takes: confidence (the most confident match) or oldest (the map point observed "
    "longest ago: the longest-lived anchor)");
  v("patch_set", c.patch_set,
    "patches of the sparse-direct update: union (sparse-direct's candidates less those whose track RANSAC "
    "rejected, plus the inliers' patches in empty cells) or inliers (the inliers' patches only)");
  v("sd_map_points", c.sd_map_points,
    "patch_set=union: also create sparse-direct's own map points (best Shi-Tomasi LiDAR point per empty cell)");
  v("separate_maps", c.separate_maps,
    "patch_set=union: the keypoints' map points in a visual map of their own (sparse-direct's map and candidates "
    "stay its own); false: one map for both");
  v("reject_outlier_tracks", c.reject_outlier_tracks,
    "patch_set=union: drop sparse-direct candidates whose map point's track is a RANSAC outlier");
  v("union_cell", c.union_cell,
    "patch_set=union, a cell with an inlier's patch and a sparse-direct candidate: sd (the candidate keeps it), "
    "inlier (the inlier replaces it) or both");
  v("inlier_weight", c.inlier_weight, "patch_set=union: a validated patch counts this many times in the update");
  v("union_guard", c.union_guard,
    "patch_set=union: undo an update that jumps or worsens the inliers' reprojection (the inliers-only guard)");
}

}  // namespace hylivo::hybrid
