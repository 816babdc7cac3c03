#pragma once
// Scan preparation for the LiDAR update (DESIGN.md §4): range filtering,
// undistortion to the update time with the IMU-propagated poses and per-point
// times, voxel-grid downsampling, and per-point covariance from range and
// bearing noise. All functions reuse their output buffers.
#include <vector>

#include <Eigen/Core>

#include <hylivo/common/types.hpp>
#include <hylivo/lio/imu_propagation.hpp>
#include <hylivo/lio/manifold.hpp>

namespace hylivo::lio {

/// One raw return in the LiDAR frame with its absolute time.
struct RawPoint {
  Eigen::Vector3f p = Eigen::Vector3f::Zero();
  TimeNs t = 0;
};

/// Keeps every `stride`-th return within [blind, max_range].
void filter_range(const std::vector<RawPoint>& in, double blind_m, double max_range_m, int stride,
                  std::vector<RawPoint>& out);

/// Pose of the IMU in the world at time t, integrated from the last propagated
/// pose at or before t (constant rate and world acceleration in between).
Se3 imu_pose_at(const std::vector<ImuPose>& poses, TimeNs t);

/// Moves each point to where it would have been measured at the time of
/// `poses.back()` (the update time), in the LiDAR frame:
///   p_end = T_il⁻¹ T_w_end⁻¹ T_w_i(t) T_il p.
void undistort(const std::vector<RawPoint>& in, const std::vector<ImuPose>& poses, const Se3& T_imu_lidar,
               std::vector<Eigen::Vector3d>& out);

/// Voxel-grid downsampling: one point per occupied leaf, the centroid.
/// Deterministic (output in first-seen order).
class VoxelDownsampler {
 public:
  void run(const std::vector<Eigen::Vector3d>& in, double leaf_m, std::vector<Eigen::Vector3d>& out);

 private:
  struct Cell {
    Eigen::Vector3d sum;
    int count;
  };
  /// Open-addressing table leaf key → cell index (linear probing), kept
  /// between scans so that a scan allocates nothing once it has grown.
  struct Slot {
    std::int64_t key;
    int cell;  ///< −1: empty
  };
  std::vector<Slot> table_;
  std::vector<Cell> cells_;
};

/// Covariance of a point measured at `p` (sensor frame) with range noise σ_r
/// (m) and bearing noise σ_b (rad) on the two directions normal to the ray.
Eigen::Matrix3d point_covariance(const Eigen::Vector3d& p, double range_sigma, double bearing_sigma);
/// The same with sin σ_b given (a scan's points share it: no sine per point).
Eigen::Matrix3d point_covariance_sin(const Eigen::Vector3d& p, double range_sigma, double sin_bearing_sigma);

}  // namespace hylivo::lio
