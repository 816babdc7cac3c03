#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include <hylivo/common/error.hpp>
#include <hylivo/eval/association.hpp>
#include <hylivo/eval/metrics.hpp>

namespace hylivo::eval {
namespace {

StampedPose pose(double t_s, double x, double y, double z, double yaw_deg = 0.0) {
  StampedPose p;
  p.stamp = from_seconds(t_s);
  p.p_world_body = {x, y, z};
  p.q_world_body = Eigen::AngleAxisd(yaw_deg * std::numbers::pi / 180.0, Eigen::Vector3d::UnitZ());
  return p;
}

TEST(Stats, HandComputedEvenCount) {
  const std::vector<double> e{4.0, 1.0, 3.0, 2.0};
  const ErrorStats s = compute_stats(e);
  EXPECT_DOUBLE_EQ(s.rmse, std::sqrt(30.0 / 4.0));
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_DOUBLE_EQ(s.median, 2.5);
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(1.25));
  EXPECT_DOUBLE_EQ(s.min, 1.0);
  EXPECT_DOUBLE_EQ(s.max, 4.0);
  EXPECT_EQ(s.n, 4U);
}

TEST(Stats, OddCountMedianAndEmptyIsError) {
  const std::vector<double> e{3.0, 1.0, 2.0};
  EXPECT_DOUBLE_EQ(compute_stats(e).median, 2.0);
  EXPECT_THROW(compute_stats(std::vector<double>{}), Error);
}

TEST(Association, NearestWithinMaxDtFromTheShorterTrajectory) {
  const std::vector<StampedPose> ref{pose(0.0, 0, 0, 0), pose(1.0, 1, 0, 0), pose(2.0, 2, 0, 0)};
  const std::vector<StampedPose> est{pose(0.005, 10, 0, 0), pose(1.02, 11, 0, 0), pose(1.999, 12, 0, 0),
                                     pose(2.004, 13, 0, 0)};
  const Associated a = associate(ref, est, 0.01);
  ASSERT_EQ(a.ref.size(), 2U);  // ref is shorter: 0 -> 0.005, 1 -> none, 2 -> 1.999
  EXPECT_EQ(a.est[0].p_world_body.x(), 10);
  EXPECT_EQ(a.ref[1].p_world_body.x(), 2);
  EXPECT_EQ(a.est[1].p_world_body.x(), 12);
  EXPECT_THROW(associate(ref, est, 0.0005), Error);
  const std::vector<StampedPose> unsorted{pose(1.0, 0, 0, 0), pose(0.5, 0, 0, 0)};
  EXPECT_THROW(associate(ref, unsorted, 0.01), Error);
}

TEST(Ape, NoAlignmentConstantOffset) {
  std::vector<StampedPose> ref, est;
  for (int i = 0; i < 5; ++i) {
    ref.push_back(pose(i, i, 0, 0));
    est.push_back(pose(i, i, 1, 0, 10.0));
  }
  const ApeResult r = compute_ape(ref, est, {Alignment::kNone, 0.01, -1});
  EXPECT_DOUBLE_EQ(r.stats.rmse, 1.0);
  EXPECT_DOUBLE_EQ(r.stats.std, 0.0);
  EXPECT_EQ(r.stats.n, 5U);
  EXPECT_NEAR(r.yaw_errors_deg[2], 10.0, 1e-12);
}

TEST(Ape, Se3AlignmentRemovesRigidMotionButNotScale) {
  std::vector<StampedPose> ref, est;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Vector3d t(5, -2, 1);
  for (int i = 0; i < 50; ++i) {
    const double s = 0.1 * i;
    ref.push_back(pose(s, std::cos(s), std::sin(2 * s), 0.3 * s, 20 * s));
    StampedPose e = ref.back();
    e.p_world_body = R * e.p_world_body + t;
    e.q_world_body = Eigen::Quaterniond(R * e.q_world_body.toRotationMatrix());
    est.push_back(e);
  }
  const ApeResult r = compute_ape(ref, est);
  EXPECT_LT(r.stats.max, 1e-9);
  EXPECT_LT((r.alignment.R - R.transpose()).norm(), 1e-9);
  EXPECT_LT(std::abs(r.yaw_errors_deg[10]), 1e-7);
  for (auto& e : est) e.p_world_body *= 2.0;
  EXPECT_GT(compute_ape(ref, est).stats.rmse, 0.1);
  EXPECT_LT(compute_ape(ref, est, {Alignment::kSim3, 0.01, -1}).stats.max, 1e-9);
}

TEST(Ape, OriginAlignmentMatchesFirstPose) {
  const std::vector<StampedPose> ref{pose(0, 1, 1, 0, 90), pose(1, 1, 2, 0, 90)};
  const std::vector<StampedPose> est{pose(0, 0, 0, 0), pose(1, 1, 0, 0)};
  const ApeResult r = compute_ape(ref, est, {Alignment::kOrigin, 0.01, -1});
  EXPECT_LT(r.stats.max, 1e-12);
}

TEST(Ape, DegenerateTrajectoryIsAnError) {
  std::vector<StampedPose> line;
  for (int i = 0; i < 5; ++i) line.push_back(pose(i, i, 0, 0));
  EXPECT_THROW(compute_ape(line, line), Error);
}

TEST(Rpe, FramesHandComputed) {
  const std::vector<StampedPose> ref{pose(0, 0, 0, 0), pose(1, 1, 0, 0), pose(2, 2, 0, 0), pose(3, 3, 0, 0)};
  const std::vector<StampedPose> est{pose(0, 0, 0, 0), pose(1, 1, 0, 0), pose(2, 2, 0.1, 0),
                                     pose(3, 3, 0, 0, 10.0)};
  const RpeResult r = compute_rpe(ref, est, {1.0, DeltaUnit::kFrames, 0.01});
  ASSERT_EQ(r.pairs.size(), 3U);
  EXPECT_NEAR(r.translation.rmse, std::sqrt(0.02 / 3.0), 1e-12);
  EXPECT_NEAR(r.translation.max, 0.1, 1e-12);
  EXPECT_NEAR(r.rotation_deg.max, 10.0, 1e-9);
  EXPECT_NEAR(r.rotation_deg.mean, 10.0 / 3.0, 1e-9);
  EXPECT_EQ(compute_rpe(ref, est, {2.0, DeltaUnit::kFrames, 0.01}).pairs.size(), 1U);
  EXPECT_THROW(compute_rpe(ref, est, {1.5, DeltaUnit::kFrames, 0.01}), Error);
}

TEST(Rpe, MetersFollowsEvoPathFilter) {
  std::vector<StampedPose> ref;
  for (int i = 0; i < 7; ++i) ref.push_back(pose(i, 0.4 * i, 0, 0));
  const RpeResult r = compute_rpe(ref, ref, {1.0, DeltaUnit::kMeters, 0.01});
  ASSERT_EQ(r.pairs.size(), 1U);
  EXPECT_EQ(r.pairs[0], (std::pair<std::size_t, std::size_t>{3, 6}));
  EXPECT_NEAR(r.translation.max, 0.0, 1e-12);
  EXPECT_THROW(compute_rpe(ref, ref, {10.0, DeltaUnit::kMeters, 0.01}), Error);
}

TEST(Parse, NamesAndErrors) {
  EXPECT_EQ(parse_alignment("sim3"), Alignment::kSim3);
  EXPECT_EQ(parse_delta_unit("frames"), DeltaUnit::kFrames);
  EXPECT_THROW(parse_alignment("se4"), Error);
  EXPECT_THROW(parse_delta_unit("km"), Error);
}

}  // namespace
}  // namespace hylivo::eval
