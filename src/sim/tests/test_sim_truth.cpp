// Ground-truth consistency: LiDAR points read back from the bag (hylivo's own
// reader) and transformed with groundtruth.tum lie on the mesh; a world point
// projected with the ground truth into two images lands on the same texture.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <hylivo/config/fields.hpp>
#include <hylivo/io/sensor_stream.hpp>
#include <hylivo/io/trajectory_io.hpp>
#include <hylivo/sim/simulator.hpp>
#include <hylivo/sim/world.hpp>

namespace hylivo::sim {
namespace {

namespace fs = std::filesystem;

/// Distance from p to triangle abc (Ericson, Real-Time Collision Detection 5.1.5).
double point_triangle_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                               const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return ap.norm();
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return bp.norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + d1 / (d1 - d3) * ab)).norm();
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return cp.norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + d2 / (d2 - d6) * ac)).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return (p - (b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b))).norm();
  const double denom = 1.0 / (va + vb + vc);
  return (p - (a + ab * (vb * denom) + ac * (vc * denom))).norm();
}

double mesh_distance(const Mesh& m, const Eigen::Vector3d& p) {
  double best = 1e9;
  for (const auto& t : m.triangles) {
    best = std::min(best, point_triangle_distance(p, m.vertices[t[0]].cast<double>(), m.vertices[t[1]].cast<double>(),
                                                  m.vertices[t[2]].cast<double>()));
  }
  return best;
}

/// Linear / slerp interpolation of a TUM trajectory.
Eigen::Isometry3d interpolate(const std::vector<StampedPose>& gt, TimeNs t) {
  const auto it = std::lower_bound(gt.begin(), gt.end(), t, [](const StampedPose& p, TimeNs s) { return p.stamp < s; });
  const StampedPose& b = it == gt.end() ? gt.back() : *it;
  const StampedPose& a = it == gt.begin() ? b : *(it - 1);
  const double u = b.stamp == a.stamp ? 0.0 : static_cast<double>(t - a.stamp) / static_cast<double>(b.stamp - a.stamp);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = a.q_world_body.slerp(u, b.q_world_body).toRotationMatrix();
  T.translation() = (1 - u) * a.p_world_body + u * b.p_world_body;
  return T;
}

TEST(Truth, LidarPointsFromTheBagLieOnTheMesh) {
  const fs::path dir = fs::path(HYLIVO_BINARY_DIR) / "sim_test_out" / "truth_lidar";
  fs::remove_all(dir);
  ScenarioOptions o;
  o.scenario = "steady";
  o.duration_s = 4.0;
  o.overrides = {"camera.enabled=false"};
  simulate(o, dir);
  const World world(resolve_config(o));
  const auto run = config::read_yaml<pipeline::Config>(YAML::LoadFile((dir / "config.yaml").string()));
  const auto gt = io::read_trajectory(dir / "groundtruth.tum", io::TrajectoryFormat::kTum);
  Eigen::Isometry3d T_imu_lidar;
  T_imu_lidar.matrix() = run.sensors.lidar.T_imu_lidar;
  io::SensorStream stream({dir / "sequence.bag"}, run.sensors);
  io::SensorMessage msg;
  std::vector<double> dist;
  int scans = 0;
  while (stream.next(msg)) {
    const auto* scan = std::get_if<LidarScan>(&msg);
    if (scan == nullptr || ++scans != 35) continue;  // a scan while walking
    for (std::size_t i = 0; i < scan->points.size(); i += 97) {
      const LidarPoint& p = scan->points[i];
      const Eigen::Isometry3d T = interpolate(gt, scan->stamp + p.offset_ns) * T_imu_lidar;
      const Eigen::Vector3d pw = world.T_world_scene().inverse() * (T * Eigen::Vector3d(p.x, p.y, p.z));
      dist.push_back(mesh_distance(world.scenario().mesh, pw));
    }
  }
  ASSERT_GT(dist.size(), 200U);
  std::sort(dist.begin(), dist.end());
  const double sigma = world.config().lidar.range_noise_m;
  const double median = dist[dist.size() / 2];
  std::printf("LiDAR-to-mesh distance: median %.4f m, p95 %.4f m (range noise %.3f m, %zu points)\n", median,
              dist[dist.size() * 95 / 100], sigma, dist.size());
  EXPECT_GT(median, 0.3 * sigma);  // |N(0, sigma)| has median 0.674 sigma
  EXPECT_LT(median, 1.2 * sigma);
  EXPECT_LT(dist[dist.size() * 95 / 100], 3.5 * sigma);
}

