#pragma once
// A textured box room rendered through a hylivo::vio::Camera: the test and
// benchmark scene of the sparse-direct update. Each wall carries smooth
// multi-octave value noise (no periodic ambiguity); the "LiDAR" returns are
// ray casts on a pixel grid, with the wall normals as plane normals.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include <hylivo/lio/state.hpp>
#include <hylivo/vio/camera.hpp>

namespace hylivo::vio::testing {

/// IMU (x forward, y left, z up) → camera (x right, y down, z forward).
inline Eigen::Matrix3d R_cam_imu() {
  Eigen::Matrix3d R;
  R << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  return R;
}

inline SensorConfig scene_sensors(int width = 640, int height = 480) {
  SensorConfig s;
  s.camera.width = width;
  s.camera.height = height;
  s.camera.fx = s.camera.fy = 0.625 * width;
  s.camera.cx = 0.5 * width - 0.5;
  s.camera.cy = 0.5 * height - 0.5;
  s.camera.T_cam_lidar.topLeftCorner<3, 3>() = R_cam_imu();
  s.camera.T_cam_lidar.topRightCorner<3, 1>() = Eigen::Vector3d(0.02, -0.05, 0.03);
  return s;
}

inline double lattice(std::int64_t i, std::int64_t j) {
  std::uint64_t h = static_cast<std::uint64_t>(i) * 0x9E3779B97F4A7C15ULL ^
                    (static_cast<std::uint64_t>(j) + 0x632BE59BD9B4E019ULL) * 0xC2B2AE3D27D4EB4FULL;
  h ^= h >> 29U;
  h *= 0xBF58476D1CE4E5B9ULL;
  h ^= h >> 32U;
  return static_cast<double>(h & 0xFFFFU) / 32767.5 - 1.0;
}

/// Smooth value noise in [-1, 1].
inline double value_noise(double x, double y) {
  const double fx = std::floor(x), fy = std::floor(y);
  const auto i = static_cast<std::int64_t>(fx), j = static_cast<std::int64_t>(fy);
  auto smooth = [](double t) { return t * t * (3.0 - 2.0 * t); };
  const double sx = smooth(x - fx), sy = smooth(y - fy);
  const double a = lattice(i, j) + sx * (lattice(i + 1, j) - lattice(i, j));
  const double b = lattice(i, j + 1) + sx * (lattice(i + 1, j + 1) - lattice(i, j + 1));
  return a + sy * (b - a);
}

/// Multi-octave wall texture (≈ 18..238) at surface coordinates (a, b) in metres.
inline double wall_texture(double a, double b) {
  return 128.0 + 55.0 * value_noise(a / 0.6, b / 0.6) + 35.0 * value_noise(a / 0.2, b / 0.2) +
         20.0 * value_noise(a / 0.08, b / 0.08);
}

struct Plane {
  Eigen::Vector3d n;  ///< unit normal (pointing into the room)
  double d;           ///< n·x + d = 0
  Eigen::Vector3d u, v;  ///< texture axes
};

class Room {
 public:
  Room() {
    const double hx = 6.0, hy = 4.0, z0 = 0.0, z1 = 3.0;
    add({1, 0, 0}, hx, {0, 1, 0}, {0, 0, 1});
    add({-1, 0, 0}, hx, {0, 1, 0}, {0, 0, 1});
    add({0, 1, 0}, hy, {1, 0, 0}, {0, 0, 1});
    add({0, -1, 0}, hy, {1, 0, 0}, {0, 0, 1});
    add({0, 0, 1}, -z0, {1, 0, 0}, {0, 1, 0});
    add({0, 0, -1}, z1, {1, 0, 0}, {0, 1, 0});
  }

