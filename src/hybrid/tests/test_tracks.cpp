#include <gtest/gtest.h>

#include <hylivo/common/error.hpp>
#include <hylivo/hybrid/tracks.hpp>

namespace hylivo::hybrid {
namespace {

TrackedFrame previous_frame() {
  TrackedFrame f;
  f.features.keypoints.resize(5);
  f.reset_associations();
  f.map_point[0] = 100;
  f.map_point[2] = 102;
  f.map_point[3] = 103;
  return f;
}

TEST(Tracks, OnlyMatchesOfTrackedKeypointsBecomeCorrespondences) {
  const TrackedFrame prev = previous_frame();
  EXPECT_EQ(prev.tracked_count(), 3);
  std::vector<Correspondence> out;
  correspondences_from_matches({{0, 4, 0.9F}, {1, 0, 0.9F}, {2, 1, 0.8F}, {4, 2, 0.7F}}, prev, 6, out);
  ASSERT_EQ(out.size(), 2U);
  EXPECT_EQ(out[0].keypoint, 1);
  EXPECT_EQ(out[0].map_point, 102);
  EXPECT_EQ(out[1].keypoint, 4);
  EXPECT_EQ(out[1].map_point, 100);
  EXPECT_EQ(out[0].previous, 2);  // the matched keypoint of the previous frame (track refinement starts there)
  EXPECT_EQ(out[1].previous, 0);
}

TEST(Tracks, OneCorrespondencePerKeypointAndPerMapPoint) {
  TrackedFrame prev = previous_frame();
  prev.map_point[4] = 100;  // two previous keypoints carry the same map point
  std::vector<Correspondence> out;
  // keypoint 1 matched twice (to 102 and 103): the confident one wins;
  // map point 100 reached twice: the confident one wins.
  correspondences_from_matches({{2, 1, 0.5F}, {3, 1, 0.9F}, {0, 2, 0.3F}, {4, 3, 0.6F}}, prev, 4, out);
  ASSERT_EQ(out.size(), 2U);
  EXPECT_EQ(out[0].keypoint, 1);
  EXPECT_EQ(out[0].map_point, 103);
  EXPECT_EQ(out[1].keypoint, 3);
  EXPECT_EQ(out[1].map_point, 100);
}

TEST(Tracks, IndicesOutsideTheFramesAreAnError) {
  const TrackedFrame prev = previous_frame();
  std::vector<Correspondence> out;
  EXPECT_THROW(correspondences_from_matches({{5, 0, 1.0F}}, prev, 3, out), Error);
  EXPECT_THROW(correspondences_from_matches({{0, 3, 1.0F}}, prev, 3, out), Error);
}

}  // namespace
}  // namespace hylivo::hybrid
