#pragma once
// Tuning of the LiDAR-inertial core (YAML section `lio:`). In-class defaults
// are FAST-LIVO2's indoor values (../shared/DESIGN.md §3-4).
#include <hylivo/common/calibration.hpp>

namespace hylivo::lio {

struct LioConfig {
  double blind_m = 0.5;           ///< drop returns closer than this
  double max_range_m = 200.0;     ///< drop returns farther than this
  double downsample_leaf_m = 0.1; ///< voxel-grid leaf for the scan
  int point_stride = 1;           ///< keep every n-th raw point before downsampling
  double voxel_size_m = 0.5;      ///< root voxel edge of the probabilistic map
  int max_layer = 2;              ///< octree sub-layers below the root
  int plane_min_points = 5;       ///< fit a plane once a node holds more points than this
  int max_points_per_node = 50;   ///< freeze a node after this many points
  double plane_threshold = 0.001; ///< smallest eigenvalue bound for a plane (m²; see src/lio/README.md)
  double sigma_num = 3.0;         ///< residual gating in sigmas
  double gate_min_sigma_m = 0.01; ///< lower bound of the σ used for gating (unmodelled prediction/map error)
  double point_variance_scale = 50.0;   ///< multiplies the residual variances in the update weights
  bool scale_by_plane_points = false;   ///< the scale is the number of scan points on the plane (at most the above)
  double map_min_motion_m = 0.05; ///< a scan enters the map only after this much motion since the last one ...
  double map_min_rotation_deg = 0.57;  ///< ... or this much rotation (at rest: the first scan only)
  int max_iterations = 5;         ///< iterated update
  double converge_rot_deg = 0.01; ///< stop when the rotation increment is below this
  double converge_pos_m = 0.0015; ///< ... and the translation increment below this
  int init_imu_samples = 30;      ///< IMU samples averaged for the static initialisation
  bool local_map = false;         ///< sliding local map (aerial / long sequences)
  double local_map_radius_m = 100.0;
  double local_map_recenter_m = 8.0;
  double exposure_noise = 0.01;   ///< random walk of the inverse-exposure state per second
};

template <class V>
void fields(V& v, LioConfig& c) {
  v("blind_m", c.blind_m, "drop returns closer than this (m)");
  v("max_range_m", c.max_range_m, "drop returns farther than this (m)");
  v("downsample_leaf_m", c.downsample_leaf_m, "voxel-grid leaf for the scan (m)");
  v("point_stride", c.point_stride, "keep every n-th raw point");
  v("voxel_size_m", c.voxel_size_m, "root voxel edge of the map (0.5 indoors, 2.0 aerial)");
  v("max_layer", c.max_layer, "octree sub-layers below the root voxel");
  v("plane_min_points", c.plane_min_points, "points before a node fits a plane");
  v("max_points_per_node", c.max_points_per_node, "points after which a node is frozen");
  v("plane_threshold", c.plane_threshold,
    "bound (m²) on the smallest eigenvalue of a node's point covariance for a plane; 0.01 (10 cm thick) took "
    "corners for planes (src/lio/README.md)");
  v("sigma_num", c.sigma_num, "residual gate in sigmas");
  v("gate_min_sigma_m", c.gate_min_sigma_m,
    "lower bound of the residual sigma used for gating (m); covers prediction, undistortion and map errors");
  v("point_variance_scale", c.point_variance_scale,
    "multiplies every point-to-plane residual variance in the update weights (points share plane and "
    "undistortion errors; see src/lio/README.md)");
  v("scale_by_plane_points", c.scale_by_plane_points,
    "scale a point's variance by the number of this scan's points matched to its plane, at most "
    "point_variance_scale (a plane counts as one observation; see src/lio/README.md)");
  v("map_min_motion_m", c.map_min_motion_m,
    "a scan is added to the map only after the sensor moved this far since the last added scan (m) ...");
  v("map_min_rotation_deg", c.map_min_rotation_deg,
    "... or turned this much (deg); 0 and 0: every scan (scans at rest fill the map with the same rings)");
  v("max_iterations", c.max_iterations, "iterations of the iterated update");
  v("converge_rot_deg", c.converge_rot_deg, "rotation increment for convergence (deg)");
  v("converge_pos_m", c.converge_pos_m, "translation increment for convergence (m)");
  v("init_imu_samples", c.init_imu_samples, "IMU samples for static initialisation");
  v("local_map", c.local_map, "keep only a sliding local map");
  v("local_map_radius_m", c.local_map_radius_m, "radius of the local map (m)");
  v("local_map_recenter_m", c.local_map_recenter_m, "re-centre after this travel (m)");
  v("exposure_noise", c.exposure_noise, "random walk of the inverse exposure per second");
}

}  // namespace hylivo::lio
