// The per-frame hot path (retrieve + photometric update) allocates nothing
// once the buffers are warm.
#include <atomic>
#include <cstdlib>
#include <new>

#include <gtest/gtest.h>

#include <hylivo/vio/sparse_direct.hpp>

#include "synthetic_scene.hpp"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t /*n*/) noexcept { std::free(p); }

namespace hylivo::vio {
namespace {

TEST(SparseDirectHotPath, RetrieveAndUpdateDoNotAllocate) {
  const SensorConfig sensors = testing::scene_sensors();
  const Camera camera(sensors.camera);
  const testing::Room room;
  SparseDirectUpdater sd(sensors, VioConfig{});
  std::vector<Eigen::Vector3d> points, normals;
  std::vector<unsigned char> on_plane;
  lio::LidarFrameContext lidar;
  lidar.points_world = &points;
  lidar.normals_world = &normals;
  lidar.on_plane = &on_plane;
  FrameStats stats;
  long allocations = -1;
  for (int k = 0; k < 3; ++k) {
    lio::State truth;
    truth.p_world_imu = Eigen::Vector3d(0.05 * k, 0.0, 1.5);
    truth.P = lio::StateMatrix::Identity() * 1e-4;
    Eigen::Matrix3d R;
    Eigen::Vector3d p;
    testing::camera_of(sensors, truth, R, p);
    ImageFrame image;
    image.stamp = k * 100'000'000LL;
    image.image = room.render(camera, R, p, 1.0);
    room.scan(camera, R, p, 12, points, normals, on_plane);
    lio::State x = truth;
    x.p_world_imu.x() += 0.02;
    if (k < 2) {
      sd.update(image, lidar, x, stats);
      continue;
    }
    sd.begin_frame(image);
    g_allocations = 0;
    g_counting = true;
    const std::span<const PatchTarget> targets = sd.retrieve(lidar, x);
    const SparseDirectResult r = sd.update_on(targets, x);
    g_counting = false;
    allocations = g_allocations;
    EXPECT_GT(targets.size(), 100U);
    EXPECT_TRUE(r.updated);
  }
  EXPECT_EQ(allocations, 0);
}

}  // namespace
}  // namespace hylivo::vio
