#pragma once
// The camera step of the estimator. The LIO core calls it at each camera time,
// after the LiDAR update at the same stamp, with the LiDAR posterior as prior.
// Implementations: sparse-direct (vio::SparseDirectUpdater) and the hybrid
// module (hybrid::HybridUpdater); chosen by name in pipeline/frontends.
#include <vector>

#include <Eigen/Core>

#include <hylivo/common/frame_stats.hpp>
#include <hylivo/common/types.hpp>
#include <hylivo/lio/state.hpp>

namespace hylivo::lio {

class VoxelMap;  // probabilistic voxel map (hylivo/lio/voxel_map.hpp)

/// What the LiDAR step of the same stamp leaves for the camera step.
struct LidarFrameContext {
  TimeNs stamp = 0;
  /// Undistorted, downsampled scan points at `stamp`, in the world frame
  /// (posterior pose), and for each: whether it matched a plane, and that
  /// plane's unit normal in the world frame (zero if none).
  const std::vector<Eigen::Vector3d>* points_world = nullptr;
  const std::vector<Eigen::Vector3d>* normals_world = nullptr;
  const std::vector<unsigned char>* on_plane = nullptr;
  const VoxelMap* map = nullptr;
};

class VisualUpdater {
 public:
  virtual ~VisualUpdater() = default;
  /// Starts the work that needs only the image (feature extraction) on a
  /// background thread, so that it overlaps what the caller does until
  /// update() of that image: reading input, the LiDAR update, update() of
  /// earlier images. Call it in stamp order. Returns false if nothing was
  /// started (nothing to do, or too many images ahead). update() gives the
  /// same result whether or not it ran.
  virtual bool prefetch(const ImageFrame& /*image*/) { return false; }
  /// Runs the camera update on `state` in place and fills its stats columns.
  virtual void update(const ImageFrame& image, const LidarFrameContext& lidar, State& state,
                      FrameStats& stats) = 0;
};

}  // namespace hylivo::lio
