#pragma once
// A small synthetic recording (IMU 200 Hz, Ouster-style cloud 10 Hz, mono
// camera 20 Hz) written with BagWriter, shared by the stream tests.
#include <filesystem>
#include <functional>
#include <vector>

#include <opencv2/core.hpp>

#include <hylivo/common/calibration.hpp>
#include <hylivo/io/bag_writer.hpp>

namespace hylivo::io::test {

constexpr TimeNs kT0 = 1'600'000'000LL * kNsPerSec;

inline ImuSample imu_at(int i) {
  const double t = 0.005 * i;
  return {kT0 + static_cast<TimeNs>(i) * 5'000'000, {0.1 * t, -0.2, 0.01 * i}, {0.5, -0.25 * t, 9.81}};
}

inline std::vector<LidarPoint> cloud_at(int k) {
  std::vector<LidarPoint> pts;
  for (int i = 0; i < 32; ++i) {
    pts.push_back({static_cast<float>(k) + 0.25F * static_cast<float>(i), 1.0F, -0.5F, static_cast<float>(i),
                   i * 3'000'000, static_cast<std::uint16_t>(i % 8)});
  }
  return pts;
}

inline cv::Mat image_at(int k) { return cv::Mat(30, 40, CV_8UC1, cv::Scalar(10 + k)); }

struct Recording {
  double seconds = 1.0;
  int first_imu = 0;
  /// Called per message before writing; return false to drop it (to build bad bags).
  std::function<bool(const char* kind, int index)> keep = [](const char*, int) { return true; };
};

/// Writes the recording: imu /imu, cloud /os_cloud_node/points, image /cam0.
inline void write_recording(const std::filesystem::path& path, Compression c, const Recording& r = {}) {
  BagWriter w(path, c, 16 * 1024);
  const int n_imu = static_cast<int>(r.seconds * 200);
  for (int i = r.first_imu; i < r.first_imu + n_imu; ++i) {
    if (r.keep("imu", i)) w.write_imu("/imu", imu_at(i));
    if (i % 20 == 0 && r.keep("lidar", i / 20)) {
      w.write_pointcloud2("/os_cloud_node/points", imu_at(i).stamp + 1'000'000, cloud_at(i / 20));
    }
    if (i % 10 == 0 && r.keep("camera", i / 10)) {
      w.write_image("/cam0", imu_at(i).stamp + 2'000'000, image_at(i / 10));
    }
  }
  w.close();
}

inline SensorConfig recording_sensors() {
  SensorConfig s;
  s.topics = {"/imu", "/os_cloud_node/points", "/cam0"};
  s.camera.width = 40;
  s.camera.height = 30;
  return s;
}

}  // namespace hylivo::io::test
