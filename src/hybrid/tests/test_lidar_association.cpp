// The 3x3 keypoint-LiDAR association on a synthetic depth image.
#include <gtest/gtest.h>

#include <hylivo/common/error.hpp>
#include <hylivo/hybrid/lidar_association.hpp>

namespace hylivo::hybrid {
namespace {

constexpr int kW = 64;
constexpr int kH = 48;

/// A sparse "LiDAR" depth image: a point at every 4th pixel in both axes
/// (sub-pixel offset +0.2/-0.1), depth = 5 m + col / 100.
struct SparseDepth {
  std::vector<Eigen::Vector2d> pixels;
  std::vector<double> depth;
};
SparseDepth make_grid() {
  SparseDepth s;
  for (int r = 0; r < kH; r += 4) {
    for (int c = 0; c < kW; c += 4) {
      s.pixels.emplace_back(c + 0.2, r - 0.1);
      s.depth.push_back(5.0 + c / 100.0);
    }
  }
  return s;
}

TEST(LidarAssociation, FindsThePointInTheWindowOrNone) {
  const SparseDepth s = make_grid();
  LidarAssociation assoc;
  assoc.build(kW, kH, s.pixels, s.depth);
  EXPECT_EQ(assoc.projected_count(), static_cast<int>(s.pixels.size()));
  // Keypoint exactly one pixel from a grid point: found, it is that point.
  const int idx = assoc.lookup(9.0, 8.0, 3);
  ASSERT_NE(idx, LidarAssociation::kNone);
  EXPECT_DOUBLE_EQ(s.pixels[static_cast<std::size_t>(idx)].x(), 8.2);
  EXPECT_DOUBLE_EQ(s.pixels[static_cast<std::size_t>(idx)].y(), 7.9);
  // Two pixels away from every point: a 3x3 window holds none, a 5x5 does.
  EXPECT_EQ(assoc.lookup(10.0, 10.0, 3), LidarAssociation::kNone);
  EXPECT_NE(assoc.lookup(10.0, 10.0, 5), LidarAssociation::kNone);
  // Outside the image: none (and no crash at the borders).
  EXPECT_EQ(assoc.lookup(-5.0, 3.0, 3), LidarAssociation::kNone);
  EXPECT_NE(assoc.lookup(0.0, 0.0, 3), LidarAssociation::kNone);
}

TEST(LidarAssociation, TakesTheClosestInTheImage) {
  LidarAssociation assoc;
  const std::vector<Eigen::Vector2d> px = {{10.4, 10.0}, {11.0, 11.0}, {9.0, 9.0}};
  assoc.build(kW, kH, px, {2.0, 3.0, 4.0});
  EXPECT_EQ(assoc.lookup(10.9, 10.8, 3), 1);
  EXPECT_EQ(assoc.lookup(10.2, 10.1, 3), 0);
  EXPECT_EQ(assoc.lookup(9.2, 9.3, 3), 2);
}

TEST(LidarAssociation, TheNearestReturnOwnsAPixel) {
  // An occluded return projecting to the same pixel as a closer one never wins.
  LidarAssociation assoc;
  assoc.build(kW, kH, {{20.1, 20.1}, {19.9, 20.0}, {30.0, 30.0}}, {8.0, 2.0, -1.0});
  EXPECT_EQ(assoc.at(20, 20), 1);
  EXPECT_EQ(assoc.lookup(20.1, 20.1, 3), 1);
  // Behind the camera: ignored.
  EXPECT_EQ(assoc.lookup(30.0, 30.0, 3), LidarAssociation::kNone);
}

TEST(LidarAssociation, RebuildClearsThePreviousFrame) {
  LidarAssociation assoc;
  assoc.build(kW, kH, {{5.0, 5.0}}, {1.0});
  EXPECT_EQ(assoc.lookup(5.0, 5.0, 3), 0);
  assoc.build(kW, kH, {{40.0, 40.0}}, {1.0});
  EXPECT_EQ(assoc.lookup(5.0, 5.0, 3), LidarAssociation::kNone);
  EXPECT_EQ(assoc.lookup(40.0, 40.0, 3), 0);
}

TEST(LidarAssociation, BadInputIsAnError) {
  LidarAssociation assoc;
  EXPECT_THROW(assoc.build(0, kH, {}, {}), Error);
  EXPECT_THROW(assoc.build(kW, kH, {{1.0, 1.0}}, {}), Error);
}

}  // namespace
}  // namespace hylivo::hybrid