double ncc(const cv::Mat& a, const cv::Mat& b, const Eigen::Vector2i& pa, const Eigen::Vector2i& pb, int r) {
  double sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0;
  const int n = (2 * r + 1) * (2 * r + 1);
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      const double va = a.at<std::uint8_t>(pa.y() + dy, pa.x() + dx), vb = b.at<std::uint8_t>(pb.y() + dy, pb.x() + dx);
      sa += va, sb += vb, saa += va * va, sbb += vb * vb, sab += va * vb;
    }
  }
  const double cov = sab - sa * sb / n, var = (saa - sa * sa / n) * (sbb - sb * sb / n);
  return var > 1e-9 ? cov / std::sqrt(var) : 0.0;
}

TEST(Truth, WorldPointsProjectOntoTheSameTextureInTwoImages) {
  ScenarioOptions o;
  o.scenario = "steady";
  o.duration_s = 5.0;
  World world(resolve_config(o));
  const Trajectory& tr = world.trajectory();
  CameraSimulator& cam = world.camera();
  const double ta = 3.0, tb = 3.3;
  const ExposureState ex{world.config().camera.exposure_s, 1.0};
  const cv::Mat A = cam.render(0, ta, ex, tr).image.clone();
  const cv::Mat B = cam.render(1, tb, ex, tr).image.clone();
  const Eigen::Isometry3d Ta = tr.pose(ta) * world.T_imu_cam(), Tb = tr.pose(tb) * world.T_imu_cam();
  const int r = 6;
  std::vector<double> same, shifted;
  for (int y = 40; y < A.rows - 40; y += 30) {
    for (int x = 40; x < A.cols - 40; x += 30) {
      Ray ray;
      ray.origin = Ta.translation().cast<float>();
      ray.dir = (Ta.linear() * cam.projection().unproject({x, y})).cast<float>();
      const Hit h = world.caster().intersect(ray);
      if (!h.valid()) continue;
      const Eigen::Vector3d X = (ray.origin + h.t * ray.dir).cast<double>();
      const auto px = cam.projection().project(Tb.inverse() * X);
      if (!px || px->x() < r + 20 || px->y() < r + 1 || px->x() > B.cols - r - 21 || px->y() > B.rows - r - 2) continue;
      Ray back;  // visible from B?
      back.origin = Tb.translation().cast<float>();
      back.dir = (X.cast<float>() - back.origin).normalized();
      if (std::abs(world.caster().intersect(back).t - (X.cast<float>() - back.origin).norm()) > 0.02F) continue;
      const Eigen::Vector2i pb(static_cast<int>(std::lround(px->x())), static_cast<int>(std::lround(px->y())));
      same.push_back(ncc(A, B, {x, y}, pb, r));
      shifted.push_back(ncc(A, B, {x, y}, pb + Eigen::Vector2i(15, 0), r));
    }
  }
  ASSERT_GT(same.size(), 50U);
  std::sort(same.begin(), same.end());
  std::sort(shifted.begin(), shifted.end());
  std::printf("patch NCC median: same point %.3f, 15 px off %.3f (%zu points)\n", same[same.size() / 2],
              shifted[shifted.size() / 2], same.size());
  EXPECT_GT(same[same.size() / 2], 0.8);
  EXPECT_LT(shifted[shifted.size() / 2], 0.6);  // the test can tell a wrong correspondence
}

}  // namespace
}  // namespace hylivo::sim
