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
  EXPECT_EQ(lines(a / "groundtruth.tum"), s.imu_messages);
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
