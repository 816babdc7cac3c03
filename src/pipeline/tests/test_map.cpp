// The map of a run: point-cloud files (own reader and Open3D, a Debian
// library), the voxel grid (centroids, bounded memory), colouring with the
// occlusion check, re-voxelisation.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <hylivo/common/error.hpp>
#include <hylivo/io/point_cloud_file.hpp>
#include <hylivo/pipeline/map_builder.hpp>
#include <hylivo/pipeline/map_worker.hpp>

namespace hylivo::pipeline {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::path(HYLIVO_BINARY_DIR) / "map_test_out" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

io::PointCloud sample_cloud() {
  io::PointCloud c;
  for (int i = 0; i < 50; ++i) {
    c.xyz.emplace_back(0.1F * static_cast<float>(i), -2.5F + 0.01F * static_cast<float>(i), 1e3F);
    c.rgb.push_back({static_cast<std::uint8_t>(i), static_cast<std::uint8_t>(200 - i), 7});
    c.intensity.push_back(0.5F * static_cast<float>(i));
    c.weight.push_back(static_cast<std::uint32_t>(i + 1));
    c.views.push_back(static_cast<std::uint16_t>(i % 3));
  }
  return c;
}

void expect_same(const io::PointCloud& a, const io::PointCloud& b) {
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.rgb.size(), b.rgb.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a.xyz[i], b.xyz[i]);
    EXPECT_EQ(a.rgb[i], b.rgb[i]);
    EXPECT_EQ(a.intensity[i], b.intensity[i]);
    EXPECT_EQ(a.weight[i], b.weight[i]);
    EXPECT_EQ(a.views[i], b.views[i]);
  }
}

TEST(PointCloudFile, PlyAndPcdRoundTrip) {
  const fs::path d = temp_dir("roundtrip");
  const io::PointCloud c = sample_cloud();
  for (const auto format : {io::PointCloudFormat::kPly, io::PointCloudFormat::kPcd}) {
    const fs::path f = d / (format == io::PointCloudFormat::kPly ? "a.ply" : "a.pcd");
    io::write_point_cloud(f, c, format);
    EXPECT_FALSE(fs::exists(f.string() + ".tmp"));
    expect_same(c, io::read_point_cloud(f));
  }
  io::PointCloud bare;
  bare.xyz = c.xyz;
  io::write_point_cloud(d / "bare.ply", bare, io::PointCloudFormat::kPly);
  const io::PointCloud back = io::read_point_cloud(d / "bare.ply");
  EXPECT_EQ(back.size(), bare.size());
  EXPECT_FALSE(back.has_colour());
  EXPECT_TRUE(back.intensity.empty());
}

TEST(PointCloudFile, BadFilesAreOneClearError) {
  const fs::path d = temp_dir("bad");
  io::write_point_cloud(d / "a.ply", sample_cloud(), io::PointCloudFormat::kPly);
  fs::resize_file(d / "a.ply", fs::file_size(d / "a.ply") - 10);
  const auto code_of = [](const fs::path& f) {
    try {
      (void)io::read_point_cloud(f);
    } catch (const Error& e) {
      return e.code();
    }
    return ErrorCode::kInternal;
  };
  EXPECT_EQ(code_of(d / "a.ply"), ErrorCode::kBadData);  // truncated
  EXPECT_EQ(code_of(d / "missing.ply"), ErrorCode::kFileNotFound);
  std::ofstream(d / "text.ply") << "hello\n";
  EXPECT_EQ(code_of(d / "text.ply"), ErrorCode::kBadData);
  std::ofstream(d / "ascii.ply") << "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n";
  EXPECT_EQ(code_of(d / "ascii.ply"), ErrorCode::kBadData);
  // A header announcing more points than the file holds is refused before allocating.
  std::ofstream(d / "huge.pcd") << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\n"
                                   "HEIGHT 1\nPOINTS 999999999999\nDATA binary\n";
  EXPECT_EQ(code_of(d / "huge.pcd"), ErrorCode::kBadData);
  EXPECT_THROW((void)io::point_cloud_format_of("map.las"), Error);
}

