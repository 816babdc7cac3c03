// The map of a simulated run against the simulator's own world: its points lie
// on the mesh (distance to the nearest triangle), and its colours follow the
// rendered texture (albedo × irradiance of the simulator's light model at the
// point, up to the camera's gain).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <numeric>
#include <random>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <hylivo/config/fields.hpp>
#include <hylivo/eval/metrics.hpp>
#include <hylivo/io/sensor_stream.hpp>
#include <hylivo/io/trajectory_io.hpp>
#include <hylivo/pipeline/map_builder.hpp>
#include <hylivo/pipeline/odometry.hpp>
#include <hylivo/sim/simulator.hpp>
#include <hylivo/sim/world.hpp>

namespace hylivo::pipeline {
namespace {

namespace fs = std::filesystem;

/// Closest point to p on triangle abc (Ericson, Real-Time Collision Detection 5.1.5).
Eigen::Vector3d closest_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                    const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

struct Nearest {
  Eigen::Vector3d point;
  std::size_t triangle = 0;
  double distance = 1e9;
};

Nearest nearest_on_mesh(const sim::Mesh& m, const Eigen::Vector3d& p) {
  Nearest best;
  for (std::size_t i = 0; i < m.triangles.size(); ++i) {
    const auto& t = m.triangles[i];
    const Eigen::Vector3d q = closest_on_triangle(p, m.vertices[t[0]].cast<double>(), m.vertices[t[1]].cast<double>(),
                                                  m.vertices[t[2]].cast<double>());
    const double d = (q - p).norm();
    if (d < best.distance) best = {q, i, d};
  }
  return best;
}

/// Collects the map and the trajectory of a run in memory.
class MapSink final : public OutputSink {
 public:
  explicit MapSink(const Config& c) : map(c) {}
  void on_pose(const StampedPose& pose) override { poses.push_back(pose); }
  void on_frame(const FrameStats& /*stats*/) override {}
  [[nodiscard]] bool wants_scans() const override { return true; }
  void on_scan(const RegisteredScan& scan) override { map.add(scan); }
  MapBuilder map;
  std::vector<StampedPose> poses;
};

double pearson(const std::vector<double>& a, const std::vector<double>& b) {
  const double n = static_cast<double>(a.size());
  const double ma = std::accumulate(a.begin(), a.end(), 0.0) / n, mb = std::accumulate(b.begin(), b.end(), 0.0) / n;
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb), saa += (a[i] - ma) * (a[i] - ma), sbb += (b[i] - mb) * (b[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

/// Colour error of the map against the expected pixel value k · albedo · irradiance (k fitted by least squares).
struct ColourError {
  double rms = 0.0, relative = 0.0, correlation = 0.0;
};
ColourError colour_error(const std::vector<double>& measured, const std::vector<double>& expected) {
  double num = 0, den = 0;
  for (std::size_t i = 0; i < measured.size(); ++i) num += measured[i] * expected[i], den += expected[i] * expected[i];
  const double k = num / den;
  double sq = 0, mean = 0;
  for (std::size_t i = 0; i < measured.size(); ++i) {
    sq += (measured[i] - k * expected[i]) * (measured[i] - k * expected[i]);
    mean += measured[i];
  }
  ColourError e;
  e.rms = std::sqrt(sq / static_cast<double>(measured.size()));
  e.relative = e.rms / (mean / static_cast<double>(measured.size()));
  e.correlation = pearson(measured, expected);
  return e;
}

TEST(MapSim, SteadyMapLiesOnTheMeshAndFollowsTheTexture) {
  const fs::path dir = fs::path(HYLIVO_BINARY_DIR) / "map_test_out" / "steady";
  fs::remove_all(dir);
  sim::ScenarioOptions o;
  o.scenario = "steady";
  // HYLIVO_MAP_TEST_DURATION_S measures a longer run (e.g. 60 s, the target's) with the same test.
  const char* duration = std::getenv("HYLIVO_MAP_TEST_DURATION_S");
  o.duration_s = duration != nullptr ? std::atof(duration) : 8.0;
  o.overrides = {"camera.encoding=bgr8"};
  sim::simulate(o, dir);
  const sim::World world(sim::resolve_config(o));
  Config cfg = config::read_yaml<Config>(YAML::LoadFile((dir / "config.yaml").string()));
  cfg.frontend = Frontend::kSd;
  cfg.run.map = MapMode::kColoured;
  MapSink sink(cfg);
  {
    Odometry odometry(cfg, sink);
    io::StreamOptions so;
    io::SensorStream stream({dir / "sequence.bag"}, cfg.sensors, so);
    io::SensorMessage m;
    while (stream.next(m)) odometry.push(m);
    odometry.finish();
  }
  const auto gt = io::read_trajectory(dir / "groundtruth.tum", io::TrajectoryFormat::kTum);
  const eval::ApeResult ape = eval::compute_ape(gt, sink.poses);
  const io::PointCloud cloud = sink.map.cloud();
  ASSERT_GT(cloud.size(), 5000U);
  ASSERT_TRUE(cloud.has_colour());

  // Map (estimator world) -> ground-truth world (the APE alignment) -> scene frame of the mesh.
  const Eigen::Isometry3d T_scene_world = world.T_world_scene().inverse();
  const sim::Mesh& mesh = world.scenario().mesh;
  const sim::LightState light = world.illumination().at(1.0, Eigen::Isometry3d::Identity());
  std::vector<double> dist, measured, expected;
  const std::size_t stride = std::max<std::size_t>(1, cloud.size() / 1500);
  for (std::size_t i = 0; i < cloud.size(); i += stride) {
    dist.push_back(nearest_on_mesh(mesh, T_scene_world * ape.alignment.apply(cloud.xyz[i].cast<double>())).distance);
  }
  const std::size_t coloured = sink.map.stats().coloured_points;
  const std::size_t colour_stride = std::max<std::size_t>(1, coloured / 1000);
  for (std::size_t i = 0, k = 0; i < cloud.size(); ++i) {
    if (cloud.views[i] == 0 || k++ % colour_stride != 0) continue;
    const Eigen::Vector3d p = T_scene_world * ape.alignment.apply(cloud.xyz[i].cast<double>());
    const Nearest n = nearest_on_mesh(mesh, p);
    if (n.distance > 0.05) continue;  // colour where the point is on a surface
    const auto& t = mesh.triangles[n.triangle];
    Eigen::Vector3f normal = (mesh.vertices[t[1]] - mesh.vertices[t[0]]).cross(mesh.vertices[t[2]] - mesh.vertices[t[0]]).normalized();
    // Facing the walker: the normal points to the side of the nearest ground-truth position.
    double best = 1e18;
    Eigen::Vector3d viewer = Eigen::Vector3d::Zero();
    for (std::size_t k = 0; k < gt.size(); k += 20) {
      const Eigen::Vector3d v = T_scene_world * gt[k].p_world_body;
      if ((v - p).squaredNorm() < best) best = (v - p).squaredNorm(), viewer = v;
    }
    if (normal.cast<double>().dot(viewer - n.point) < 0) normal = -normal;
    const Eigen::Vector3f q = n.point.cast<float>();
    const float e = world.illumination().irradiance(light, q, normal);
    const Eigen::Vector3f albedo =
        world.texture().albedo(mesh.materials[mesh.material[n.triangle]], q, normal, static_cast<float>(cfg.run.map_voxel_m));
    for (int c = 0; c < 3; ++c) {
      measured.push_back(cloud.rgb[i][static_cast<std::size_t>(c)]);
      expected.push_back(e * albedo(c));
    }
  }
  std::sort(dist.begin(), dist.end());
  const double median = dist[dist.size() / 2];
  const ColourError ce = colour_error(measured, expected);
  std::vector<double> shuffled = expected;
  std::mt19937 rng(7);
  std::shuffle(shuffled.begin(), shuffled.end(), rng);
  const ColourError control = colour_error(measured, shuffled);
  std::printf("map: %zu points (%zu coloured), APE rmse %.4f m; distance to the mesh: median %.4f m, p90 %.4f m "
              "(%zu points); colour vs texture: rms %.1f levels (%.0f %% of the mean), correlation %.3f "
              "(shuffled: %.3f, %zu channel samples)\n",
              cloud.size(), sink.map.stats().coloured_points, ape.stats.rmse, median, dist[dist.size() * 9 / 10],
              dist.size(), ce.rms, 100.0 * ce.relative, ce.correlation, control.correlation, measured.size());
  EXPECT_LE(median, 0.02);
  // The camera sees ahead only (60 deg of the LiDAR's 360): a part of the map is coloured.
  EXPECT_GT(coloured, cloud.size() / 5);
  ASSERT_GT(measured.size(), 3 * 800U);
  EXPECT_GT(ce.correlation, 0.8);
  EXPECT_LT(std::abs(control.correlation), 0.2);  // the measure tells a wrong colour
}

}  // namespace
}  // namespace hylivo::pipeline
