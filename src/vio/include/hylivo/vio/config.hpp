#pragma once
// Tuning of the sparse-direct visual update (YAML section `vio:`), FAST-LIVO2's
// values (../shared/DESIGN.md §5).
#include <string>

namespace hylivo::vio {

struct VioConfig {
  int grid_divisor = 17;              ///< grid cell = image height / this (≈ 30 px at 480)
  int patch_size = 8;                 ///< patch edge in pixels
  int pyramid_levels = 4;             ///< coarse-to-fine levels
  int max_iterations = 5;             ///< per level
  double img_point_cov = 100.0;       ///< photometric measurement noise (FAST-LIVO2's value)
  /// Multiplies img_point_cov in the update. 100 with the illumination normalisation below; without it
  /// (raw images) 1000 was needed: a lamp carried with the camera biased the patches, and a confident
  /// camera followed the light (src/vio/README.md has the measurements).
  double patch_variance_scale = 100.0;
  double outlier_threshold = 1000.0;  ///< reject a point above this squared error per pixel·64
  /// > 0: every image is divided by its local mean over this many pixels (box) before the pyramid: light
  /// that varies slowly across the image or in time (a lamp carried with the camera, a shadow's soft edge,
  /// light falling off with distance, a light switch, the exposure) leaves the texture relative to its
  /// surroundings, and the inverse exposure has little left to follow. 0: off (FAST-LIVO2: raw images).
  int illumination_window_px = 35;
  double occlusion_depth_jump_m = 0.5;
  double visual_voxel_size_m = 0.5;
  int max_observations = 30;          ///< per map point
  double new_obs_distance_m = 0.5;    ///< new observation after this translation...
  double new_obs_angle_rad = 0.3;     ///< ... or this rotation ...
  double new_obs_pixels = 40.0;       ///< ... or this image displacement
  bool exposure_estimation = true;
  /// > 0: before the patch gate the frame's inverse exposure is measured from the candidates' brightness
  /// (median over patches of τ_ref·Σref / Σcur); when it differs from the prediction by more than this many
  /// sigmas, τ jumped (a light switched, the exposure stepped) and is reset to it. 0: never (FAST-LIVO2,
  /// whose τ random walk and gate at the predicted τ reject most patches after a sudden change).
  double exposure_reset_sigma = 0.0;
  /// When the patch gate at the predicted τ would reject more than half of the candidates, measure τ
  /// from their brightness ratios (as exposure_reset_sigma does) and take it if more patches pass there:
  /// the transient a light switch or a burst leaves before the auto exposure catches up. false: FAST-LIVO2.
  bool exposure_reset_on_gate = false;
  /// Brightness steps between consecutive frames: before the patch gate, the median over the map points seen
  /// in both frames of log(mean grey before / now) is the frame's global brightness change; when it exceeds
  /// this ratio (either way) and 4 sigmas of its own spread, τ is multiplied by it (its covariance with it)
  /// and its variance grows by the measurement's: a light switch or an exposure/gain step, which a random
  /// walk does not follow. Frame to frame, a lamp carried with the camera changes the patches' brightness
  /// little, so this does not chase the light a headlamp moves. 0: off (FAST-LIVO2).
  double exposure_step = 1.5;
  /// Brightness model of a patch beyond the global inverse exposure: "global" (FAST-LIVO2), "gain"
  /// (a per-patch gain: the light falling on the surface changed), "affine" (gain and offset) or "ramp"
  /// (affine with the gain varying linearly across the patch: a lamp carried with the camera).
  std::string patch_brightness = "global";
  /// New map points take the LiDAR points moved by the camera update of the frame (their patch is taken at the
  /// camera posterior); false: at the LiDAR posterior, as FAST-LIVO2, which undoes the camera's correction.
  bool anchor_on_camera_pose = true;
  double min_shi_tomasi = 5.0;        ///< new map points need at least this corner score
  int border_px = 8;                  ///< map points closer to the image border are not used
  double normal_refine_radius_m = 0.2;  ///< LiDAR plane point that refines a map point's normal
  double view_score_weight = 1.0;     ///< weight of the viewing-angle score vs NCC (reference patch)
  int max_map_points = 20000;         ///< visual map points kept at most
  double local_map_radius_m = 100.0;  ///< points farther from the current pose are evicted
  int max_unseen_frames = 600;        ///< points not seen for this many frames are evicted
  int evict_every_frames = 10;        ///< run the eviction every n frames
};

template <class V>
void fields(V& v, VioConfig& c) {
  v("grid_divisor", c.grid_divisor, "grid cell size = image height / this");
  v("patch_size", c.patch_size, "patch edge (pixels)");
  v("pyramid_levels", c.pyramid_levels, "pyramid levels (coarse to fine)");
  v("max_iterations", c.max_iterations, "iterations per pyramid level");
  v("img_point_cov", c.img_point_cov, "photometric noise variance");
  v("patch_variance_scale", c.patch_variance_scale,
    "multiplies img_point_cov in the update (the pixels of a patch and its pyramid levels share errors); 100 "
    "with illumination_window_px, 1000 was needed on raw images (src/vio/README.md)");
  v("outlier_threshold", c.outlier_threshold, "patch error rejection threshold (per pixel x 64)");
  v("illumination_window_px", c.illumination_window_px,
    "> 0: divide every image by its local mean over this window before the pyramid (a lamp on the camera, "
    "soft shadows, light switches: brightness-invariant patches); pixels of a 640-wide image, scaled with the "
    "width; 35 measured best of 31-121 (src/vio/README.md); 0: raw images (FAST-LIVO2)");
  v("occlusion_depth_jump_m", c.occlusion_depth_jump_m, "depth jump that marks an occlusion (m)");
  v("visual_voxel_size_m", c.visual_voxel_size_m, "voxel edge of the visual map (m)");
  v("max_observations", c.max_observations, "observations kept per map point");
  v("new_obs_distance_m", c.new_obs_distance_m, "translation for a new observation (m)");
  v("new_obs_angle_rad", c.new_obs_angle_rad, "rotation for a new observation (rad)");
  v("new_obs_pixels", c.new_obs_pixels, "image motion for a new observation (px)");
  v("exposure_estimation", c.exposure_estimation, "estimate the inverse exposure");
  v("exposure_reset_sigma", c.exposure_reset_sigma,
    "> 0: reset the inverse exposure to the candidate patches' brightness ratio (median) before the patch gate "
    "when it differs from the prediction by more than this many sigmas (a sudden change); 0: never (FAST-LIVO2)");
  v("exposure_reset_on_gate", c.exposure_reset_on_gate,
    "when the patch gate at the predicted inverse exposure would reject most patches, re-measure it from the "
    "patches' brightness ratios and keep it if more patches pass (false: FAST-LIVO2)");
  v("exposure_step", c.exposure_step,
    "a global brightness change between consecutive frames above this ratio (measured on the map points seen in "
    "both) multiplies the inverse exposure before the patch gate (a light switch, an exposure step); 0: off");
  v("patch_brightness", c.patch_brightness,
    "brightness of a patch beyond the global exposure: global (FAST-LIVO2), gain (per-patch gain, eliminated) "
    "affine (per-patch gain and offset) or ramp (affine with a linear gain ramp across the patch: a lamp on the "
    "camera); the per-patch parameters are eliminated from the update");
  v("anchor_on_camera_pose", c.anchor_on_camera_pose,
    "new map points take the LiDAR points moved by the frame's camera update (false: at the LiDAR posterior, as "
    "FAST-LIVO2; their patches are then taken at another pose and the next frames undo the camera's correction)");
  v("min_shi_tomasi", c.min_shi_tomasi, "minimum Shi-Tomasi score of a new map point");
  v("border_px", c.border_px, "map points closer to the image border are skipped (px)");
  v("normal_refine_radius_m", c.normal_refine_radius_m, "LiDAR plane point search radius for normal refinement (m)");
  v("view_score_weight", c.view_score_weight, "weight of the viewing-angle score in the reference selection");
  v("max_map_points", c.max_map_points, "visual map points kept at most");
  v("local_map_radius_m", c.local_map_radius_m, "evict map points farther than this from the pose (m)");
  v("max_unseen_frames", c.max_unseen_frames, "evict map points unseen for this many frames");
  v("evict_every_frames", c.evict_every_frames, "frames between evictions");
}

}  // namespace hylivo::vio