/// Open3D (Debian's python3-open3d) reads both files hylivo writes.
TEST(PointCloudFile, Open3dReadsPlyAndPcd) {
  ASSERT_EQ(std::system("/usr/bin/python3 -c 'import open3d' >/dev/null 2>&1"), 0)
      << "python3-open3d is needed for this test (Debian package, listed in deps/debian-packages.txt)";
  const fs::path d = temp_dir("open3d");
  const io::PointCloud c = sample_cloud();
  const std::vector<std::string> names = {"a.ply", "a.pcd"};
  std::string cmd = std::string("/usr/bin/python3 ") + HYLIVO_SOURCE_DIR + "/src/pipeline/tests/read_cloud_open3d.py";
  for (const auto& name : names) {
    io::write_point_cloud(d / name, c, io::point_cloud_format_of(name));
    cmd += " " + (d / name).string();
  }
  cmd += " > " + (d / "open3d.json").string();
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream in(d / "open3d.json");
  const nlohmann::json all = nlohmann::json::parse(in);
  ASSERT_EQ(all.size(), names.size());
  for (std::size_t f = 0; f < names.size(); ++f) {
    const nlohmann::json& j = all[f];
    const std::string& name = names[f];
    ASSERT_EQ(j["points"].get<std::size_t>(), c.size()) << name;
    ASSERT_TRUE(j["has_colors"].get<bool>()) << name;
    for (std::size_t i = 0; i < c.size(); ++i) {
      for (int k = 0; k < 3; ++k) {
        EXPECT_FLOAT_EQ(j["xyz"][i][k].get<float>(), c.xyz[i](k)) << name << " point " << i;
        EXPECT_NEAR(j["rgb"][i][k].get<double>() * 255.0, c.rgb[i][static_cast<std::size_t>(k)], 0.01)
            << name << " point " << i;
      }
    }
  }
}

Config map_config(MapMode mode) {
  Config c;
  c.frontend = Frontend::kSd;
  c.run.map = mode;
  c.run.map_voxel_m = 0.1;
  c.sensors.camera.width = 64;
  c.sensors.camera.height = 48;
  c.sensors.camera.fx = c.sensors.camera.fy = 40.0;
  c.sensors.camera.cx = 31.5;
  c.sensors.camera.cy = 23.5;
  return c;  // IMU = LiDAR = camera frame: the camera looks along +z
}

struct Scan {
  std::vector<Eigen::Vector3f> points;
  std::vector<float> intensity;
  RegisteredScan view(const ImageFrame* image = nullptr) const {
    RegisteredScan s;
    s.points_world = &points;
    s.intensity = &intensity;
    s.image = image;
    return s;
  }
};

/// A 2 x 2 m wall at z = depth, sampled every `step` (centred on the optical axis).
void add_wall(Scan& s, float depth, float half, float step, float intensity) {
  for (float x = -half + 0.5F * step; x < half; x += step) {
    for (float y = -half + 0.5F * step; y < half; y += step) {
      s.points.emplace_back(x, y, depth);
      s.intensity.push_back(intensity);
    }
  }
}

TEST(MapBuilder, OnePointPerVoxelAtTheCentroidWhateverTheScanCount) {
  MapBuilder map(map_config(MapMode::kLidar));
  Scan s;
  add_wall(s, 3.05F, 1.0F, 0.025F, 10.F);  // 4 x 4 returns per 0.1 m voxel
  map.add(s.view());
  const double memory_mb = map.stats().memory_mb;
  for (int k = 1; k < 20; ++k) map.add(s.view());  // the same surface seen again does not grow the map
  const io::PointCloud c = map.cloud();
  EXPECT_FALSE(map.coloured());
  EXPECT_FALSE(c.has_colour());
  ASSERT_EQ(c.size(), 400U);
  for (std::size_t i = 0; i < c.size(); ++i) {
    EXPECT_NEAR(c.xyz[i].z(), 3.05F, 1e-4F);
    // The centroid of a voxel's 16 returns is the voxel's centre in x and y.
    EXPECT_NEAR(std::fmod(std::abs(c.xyz[i].x()) + 1e-4F, 0.1F), 0.05F, 1e-3F);
    EXPECT_FLOAT_EQ(c.intensity[i], 10.F);
    EXPECT_EQ(c.weight[i], 16U * 20U);
  }
  EXPECT_EQ(map.stats().returns, s.points.size() * 20);
  EXPECT_EQ(map.stats().memory_mb, memory_mb);
}

TEST(MapBuilder, PointBudgetDropsNewVoxelsWithAWarning) {
  Config cfg = map_config(MapMode::kLidar);
  cfg.run.map_max_points = 100;
  MapBuilder map(cfg);
  Scan s;
  add_wall(s, 2.0F, 1.0F, 0.05F, 1.F);
  map.add(s.view());
  EXPECT_EQ(map.cloud().size(), 100U);
  EXPECT_GT(map.stats().dropped_returns, 0U);
  ASSERT_EQ(map.warnings().size(), 1U);
  EXPECT_NE(map.warnings()[0].find("run.map_max_points"), std::string::npos);
  cfg.run.map_voxel_m = 0.0;
  EXPECT_THROW(MapBuilder{cfg}, Error);
}

