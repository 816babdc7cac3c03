#pragma once
// The complete configuration of one `hylivo run` (one YAML file):
//   sensors:  topics, calibration, noise (hylivo/common/calibration.hpp)
//   frontend: lio | sd | orb_hd | sp_sg | sp_lg | xfeat_mnn | xfeat_lg
//   lio: / vio: / features: / hybrid: / glue: / run:   algorithm tuning per module
#include <array>
#include <string>
#include <utility>

#include <hylivo/common/calibration.hpp>
#include <hylivo/features/config.hpp>
#include <hylivo/glue/config.hpp>
#include <hylivo/hybrid/config.hpp>
#include <hylivo/io/point_cloud_file.hpp>
#include <hylivo/lio/config.hpp>
#include <hylivo/vio/config.hpp>

namespace hylivo::pipeline {

/// The visual front-end configurations compared by the benchmark.
enum class Frontend { kLio, kSd, kOrbHd, kSpSg, kSpLg, kXfeatMnn, kXfeatLg };
constexpr auto enum_names(Frontend) {
  return std::array{std::pair{Frontend::kLio, "lio"},          std::pair{Frontend::kSd, "sd"},
                    std::pair{Frontend::kOrbHd, "orb_hd"},     std::pair{Frontend::kSpSg, "sp_sg"},
                    std::pair{Frontend::kSpLg, "sp_lg"},       std::pair{Frontend::kXfeatMnn, "xfeat_mnn"},
                    std::pair{Frontend::kXfeatLg, "xfeat_lg"}};
}

/// The map a run writes (docs/run_folder.md): none, the LiDAR points with
/// their intensity, or those coloured from the camera images.
enum class MapMode { kNone, kLidar, kColoured };
constexpr auto enum_names(MapMode) {
  return std::array{std::pair{MapMode::kNone, "none"}, std::pair{MapMode::kLidar, "lidar"},
                    std::pair{MapMode::kColoured, "coloured"}};
}

/// Run-level options (YAML section `run:`).
struct RunOptions {
  double start_skip_s = 0.0;  ///< skip this much of the bag's start (e.g. MARS-LVIG hover)
  double duration_s = 0.0;    ///< process at most this long (0: all)
  int threads = 2;            ///< worker threads (TBB)
  bool overlap_extraction = true;  ///< extract image features on a background thread from the image's arrival
  double max_camera_rate_hz = 0.0;  ///< use at most this many images per second (0: every image)
  int reader_threads = 2;           ///< threads reading and decompressing bag chunks ahead (0: on the main thread)
  int reader_window_mb = 128;       ///< decompressed bag data read ahead at most
  MapMode map = MapMode::kColoured;  ///< coloured where a camera is used, else the LiDAR intensity
  double map_voxel_m = 0.1;          ///< one map point per voxel of this edge
  io::PointCloudFormat map_format = io::PointCloudFormat::kPly;
  int map_max_points = 5'000'000;    ///< memory bound of the map (≈ 60 bytes a point)
};
template <class V>
void fields(V& v, RunOptions& c) {
  v("start_skip_s", c.start_skip_s, "skip this many seconds at the start of the bag");
  v("duration_s", c.duration_s, "process at most this many seconds (0: all)");
  v("threads", c.threads, "worker threads");
  v("overlap_extraction", c.overlap_extraction,
    "extract image features on a background thread as soon as the image arrives, overlapping the LiDAR update "
    "and the camera update of the previous image (same result either way)");
  v("max_camera_rate_hz", c.max_camera_rate_hz,
    "use at most this many images per second, e.g. 10 for a learned front-end on a CPU (0: every image)");
  v("reader_threads", c.reader_threads,
    "threads reading and decompressing bag chunks ahead of the estimator (0: on its thread; same messages either "
    "way)");
  v("reader_window_mb", c.reader_window_mb, "decompressed bag data held ahead of the estimator at most (MB)");
  v("map", c.map,
    "map written into the run folder: none, lidar (intensity) or coloured (from the camera images; the "
    "intensity where no camera is used or no image saw a point)");
  v("map_voxel_m", c.map_voxel_m, "map resolution: one point (the centroid of the returns) per voxel of this edge (m)");
  v("map_format", c.map_format, "map file format: ply (binary) or pcd (binary)");
  v("map_max_points", c.map_max_points,
    "most map points kept (bounds the memory, about 60 bytes a point); later voxels are dropped with a warning");
}

struct Config {
  std::string name = "custom";  ///< free text: the sequence / preset name
  SensorConfig sensors;
  Frontend frontend = Frontend::kSd;
  RunOptions run;
  lio::LioConfig lio;
  vio::VioConfig vio;
  features::FeaturesConfig features;
  hybrid::HybridConfig hybrid;
  glue::GlueConfig glue;
};
template <class V>
void fields(V& v, Config& c) {
  v("name", c.name, "name of the sequence or preset");
  v("sensors", c.sensors, "");
  v("frontend", c.frontend, "lio, sd, orb_hd, sp_sg, sp_lg, xfeat_mnn or xfeat_lg");
  v("run", c.run, "");
  v("lio", c.lio, "");
  v("vio", c.vio, "");
  v("features", c.features, "");
  v("hybrid", c.hybrid, "");
  v("glue", c.glue, "");
}

/// Loads a config file with `--set key=value` overrides applied (throws kConfig).
Config load_config(const std::string& path, const std::vector<std::string>& overrides = {});
/// The effective config as YAML (written into every run folder).
std::string config_to_yaml(const Config& config);

}  // namespace hylivo::pipeline
