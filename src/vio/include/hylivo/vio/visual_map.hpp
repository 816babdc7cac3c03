#pragma once
// The visual map of the sparse-direct update (../shared/DESIGN.md §5): a voxel
// hash of map points, each with a LiDAR position, the normal of its LiDAR
// plane and up to `max_observations` observations. An observation keeps the
// camera pose and inverse exposure of the image it came from and a 16x16
// window around the point at each of the 4 pyramid levels (its centre 8x8 is
// the observation's patch; the border lets the affine warp rotate and scale
// it). Memory is bounded: observations per point are capped and points that
// left the local map or were not seen for long are evicted.
#include <algorithm>
#include <array>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

#include <hylivo/common/types.hpp>
#include <hylivo/vio/image.hpp>

namespace hylivo::vio {

constexpr int kWindowSize = 16;
constexpr int kWindowArea = kWindowSize * kWindowSize;

struct Observation {
  Eigen::Matrix3d R_world_cam = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_world_cam = Eigen::Vector3d::Zero();
  Eigen::Vector2d px = Eigen::Vector2d::Zero();  ///< level-0 pixel of the point
  double inv_exposure = 1.0;
  TimeNs stamp = 0;
  float score = 0.F;                 ///< reference score (NCC + viewing angle)
  std::uint8_t valid_levels = 0;     ///< bit k: window k lies inside the image
  std::array<std::uint8_t, kMaxLevels * kWindowArea> windows{};

  [[nodiscard]] const std::uint8_t* window(int k) const {
    return windows.data() + static_cast<std::size_t>(k) * kWindowArea;
  }
  /// Level-k coordinates of the window's top-left pixel.
  [[nodiscard]] Eigen::Vector2d origin(int k) const;
  [[nodiscard]] bool valid(int k) const { return ((valid_levels >> k) & 1U) != 0; }
  /// The 8x8 patch (level k) centred on the point, as floats.
  void patch(int k, float* out) const;
};

/// An observation of the point at `px` in `pyramid`, taken from camera pose T_world_cam.
Observation make_observation(const ImagePyramid& pyramid, const Eigen::Vector2d& px,
                             const Eigen::Matrix3d& R_world_cam, const Eigen::Vector3d& p_world_cam,
                             double inv_exposure, TimeNs stamp);

struct VisualPoint {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  std::vector<Observation> observations;
  int reference = -1;           ///< index of the reference observation (-1: not scored yet)
  std::int64_t last_seen = 0;   ///< frame counter when it was last used or created
  std::uint64_t voxel = 0;
  float last_mean = 0.F;            ///< mean grey level of its patch in frame `mean_frame` (exposure steps)
  std::int64_t mean_frame = -1;
  bool alive = false;

  /// Stamp of the oldest observation the point keeps (`now` when it has none).
  [[nodiscard]] TimeNs oldest_stamp(TimeNs now) const {
    for (const Observation& o : observations) now = std::min(now, o.stamp);
    return now;
  }
};

class VisualMap {
 public:
  VisualMap(double voxel_size_m, int max_observations, int max_points);

  [[nodiscard]] std::uint64_t key_of(const Eigen::Vector3d& p) const;
  /// Adds a point with its first observation; returns its index.
  int add(const Eigen::Vector3d& position, const Eigen::Vector3d& normal, Observation observation,
          std::int64_t frame);
  /// Appends an observation; when full, the oldest non-reference one is dropped.
  void add_observation(int index, Observation observation);
  /// Point indices of one voxel (nullptr when empty).
  [[nodiscard]] const std::vector<int>* voxel(std::uint64_t key) const;

  [[nodiscard]] VisualPoint& point(int i) { return points_[static_cast<std::size_t>(i)]; }
  [[nodiscard]] const VisualPoint& point(int i) const { return points_[static_cast<std::size_t>(i)]; }
  [[nodiscard]] int size() const { return alive_; }
  [[nodiscard]] int capacity_used() const { return static_cast<int>(points_.size()); }

  /// Drops points farther than `radius_m` from `center`, not seen for more
  /// than `max_unseen_frames` frames, and the least recently seen beyond max_points.
  void evict(const Eigen::Vector3d& center, double radius_m, std::int64_t frame,
             std::int64_t max_unseen_frames);

 private:
  void remove(int index);

  double inv_voxel_;
  int max_observations_;
  int max_points_;
  int alive_ = 0;
  std::vector<VisualPoint> points_;
  std::vector<int> free_;
  std::unordered_map<std::uint64_t, std::vector<int>> voxels_;
};

}  // namespace hylivo::vio
