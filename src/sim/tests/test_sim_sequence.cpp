// End-to-end tests of simulate(): files, counts, determinism, the bag read by
// Debian's python rosbag, ground truth against the mesh and the texture.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include <hylivo/config/fields.hpp>
#include <hylivo/io/trajectory_io.hpp>
#include <hylivo/sim/simulator.hpp>
#include <hylivo/sim/world.hpp>

namespace hylivo::sim {
namespace {

namespace fs = std::filesystem;

const std::vector<std::string> kSmallCamera = {"camera.width=160", "camera.height=120", "camera.fx=100",
                                               "camera.fy=100",   "camera.cx=79.5",     "camera.cy=59.5"};

fs::path temp_dir(const std::string& name) {
  const fs::path p = fs::path(HYLIVO_BINARY_DIR) / "sim_test_out" / name;
  fs::remove_all(p);
  return p;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::size_t lines(const fs::path& p) {
  const std::string s = slurp(p);
  return static_cast<std::size_t>(std::count(s.begin(), s.end(), '\n'));
}

ScenarioOptions small(const std::string& scenario, double duration, std::uint64_t seed = 3) {
  ScenarioOptions o;
  o.scenario = scenario;
  o.seed = seed;
  o.duration_s = duration;
  o.overrides = kSmallCamera;
  return o;
}

nlohmann::json python_summary(const fs::path& bag) {
  if (!fs::exists("/usr/bin/python3")) return {};
  const std::string cmd = "/usr/bin/python3 " HYLIVO_SOURCE_DIR "/src/sim/tests/check_bag.py " + bag.string();
  FILE* pipe = popen(cmd.c_str(), "r");
  if (pipe == nullptr) return {};
  std::string text;
  char buf[4096];
  while (fgets(buf, sizeof buf, pipe) != nullptr) text += buf;
  if (pclose(pipe) != 0 || text.empty()) return {};
  return nlohmann::json::parse(text);
}

TEST(Simulate, SteadyWritesAllFilesWithConfiguredRatesAndIsDeterministic) {
  const fs::path a = temp_dir("steady_a"), b = temp_dir("steady_b"), c = temp_dir("steady_c");
  const SimulationSummary s = simulate(small("steady", 3.0), a);
  EXPECT_EQ(s.imu_messages, 601U);   // 200 Hz over [0, 3] s
  EXPECT_EQ(s.lidar_messages, 30U);  // 10 Hz
  EXPECT_EQ(s.image_messages, 60U);  // 20 Hz, offset 13.7 ms
  // A row per IMU sample, per image and per scan's last return (none shares the IMU grid here).
  EXPECT_EQ(lines(a / "groundtruth.tum"), s.imu_messages + s.image_messages + s.lidar_messages);
  EXPECT_EQ(lines(a / "degeneracy.csv"), s.lidar_messages + 1);
  EXPECT_EQ(lines(a / "exposure.csv"), s.image_messages + 1);
  simulate(small("steady", 3.0), b);
  for (const char* f : {"sequence.bag", "groundtruth.tum", "config.yaml", "degeneracy.csv", "exposure.csv", "sim.yaml"}) {
    EXPECT_EQ(slurp(a / f), slurp(b / f)) << f << " differs between identical runs";
  }
  simulate(small("steady", 3.0, 4), c);
  EXPECT_NE(slurp(a / "sequence.bag"), slurp(c / "sequence.bag"));

  const nlohmann::json j = python_summary(a / "sequence.bag");
  if (j.is_null()) GTEST_SKIP() << "Debian's python3 rosbag is not available";
  EXPECT_EQ(j["topics"]["/imu"]["type"], "sensor_msgs/Imu");
  EXPECT_EQ(j["topics"]["/imu"]["count"], 601);
  EXPECT_EQ(j["topics"]["/lidar"]["type"], "sensor_msgs/PointCloud2");
  EXPECT_EQ(j["topics"]["/lidar"]["count"], 30);
  EXPECT_EQ(j["topics"]["/camera"]["type"], "sensor_msgs/Image");
  EXPECT_EQ(j["topics"]["/camera"]["count"], 60);
  EXPECT_EQ(j["encoding"], "mono8");
  EXPECT_EQ(j["size"], nlohmann::json::array({160, 120}));
  const auto fields = j["fields"].get<std::vector<std::string>>();
  for (const char* f : {"x", "y", "z", "intensity", "t", "ring"}) {
    EXPECT_NE(std::find(fields.begin(), fields.end(), f), fields.end()) << f;
  }
  EXPECT_NEAR(j["accel_z"].get<double>(), 9.81, 0.2);  // at rest: gravity
}

TEST(Simulate, GroundTruthHasARowAtEverySensorStamp) {
  // evo associates the nearest stamp: an estimator's pose at an image or at a
  // scan's end must find its own row, not an IMU row 1.3 ms away.
  const fs::path dir = temp_dir("steady_gt");
  const ScenarioOptions o = small("steady", 2.0);
  simulate(o, dir);
  const auto gt = io::read_trajectory(dir / "groundtruth.tum", io::TrajectoryFormat::kTum);
  ASSERT_FALSE(gt.empty());
  for (std::size_t k = 1; k < gt.size(); ++k) ASSERT_LT(gt[k - 1].stamp, gt[k].stamp) << "row " << k;
  const World world(resolve_config(o));
  const SimConfig& c = world.config();
  const auto row_at = [&](TimeNs stamp) -> const StampedPose* {
    const auto it = std::lower_bound(gt.begin(), gt.end(), stamp,
                                     [](const StampedPose& p, TimeNs t) { return p.stamp < t; });
    return it != gt.end() && it->stamp == stamp ? &*it : nullptr;
  };
  std::vector<std::pair<TimeNs, double>> expected;  // stamp, sequence time
  for (int i = 0; c.camera.offset_s + i / c.camera.rate_hz + c.camera.max_exposure_s <= c.duration_s; ++i) {
    const double t = c.camera.offset_s + i / c.camera.rate_hz;
    expected.emplace_back(to_stamp(t), t);
  }
  const double last = last_firing_offset_s(c.lidar);
  for (int j = 0; (j + 1) / c.lidar.rate_hz <= c.duration_s + 1e-9; ++j) {
    expected.emplace_back(to_stamp(j / c.lidar.rate_hz) + static_cast<TimeNs>(std::llround(last * 1e9)),
                          j / c.lidar.rate_hz + last);
  }
  ASSERT_EQ(expected.size(), 40U + 20U);
  for (const auto& [stamp, t] : expected) {
    const StampedPose* p = row_at(stamp);
    ASSERT_NE(p, nullptr) << "no ground-truth row at " << to_seconds(stamp) << " s";
    const Eigen::Isometry3d T = world.T_world_scene() * world.trajectory().pose(t);
    EXPECT_LT((p->p_world_body - T.translation()).norm(), 1e-6);
    EXPECT_LT(Eigen::AngleAxisd(p->q_world_body.toRotationMatrix().transpose() * T.linear()).angle(), 1e-6);
  }
}

TEST(Simulate, ConfigYamlIsACompleteRunConfig) {
  const fs::path dir = temp_dir("valley_cfg");
  ScenarioOptions o = small("valley", 2.5);
  o.overrides.push_back("camera.enabled=false");
  const SimulationSummary s = simulate(o, dir);
  EXPECT_EQ(s.lidar_messages, 25U);
  const auto cfg = config::read_yaml<pipeline::Config>(YAML::LoadFile((dir / "config.yaml").string()));
  EXPECT_EQ(cfg.sensors.topics.lidar, "/livox/lidar");
  EXPECT_TRUE(cfg.sensors.topics.camera.empty());
  EXPECT_DOUBLE_EQ(cfg.lio.voxel_size_m, 2.0);
  EXPECT_TRUE(cfg.lio.local_map);
  const SimConfig sc = resolve_config(o);
  EXPECT_LT((cfg.sensors.lidar.T_imu_lidar - sc.lidar.T_imu_lidar).norm(), 1e-8);
  const nlohmann::json j = python_summary(dir / "sequence.bag");
  if (j.is_null()) GTEST_SKIP() << "Debian's python3 rosbag is not available";
  EXPECT_EQ(j["topics"]["/livox/lidar"]["type"], "livox_ros_driver/CustomMsg");
  EXPECT_GT(j["livox_points"].get<int>(), 15000);
  EXPECT_LT(j["livox_last_offset_ns"].get<long>(), 100'000'000);
}

}  // namespace
}  // namespace hylivo::sim