TEST(MapBuilder, ColoursVisibleVoxelsFromTheImageAndSkipsHiddenOnes) {
  MapBuilder map(map_config(MapMode::kColoured));
  ASSERT_TRUE(map.coloured());
  Scan s;
  add_wall(s, 4.0F, 2.0F, 0.05F, 50.F);    // far wall
  add_wall(s, 1.0F, 0.2F, 0.025F, 100.F);  // a small near square in front of its centre
  // BGR image: blue channel = column, green = row, red = 77.
  ImageFrame image;
  image.image.create(48, 64, CV_8UC3);
  for (int y = 0; y < 48; ++y) {
    for (int x = 0; x < 64; ++x) image.image.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<std::uint8_t>(3 * x),
                                                                             static_cast<std::uint8_t>(5 * y), 77);
  }
  map.add(s.view(&image));
  const io::PointCloud c = map.cloud();
  ASSERT_TRUE(c.has_colour());
  std::size_t hidden = 0, seen = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const Eigen::Vector3f& p = c.xyz[i];
    const float u = 40.F * p.x() / p.z() + 31.5F, v = 40.F * p.y() / p.z() + 23.5F;
    const bool inside = u >= 0 && v >= 0 && u <= 63 && v <= 47;
    // The near square spans |x|, |y| < 0.2 at 1 m, i.e. |x|, |y| < 0.8 at 4 m.
    const bool behind = p.z() > 2.F && std::abs(p.x()) < 0.7F && std::abs(p.y()) < 0.7F;
    if (!inside) {
      EXPECT_EQ(c.views[i], 0U);
      continue;
    }
    if (behind) {
      EXPECT_EQ(c.views[i], 0U) << "hidden voxel coloured at " << p.transpose();
      ++hidden;
      // Not seen by any image: grey from its intensity (the far wall's 50 is the 99th percentile).
      EXPECT_EQ(c.rgb[i][0], 255);
      EXPECT_EQ(c.rgb[i][1], 255);
      continue;
    }
    if (p.z() > 2.F && std::abs(p.x()) < 0.9F && std::abs(p.y()) < 0.9F) continue;  // the square's rim
    ASSERT_EQ(c.views[i], 1U) << p.transpose();
    ++seen;
    EXPECT_EQ(c.rgb[i][0], 77);
    EXPECT_NEAR(c.rgb[i][1], 5.0 * v, 1.0);
    EXPECT_NEAR(c.rgb[i][2], 3.0 * u, 1.0);
  }
  EXPECT_GT(hidden, 100U);
  EXPECT_GT(seen, 500U);
  EXPECT_EQ(map.stats().images, 1U);

  // An image of the wrong size colours nothing and says so once.
  ImageFrame small;
  small.image = cv::Mat(10, 10, CV_8UC1, cv::Scalar(9));
  map.add(s.view(&small));
  map.add(s.view(&small));
  ASSERT_EQ(map.warnings().size(), 1U);
  EXPECT_NE(map.warnings()[0].find("do not match the camera calibration"), std::string::npos);
}

// On its own thread the map is the same, and each step's voxels come back in order.
TEST(MapWorker, SameMapAsTheBuilderAndEveryScanReported) {
  const Config cfg = map_config(MapMode::kColoured);
  MapBuilder direct(cfg);
  MapWorker worker(cfg);
  std::vector<std::pair<TimeNs, std::size_t>> reported;
  worker.on_scan([&](TimeNs stamp, const MapBuilder& m) { reported.emplace_back(stamp, m.last_scan().size()); });
  ImageFrame image;
  image.image = cv::Mat(48, 64, CV_8UC1, cv::Scalar(90));
  for (int k = 0; k < 30; ++k) {
    Scan s;
    add_wall(s, 2.0F + 0.05F * static_cast<float>(k), 1.0F, 0.05F, static_cast<float>(k));
    RegisteredScan view = s.view(k % 2 == 0 ? &image : nullptr);
    view.stamp = k;
    direct.add(view);
    worker.add(view);  // copies: `s` goes away now
  }
  const io::PointCloud a = direct.cloud(), b = worker.finish().cloud();
  expect_same(a, b);
  ASSERT_EQ(reported.size(), 30U);
  for (std::size_t k = 0; k < reported.size(); ++k) {
    EXPECT_EQ(reported[k].first, static_cast<TimeNs>(k));
    EXPECT_EQ(reported[k].second, 400U);  // 20 x 20 voxels a wall
  }
}

TEST(MapBuilder, DownsampleMergesWithTheWeights) {
  io::PointCloud c;
  c.xyz = {{0.01F, 0.F, 0.F}, {0.09F, 0.F, 0.F}, {0.5F, 0.F, 0.F}};
  c.rgb = {{0, 0, 0}, {200, 100, 40}, {1, 2, 3}};
  c.intensity = {0.F, 4.F, 1.F};
  c.weight = {1, 3, 1};
  const io::PointCloud d = downsample(c, 0.2);
  ASSERT_EQ(d.size(), 2U);
  EXPECT_NEAR(d.xyz[0].x(), (0.01 + 3 * 0.09) / 4, 1e-6);
  EXPECT_EQ(d.weight[0], 4U);
  EXPECT_EQ(d.rgb[0][0], 150);
  EXPECT_FLOAT_EQ(d.intensity[0], 3.F);
  EXPECT_EQ(d.rgb[1][2], 3);
  EXPECT_THROW((void)downsample(c, 0.0), Error);
}

}  // namespace
}  // namespace hylivo::pipeline
