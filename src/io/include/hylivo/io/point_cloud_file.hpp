#pragma once
// Point-cloud files of the map output: binary little-endian PLY (the default)
// and binary PCD (PCL's format, fields x y z rgb intensity). The writer is the
// format's reference layout (PCL, Open3D, CloudCompare and MeshLab read it);
// the reader reads the files hylivo writes (and any binary little-endian
// PLY/PCD with float x y z), for `hylivo map` and the report.
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace hylivo::io {

enum class PointCloudFormat { kPly, kPcd };
constexpr auto enum_names(PointCloudFormat) {
  return std::array{std::pair{PointCloudFormat::kPly, "ply"}, std::pair{PointCloudFormat::kPcd, "pcd"}};
}

/// Points with optional colour, intensity and per-point weight (how many
/// LiDAR returns a map voxel averaged) and views (images that coloured it).
struct PointCloud {
  std::vector<Eigen::Vector3f> xyz;
  std::vector<std::array<std::uint8_t, 3>> rgb;  ///< empty: no colour
  std::vector<float> intensity;                   ///< empty: none
  std::vector<std::uint32_t> weight;              ///< empty: 1 each
  std::vector<std::uint16_t> views;               ///< empty: not recorded
  [[nodiscard]] std::size_t size() const { return xyz.size(); }
  [[nodiscard]] bool has_colour() const { return !rgb.empty(); }
};

/// Writes `cloud` (attribute vectors empty or of the cloud's size) atomically:
/// to `path`.tmp, then renamed. Throws Error(kIo) when it cannot write,
/// kInternal when an attribute vector has the wrong size.
void write_point_cloud(const std::filesystem::path& path, const PointCloud& cloud, PointCloudFormat format);

/// Reads a binary little-endian PLY or binary PCD file (the format from its
/// first line). Throws Error: kFileNotFound, kBadData (not such a file,
/// truncated, no float x y z, an ASCII or big-endian body: re-export it with
/// `hylivo map` or convert it to binary little-endian).
PointCloud read_point_cloud(const std::filesystem::path& path);

/// The format named by a file's extension (.ply / .pcd); throws Error(kUsage) otherwise.
PointCloudFormat point_cloud_format_of(const std::filesystem::path& path);

}  // namespace hylivo::io
