#pragma once
// Camera images of the LIO test world (hylivo/lio/testing/synthetic_world.hpp):
// the same room and box obstacles, each face textured, so that LIO-only and
// LIO + sparse-direct can be compared end to end on one sequence.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>

#include <opencv2/core/mat.hpp>

#include <hylivo/lio/testing/synthetic_world.hpp>
#include <hylivo/vio/camera.hpp>

#include "synthetic_scene.hpp"

namespace hylivo::vio::testing {

class BoxScene {
 public:
  explicit BoxScene(const lio::testing::WorldOptions& world) : world_(world) {}

  /// Texture intensity seen along the ray (0 when nothing is hit), and the face hit.
  [[nodiscard]] double shade(const Eigen::Vector3d& o, const Eigen::Vector3d& d, int& face_out) const {
    double best = std::numeric_limits<double>::infinity();
    int face = -1;
    Eigen::Vector3d hit;
    exit_room(o, d, best, face);
    for (std::size_t i = 0; i < world_.obstacles.size(); ++i) enter_box(world_.obstacles[i], static_cast<int>(i) + 1, o, d, best, face);
    face_out = face;
    if (face < 0) return 0.0;
    hit = o + best * d;
    const int axis = face % 3;
    const double a = hit((axis + 1) % 3), b = hit((axis + 2) % 3);
    return wall_texture(a + 13.0 * face, b + 7.0 * face);
  }

  /// `face_gain(face)` scales the light of each face (a local illumination change).
  [[nodiscard]] cv::Mat render(const Camera& camera, const Eigen::Matrix3d& R_world_cam,
                               const Eigen::Vector3d& p_world_cam, double gain,
                               const std::function<double(int)>& face_gain = {}) const {
    cv::Mat img(camera.height(), camera.width(), CV_8UC1);
    for (int y = 0; y < camera.height(); ++y) {
      auto* row = img.ptr<std::uint8_t>(y);
      for (int x = 0; x < camera.width(); ++x) {
        int face = -1;
        double v = gain * shade(p_world_cam, R_world_cam * camera.unproject(Eigen::Vector2d(x, y)), face);
        if (face_gain && face >= 0) v *= face_gain(face);
        row[x] = static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
      }
    }
    return img;
  }

 private:
  /// Face id = 3·(box index · 2 + side) + axis (only its residue mod 3 is the axis).
  void exit_room(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double& best, int& face) const {
    const lio::testing::Box& b = world_.room;
    for (int k = 0; k < 3; ++k) {
      if (std::abs(d(k)) < 1e-12) continue;
      const double t = ((d(k) > 0 ? b.max(k) : b.min(k)) - o(k)) / d(k);
      if (t > 1e-6 && t < best) {
        best = t;
        face = 3 * (d(k) > 0 ? 1 : 0) + k;
      }
    }
  }
  void enter_box(const lio::testing::Box& b, int index, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                 double& best, int& face) const {
    double t_in = -std::numeric_limits<double>::infinity(), t_out = std::numeric_limits<double>::infinity();
    int axis_in = -1;
    for (int k = 0; k < 3; ++k) {
      if (std::abs(d(k)) < 1e-12) {
        if (o(k) < b.min(k) || o(k) > b.max(k)) return;
        continue;
      }
      double t0 = (b.min(k) - o(k)) / d(k), t1 = (b.max(k) - o(k)) / d(k);
      if (t0 > t1) std::swap(t0, t1);
      if (t0 > t_in) {
        t_in = t0;
        axis_in = k;
      }
      t_out = std::min(t_out, t1);
    }
    if (axis_in < 0 || t_in > t_out || t_in <= 1e-6 || t_in >= best) return;
    best = t_in;
    face = 3 * (2 * index + (d(axis_in) > 0 ? 0 : 1)) + axis_in;
  }

  lio::testing::WorldOptions world_;
};

}  // namespace hylivo::vio::testing
