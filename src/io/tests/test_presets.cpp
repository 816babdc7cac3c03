// Every preset in config/ loads with the pipeline's config reader (a renamed
// key breaks this test) and carries the dataset facts of ../shared/DATASETS.md.
#include <filesystem>

#include <gtest/gtest.h>

#include <hylivo/pipeline/config.hpp>

namespace hylivo {
namespace {

pipeline::Config load(const std::string& name) {
  return pipeline::load_config(std::string(HYLIVO_SOURCE_DIR) + "/config/" + name + ".yaml");
}

TEST(Presets, EveryPresetInConfigLoads) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::string(HYLIVO_SOURCE_DIR) + "/config")) {
    if (e.path().extension() != ".yaml") continue;
    SCOPED_TRACE(e.path().string());
    EXPECT_NO_THROW(pipeline::load_config(e.path().string()));
    ++n;
  }
  EXPECT_GE(n, 5);
}

TEST(Presets, NewerCollege) {
  for (const char* name : {"newer_college_quad_hard", "newer_college_maths_hard"}) {
    SCOPED_TRACE(name);
    const auto c = load(name);
    EXPECT_EQ(c.name, name);
    EXPECT_EQ(c.sensors.topics.lidar, "/os_cloud_node/points");
    EXPECT_EQ(c.sensors.topics.imu, "/alphasense_driver_ros/imu");
    EXPECT_EQ(c.sensors.camera.model, CameraModel::kEquidistant);
    EXPECT_EQ(c.sensors.camera.width, 720);
    EXPECT_EQ(c.sensors.camera.height, 540);
    EXPECT_EQ(c.sensors.camera.distortion.size(), 4U);
    EXPECT_DOUBLE_EQ(c.sensors.lidar.T_imu_lidar(1, 1), -1.0);
    EXPECT_DOUBLE_EQ(c.sensors.lidar.T_imu_lidar(0, 3), -0.037);
    EXPECT_DOUBLE_EQ(c.sensors.camera.T_cam_lidar(0, 3), 0.08622284);
  }
  EXPECT_DOUBLE_EQ(load("newer_college_quad_hard").sensors.camera.fx, 352.779);
  EXPECT_DOUBLE_EQ(load("newer_college_maths_hard").sensors.camera.fx, 353.83531);
}

TEST(Presets, SubtMrsCave) {
  const auto c = load("subt_mrs_cave");
  EXPECT_EQ(c.sensors.topics.lidar, "/velodyne_packets");
  EXPECT_EQ(c.sensors.topics.imu, "/imu/data");
  EXPECT_EQ(c.sensors.topics.camera, "/camera_1/image_raw");
  EXPECT_EQ(c.sensors.camera.width, 640);
  EXPECT_DOUBLE_EQ(c.sensors.lidar.T_imu_lidar(0, 3), 0.080);
}

TEST(Presets, MarsLvig) {
  for (const auto& [name, skip] : {std::pair{"mars_lvig_amvalley02", 65.0}, std::pair{"mars_lvig_amvalley03", 68.0}}) {
    SCOPED_TRACE(name);
    const auto c = load(name);
    EXPECT_EQ(c.sensors.imu.accel_unit, AccelUnit::kG);
    EXPECT_DOUBLE_EQ(c.sensors.camera.scale, 0.25);
    EXPECT_EQ(c.sensors.camera.width, 2448);
    EXPECT_DOUBLE_EQ(c.sensors.camera.time_offset_s, -0.1);
    EXPECT_DOUBLE_EQ(c.sensors.camera.initial_exposure_s, 0.0132);
    EXPECT_DOUBLE_EQ(c.sensors.imu.accel_noise, 2.0);
    EXPECT_DOUBLE_EQ(c.sensors.imu.gyro_noise, 0.1);
    EXPECT_DOUBLE_EQ(c.run.start_skip_s, skip);
    EXPECT_DOUBLE_EQ(c.lio.voxel_size_m, 2.0);
    EXPECT_TRUE(c.lio.local_map);
    EXPECT_DOUBLE_EQ(c.vio.img_point_cov, 1000.0);
    EXPECT_DOUBLE_EQ(c.sensors.camera.T_cam_lidar(2, 0), 0.9999620);
    EXPECT_EQ(c.sensors.topics.lidar, "/livox/lidar");
  }
}

}  // namespace
}  // namespace hylivo