  /// Nearest wall hit by the ray o + t·dir (t > 0); false when none.
  bool cast(const Eigen::Vector3d& o, const Eigen::Vector3d& dir, Eigen::Vector3d& hit, int& plane) const {
    double best = std::numeric_limits<double>::infinity();
    plane = -1;
    for (int i = 0; i < static_cast<int>(planes_.size()); ++i) {
      const Plane& p = planes_[static_cast<std::size_t>(i)];
      const double den = p.n.dot(dir);
      if (den > -1e-9) continue;  // walls face the inside
      const double t = -(p.n.dot(o) + p.d) / den;
      if (t > 1e-6 && t < best) {
        best = t;
        plane = i;
      }
    }
    if (plane < 0) return false;
    hit = o + best * dir;
    return true;
  }

  [[nodiscard]] const Plane& plane(int i) const { return planes_[static_cast<std::size_t>(i)]; }

  /// Texture intensity (≈ 30..225) at a point of wall `i`.
  [[nodiscard]] double texture(int i, const Eigen::Vector3d& x) const {
    const Plane& p = plane(i);
    return wall_texture(p.u.dot(x) + 17.0 * i, p.v.dot(x) + 5.0 * i);
  }

  /// Renders the mono image seen from T_world_cam with a photometric gain.
  [[nodiscard]] cv::Mat render(const Camera& camera, const Eigen::Matrix3d& R_world_cam,
                               const Eigen::Vector3d& p_world_cam, double gain) const {
    cv::Mat img(camera.height(), camera.width(), CV_8UC1);
    for (int y = 0; y < camera.height(); ++y) {
      auto* row = img.ptr<std::uint8_t>(y);
      for (int x = 0; x < camera.width(); ++x) {
        const Eigen::Vector3d dir = R_world_cam * camera.unproject(Eigen::Vector2d(x, y));
        Eigen::Vector3d hit;
        int plane = -1;
        double value = 0.0;
        if (cast(p_world_cam, dir, hit, plane)) value = gain * texture(plane, hit);
        row[x] = static_cast<std::uint8_t>(std::clamp(std::lround(value), 0L, 255L));
      }
    }
    return img;
  }

  /// LiDAR-like returns: one ray per `stride` pixels, with the wall normals.
  void scan(const Camera& camera, const Eigen::Matrix3d& R_world_cam, const Eigen::Vector3d& p_world_cam,
            int stride, std::vector<Eigen::Vector3d>& points, std::vector<Eigen::Vector3d>& normals,
            std::vector<unsigned char>& on_plane) const {
    points.clear();
    normals.clear();
    on_plane.clear();
    for (int y = stride / 2; y < camera.height(); y += stride) {
      for (int x = stride / 2 + (y / stride) % 2 * (stride / 3); x < camera.width(); x += stride) {
        Eigen::Vector3d hit;
        int plane = -1;
        if (!cast(p_world_cam, R_world_cam * camera.unproject(Eigen::Vector2d(x, y)), hit, plane)) continue;
        points.push_back(hit);
        normals.push_back(this->plane(plane).n);
        on_plane.push_back(1);
      }
    }
  }

 private:
  void add(const Eigen::Vector3d& n, double d, const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
    planes_.push_back({n, d, u, v});
  }
  std::vector<Plane> planes_;
};

/// Camera pose of an IMU pose, for the scene_sensors() extrinsics.
inline void camera_of(const SensorConfig& s, const lio::State& x, Eigen::Matrix3d& R_world_cam,
                      Eigen::Vector3d& p_world_cam) {
  const Eigen::Matrix4d T_cam_imu = s.camera.T_cam_lidar * s.lidar.T_imu_lidar.inverse();
  const Eigen::Matrix3d R_ci = T_cam_imu.topLeftCorner<3, 3>();
  const Eigen::Vector3d t_ci = T_cam_imu.topRightCorner<3, 1>();
  R_world_cam = x.R_world_imu * R_ci.transpose();
  p_world_cam = x.p_world_imu - R_world_cam * t_ci;
}

}  // namespace hylivo::vio::testing
