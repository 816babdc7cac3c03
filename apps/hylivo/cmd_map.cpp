// hylivo map: re-exports the map of a run folder (or a map file), optionally
// coarser (--voxel) and in another format (--format).
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <hylivo/common/error.hpp>
#include <hylivo/config/fields.hpp>
#include <hylivo/io/point_cloud_file.hpp>
#include <hylivo/pipeline/map_builder.hpp>
#include <hylivo/pipeline/run_folder.hpp>

#include "command.hpp"

namespace hylivo::cli {
namespace {

namespace fs = std::filesystem;

struct MapArgs {
  std::string run;
  std::string out;
  double voxel_m = 0.0;
  std::string format;
};

/// The map file of a run folder (map.ply or map.pcd), or `path` itself when it is a file.
fs::path map_of(const fs::path& path) {
  if (fs::is_regular_file(path)) return path;
  if (!fs::is_directory(path)) fail(ErrorCode::kFileNotFound, "run folder or map file '{}' not found", path.string());
  for (const auto format : {io::PointCloudFormat::kPly, io::PointCloudFormat::kPcd}) {
    const fs::path f = path / pipeline::map_file_name(format);
    if (fs::exists(f)) return f;
  }
  fail(ErrorCode::kFileNotFound,
       "'{}' holds no map (map.ply / map.pcd): the run had run.map: none or ended before writing it; run it again "
       "with --set run.map=coloured",
       path.string());
}

/// The voxel of the run's map (summary.json), 0 when unknown.
double run_voxel(const fs::path& run) {
  std::ifstream in(run / "summary.json");
  if (!in) return 0.0;
  const nlohmann::json s = nlohmann::json::parse(in, nullptr, false);
  if (s.is_discarded() || !s.contains("map") || !s["map"].is_object() || !s["map"].contains("voxel_m")) return 0.0;
  return s["map"]["voxel_m"].get<double>();
}

void run(const MapArgs& a) {
  const fs::path in = map_of(a.run);
  const io::PointCloudFormat format = a.format.empty() ? io::point_cloud_format_of(a.out)
                                                       : config::enum_from_name<io::PointCloudFormat>(a.format, "--format");
  io::PointCloud cloud = io::read_point_cloud(in);
  const std::size_t before = cloud.size();
  if (a.voxel_m != 0.0) {
    const double have = fs::is_directory(a.run) ? run_voxel(a.run) : 0.0;
    if (have > 0.0 && a.voxel_m < have * (1.0 - 1e-9)) {
      fail(ErrorCode::kUsage,
           "--voxel {} is finer than the run's map ({} m voxels); run again with --set run.map_voxel_m={} for a "
           "finer map",
           a.voxel_m, have, a.voxel_m);
    }
    cloud = pipeline::downsample(cloud, a.voxel_m);
  }
  io::write_point_cloud(a.out, cloud, format);
  fmt::print("hylivo map: {} -> {} ({} of {} points{}, {})\n", in.string(), a.out, cloud.size(), before,
             cloud.has_colour() ? ", coloured" : "", config::enum_name(format));
}

void setup(CLI::App& app) {
  auto a = std::make_shared<MapArgs>();
  app.add_option("run", a->run, "run folder (with map.ply / map.pcd) or a map file")->required();
  app.add_option("--out,-o", a->out, "file to write (.ply or .pcd, or say --format)")->required();
  app.add_option("--voxel", a->voxel_m, "merge the points into voxels of this edge (m; not finer than the run's)");
  app.add_option("--format", a->format, "ply or pcd (default: from the --out extension)");
  app.callback([a] { run(*a); });
}

const bool registered =
    register_command({"map", "re-export a run's map (PLY / PCD), optionally coarser", 25, &setup});

}  // namespace
}  // namespace hylivo::cli
