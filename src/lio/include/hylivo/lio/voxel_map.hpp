#pragma once
// Probabilistic voxel map (VoxelMap / FAST-LIVO2, DESIGN.md §4): a hash of
// root voxels, each an octree of up to `max_layer` extra layers. A node fits a
// plane with a 6×6 (normal, centre) covariance once it holds more than
// `plane_min_points` points, refits as points arrive, freezes after
// `max_points_per_node`, and splits into eight children when it is not planar.
// Lookup (`match`) is read-only and safe to call from several threads.
#include <array>
#include <cstdint>
#include <memory>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

#include <hylivo/lio/plane.hpp>

namespace hylivo::lio {

struct VoxelMapOptions {
  double voxel_size = 0.5;
  int max_layer = 2;
  int plane_min_points = 5;
  int max_points_per_node = 50;
  double planarity_threshold = 0.01;
  int refit_every = 5;  ///< refit a growing plane after this many new points
};

struct VoxelKey {
  std::int64_t x = 0, y = 0, z = 0;
  bool operator==(const VoxelKey&) const = default;
};
struct VoxelKeyHash {
  std::size_t operator()(const VoxelKey& k) const noexcept {
    return static_cast<std::size_t>((k.x * 73856093) ^ (k.y * 19349669) ^ (k.z * 83492791));
  }
};

/// The best plane for a point: the one with the highest likelihood among those
/// whose residual lies within `sigma_num` σ and within 3 plane radii.
struct PlaneMatch {
  const Plane* plane = nullptr;
  double distance = 0.0;
  double variance = 0.0;
};

class VoxelMap {
 public:
  explicit VoxelMap(const VoxelMapOptions& options);
  ~VoxelMap();
  VoxelMap(const VoxelMap&) = delete;
  VoxelMap& operator=(const VoxelMap&) = delete;

  /// Adds points (world frame, with world-frame covariance).
  void insert(const std::vector<PointWithCov>& points);
  void insert(const PointWithCov& point);
  /// Finds the plane matching p (world frame, covariance cov); false if none.
  bool match(const Eigen::Vector3d& p, const Eigen::Matrix3d& cov, double sigma_num, PlaneMatch& out) const;
  /// Drops root voxels whose centre is farther than `radius` from `center`.
  std::size_t prune(const Eigen::Vector3d& center, double radius);

  [[nodiscard]] std::size_t root_voxels() const { return roots_.size(); }
  [[nodiscard]] std::size_t plane_count() const;
  [[nodiscard]] VoxelKey key_of(const Eigen::Vector3d& p) const;
  [[nodiscard]] const VoxelMapOptions& options() const { return options_; }

  struct Node;

 private:
  VoxelMapOptions options_;
  std::unordered_map<VoxelKey, std::unique_ptr<Node>, VoxelKeyHash> roots_;
};

}  // namespace hylivo::lio
