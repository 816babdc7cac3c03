#pragma once
// Tuning of the sparse-direct visual update (YAML section `vio:`), FAST-LIVO2's
// values (../shared/DESIGN.md §5).
namespace hylivo::vio {

struct VioConfig {
  int grid_divisor = 17;              ///< grid cell = image height / this (≈ 30 px at 480)
  int patch_size = 8;                 ///< patch edge in pixels
  int pyramid_levels = 4;             ///< coarse-to-fine levels
  int max_iterations = 5;             ///< per level
  double img_point_cov = 100.0;       ///< photometric measurement noise
  double outlier_threshold = 1000.0;  ///< reject a point above this squared error per pixel·64
  double occlusion_depth_jump_m = 0.5;
  double visual_voxel_size_m = 0.5;
  int max_observations = 30;          ///< per map point
  double new_obs_distance_m = 0.5;    ///< new observation after this translation...
  double new_obs_angle_rad = 0.3;     ///< ... or this rotation ...
  double new_obs_pixels = 40.0;       ///< ... or this image displacement
  bool exposure_estimation = true;
};

template <class V>
void fields(V& v, VioConfig& c) {
  v("grid_divisor", c.grid_divisor, "grid cell size = image height / this");
  v("patch_size", c.patch_size, "patch edge (pixels)");
  v("pyramid_levels", c.pyramid_levels, "pyramid levels (coarse to fine)");
  v("max_iterations", c.max_iterations, "iterations per pyramid level");
  v("img_point_cov", c.img_point_cov, "photometric noise variance");
  v("outlier_threshold", c.outlier_threshold, "patch error rejection threshold (per pixel x 64)");
  v("occlusion_depth_jump_m", c.occlusion_depth_jump_m, "depth jump that marks an occlusion (m)");
  v("visual_voxel_size_m", c.visual_voxel_size_m, "voxel edge of the visual map (m)");
  v("max_observations", c.max_observations, "observations kept per map point");
  v("new_obs_distance_m", c.new_obs_distance_m, "translation for a new observation (m)");
  v("new_obs_angle_rad", c.new_obs_angle_rad, "rotation for a new observation (rad)");
  v("new_obs_pixels", c.new_obs_pixels, "image motion for a new observation (px)");
  v("exposure_estimation", c.exposure_estimation, "estimate the inverse exposure");
}

}  // namespace hylivo::vio
