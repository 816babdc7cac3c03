#pragma once
// The map of a run (run.map): the registered LiDAR returns of every step,
// accumulated into a voxel grid (one point per voxel of run.map_voxel_m: the
// centroid of its returns and their mean intensity), so that memory follows
// the mapped surface, not the sequence length (run.map_max_points bounds it).
// Colour (run.map: coloured) follows FAST-LIVO2: at each camera step the
// voxels the step's scan touched are projected into the step's image with the
// estimated pose; a voxel hidden behind a nearer one (a z-buffer of the
// touched voxels, each splatted over its projected size) is not coloured; the
// colour is the mean over the images that saw the voxel. Colour is looked up
// once per touched voxel and image, not per return.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <hylivo/common/huge_pages.hpp>
#include <hylivo/io/point_cloud_file.hpp>
#include <hylivo/pipeline/config.hpp>
#include <hylivo/pipeline/output_sink.hpp>

namespace hylivo::vio {
class Camera;
}

namespace hylivo::pipeline {

struct MapStats {
  std::size_t points = 0;           ///< voxels kept
  std::size_t coloured_points = 0;  ///< voxels seen by at least one image
  std::size_t returns = 0;          ///< returns accumulated
  std::size_t dropped_returns = 0;  ///< returns in new voxels past run.map_max_points
  std::size_t images = 0;           ///< images that coloured voxels
  double accumulate_ms = 0.0;       ///< total time in add()
  double memory_mb = 0.0;           ///< the grid's allocated memory
};

class MapBuilder {
 public:
  /// Throws Error(kConfig) for a voxel <= 0 or a bad camera calibration.
  explicit MapBuilder(const Config& config);
  ~MapBuilder();
  MapBuilder(const MapBuilder&) = delete;
  MapBuilder& operator=(const MapBuilder&) = delete;

  /// Accumulates one step's registered returns; colours the touched voxels
  /// from scan.image when the map is coloured.
  void add(const RegisteredScan& scan);
  /// The map as a point cloud: centroids, mean intensity, weight (returns per
  /// voxel), and when coloured, rgb (voxels no image saw: grey from the
  /// intensity) and views (images that coloured the voxel).
  [[nodiscard]] io::PointCloud cloud() const;
  /// The voxels the last add() touched (that step's scan at the map's
  /// resolution), with their colour so far: the live node's registered scan.
  [[nodiscard]] io::PointCloud last_scan() const;
  [[nodiscard]] MapStats stats() const;
  /// True when the map is coloured (run.map: coloured and a camera is used).
  [[nodiscard]] bool coloured() const { return coloured_; }
  [[nodiscard]] double voxel_m() const { return voxel_m_; }
  /// Problems met while mapping (each once), for summary.json.
  [[nodiscard]] const std::vector<std::string>& warnings() const { return warnings_; }

 private:
  struct Voxel {
    std::int64_t key;
    Eigen::Vector3f sum;         ///< of the returns relative to the voxel's corner
    float intensity_sum;
    Eigen::Vector3f colour_sum;  ///< RGB, over the images that saw it
    std::uint32_t count;
    std::uint32_t last_step;
    std::uint16_t views;
  };
  static constexpr std::uint32_t kNone = 0xFFFFFFFFU;
  std::uint32_t find_or_insert(std::int64_t key, std::size_t slot);
  void grow();
  void colour(const RegisteredScan& scan);
  void warn_once(const std::string& message);
  [[nodiscard]] Eigen::Vector3f centroid(const Voxel& v) const;
  /// Appends a voxel to `c` as cloud() writes it (grey from intensity / top where no image saw it).
  void append(io::PointCloud& c, const Voxel& v, float top) const;

  double voxel_m_;
  float inv_voxel_;
  std::size_t max_points_;
  bool coloured_;
  std::unique_ptr<vio::Camera> camera_;  ///< at the images' own size
  Eigen::Matrix4d T_cam_imu_ = Eigen::Matrix4d::Identity();
  std::vector<Voxel, HugePageAllocator<Voxel>> voxels_;
  struct Slot {
    std::int64_t key;
    std::uint32_t index;  ///< voxel index + 1; 0: empty
  };
  std::vector<Slot, HugePageAllocator<Slot>> slots_;  ///< open addressing, linear probing, load <= 1/2
  std::uint32_t step_ = 0;
  std::vector<std::uint32_t> touched_;
  std::vector<float> zbuffer_;
  struct Projected {
    std::uint32_t voxel;
    float u, v, depth;
  };
  std::vector<Projected> projected_;
  MapStats stats_;
  std::vector<std::string> warnings_;
};

/// Merges the points of `in` into voxels of `voxel_m` (weighted centroids,
/// intensities and colours; weights = in.weight or 1): `hylivo map --voxel`.
io::PointCloud downsample(const io::PointCloud& in, double voxel_m);

}  // namespace hylivo::pipeline
