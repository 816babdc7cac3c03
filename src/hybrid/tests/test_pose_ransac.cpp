// RANSAC 2D-3D validation: injected wrong correspondences are rejected
// (precision / recall against the known labels), under a slightly wrong
// predicted pose, deterministically.
#include <random>

#include <gtest/gtest.h>

#include <hylivo/common/error.hpp>
#include <hylivo/common/so3.hpp>
#include <hylivo/hybrid/pose_ransac.hpp>

namespace hylivo::hybrid {
namespace {

constexpr double kF = 400.0;

struct Synthetic {
  CameraPose truth;
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector2d> normalized;
  std::vector<unsigned char> is_outlier;
};

/// n points 2-12 m in front of the camera, a fraction of them with their
/// keypoint moved 15-80 px away (wrong matches), the rest with 0.5 px noise.
Synthetic make_set(int n, double outlier_fraction, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.5 / kF);
  Synthetic s;
  s.truth.R_cam_world = so3::exp(Eigen::Vector3d(0.1, -0.2, 0.05));
  s.truth.t_cam_world = Eigen::Vector3d(0.3, -0.1, 0.5);
  for (int i = 0; i < n; ++i) {
    const double depth = 2.0 + 5.0 * (u(rng) + 1.0);
    const Eigen::Vector3d pc(u(rng) * 0.7 * depth, u(rng) * 0.5 * depth, depth);
    const Eigen::Vector3d pw = s.truth.R_cam_world.transpose() * (pc - s.truth.t_cam_world);
    Eigen::Vector2d obs(pc.x() / pc.z() + noise(rng), pc.y() / pc.z() + noise(rng));
    const bool outlier = (u(rng) + 1.0) * 0.5 < outlier_fraction;
    if (outlier) {
      const double r = (15.0 + 65.0 * (u(rng) + 1.0) * 0.5) / kF;
      const double a = 3.14159265 * u(rng);
      obs += r * Eigen::Vector2d(std::cos(a), std::sin(a));
    }
    s.points.push_back(pw);
    s.normalized.push_back(obs);
    s.is_outlier.push_back(outlier ? 1 : 0);
  }
  return s;
}

PoseRansacOptions options() {
  PoseRansacOptions o;
  o.fx = kF;
  o.fy = kF;
  o.threshold_px = 4.0;
  o.max_iterations = 200;
  return o;
}

CameraPose perturbed(const CameraPose& truth, const Eigen::Vector3d& rot, const Eigen::Vector3d& shift) {
  CameraPose p = truth;
  p.R_cam_world = so3::exp(rot) * truth.R_cam_world;
  p.t_cam_world = truth.t_cam_world + shift;
  return p;
}

struct Scores {
  double precision = 0.0;
  double recall = 0.0;
};

Scores evaluate(const Synthetic& s, const std::vector<unsigned char>& inlier) {
  int tp = 0, fp = 0, fn = 0;
  for (std::size_t i = 0; i < inlier.size(); ++i) {
    const bool truth_inlier = s.is_outlier[i] == 0;
    if (inlier[i] != 0 && truth_inlier) ++tp;
    if (inlier[i] != 0 && !truth_inlier) ++fp;
    if (inlier[i] == 0 && truth_inlier) ++fn;
  }
  return {tp + fp > 0 ? static_cast<double>(tp) / (tp + fp) : 0.0,
          tp + fn > 0 ? static_cast<double>(tp) / (tp + fn) : 0.0};
}

TEST(PoseRansac, RejectsInjectedOutliersUnderAGoodPrediction) {
  const Synthetic s = make_set(300, 0.4, 1);
  PoseRansac ransac(options());
  std::vector<unsigned char> inlier;
  const auto predicted = perturbed(s.truth, Eigen::Vector3d(0.002, -0.001, 0.001), Eigen::Vector3d(0.01, 0.0, -0.01));
  const PoseRansacResult r = ransac.run(predicted, s.points, s.normalized, inlier);
  const Scores sc = evaluate(s, inlier);
  EXPECT_GE(sc.precision, 0.98);
  EXPECT_GE(sc.recall, 0.95);
  EXPECT_LT(r.inlier_rms_px, 1.5);
}

TEST(PoseRansac, RecoversWhenThePredictionIsOffByMoreThanTheThreshold) {
  // 8 cm along the optical axis and 0.6 deg: under the raw prediction many
  // true matches exceed 4 px; the bounded hypotheses find them again.
  const Synthetic s = make_set(300, 0.3, 2);
  PoseRansac ransac(options());
  std::vector<unsigned char> raw;
  const auto predicted = perturbed(s.truth, Eigen::Vector3d(0.0, 0.010, 0.0), Eigen::Vector3d(0.08, 0.0, 0.08));
  int raw_inliers = 0;
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    raw_inliers += ransac.squared_error(predicted, s.points[i], s.normalized[i]) <= 16.0 ? 1 : 0;
  }
  const PoseRansacResult r = ransac.run(predicted, s.points, s.normalized, raw);
  const Scores sc = evaluate(s, raw);
  EXPECT_FALSE(r.prediction_best);
  EXPECT_GT(r.inliers, raw_inliers);
  EXPECT_GE(sc.precision, 0.97);
  EXPECT_GE(sc.recall, 0.93);
  const Eigen::Vector3d c_est = -r.pose.R_cam_world.transpose() * r.pose.t_cam_world;
  const Eigen::Vector3d c_true = -s.truth.R_cam_world.transpose() * s.truth.t_cam_world;
  EXPECT_LT((c_est - c_true).norm(), 0.03);
}

TEST(PoseRansac, BoundedCorrectionRefusesAFarPose) {
  // All keypoints agree with a pose 1 m away: the hypotheses cannot move
  // the prediction that far, so (almost) nothing is accepted.
  const Synthetic s = make_set(100, 0.0, 3);
  PoseRansac ransac(options());
  std::vector<unsigned char> inlier;
  const auto predicted = perturbed(s.truth, Eigen::Vector3d::Zero(), Eigen::Vector3d(1.0, 0.0, 0.0));
  const PoseRansacResult r = ransac.run(predicted, s.points, s.normalized, inlier);
  EXPECT_LT(r.inliers, 10);
}

TEST(PoseRansac, IsDeterministic) {
  const Synthetic s = make_set(200, 0.5, 4);
  PoseRansac ransac(options());
  std::vector<unsigned char> a;
  std::vector<unsigned char> b;
  const auto predicted = perturbed(s.truth, Eigen::Vector3d(0.0, 0.01, 0.0), Eigen::Vector3d(0.05, 0.0, 0.0));
  const auto ra = ransac.run(predicted, s.points, s.normalized, a);
  const auto rb = ransac.run(predicted, s.points, s.normalized, b);
  EXPECT_EQ(a, b);
  EXPECT_EQ(ra.hypotheses, rb.hypotheses);
  EXPECT_TRUE(ra.pose.t_cam_world.isApprox(rb.pose.t_cam_world, 0.0));
}

TEST(PoseRansac, FewCorrespondencesUseThePredictionOnly) {
  const Synthetic s = make_set(2, 0.0, 5);
  PoseRansac ransac(options());
  std::vector<unsigned char> inlier;
  const auto r = ransac.run(s.truth, s.points, s.normalized, inlier);
  EXPECT_EQ(r.hypotheses, 1);
  EXPECT_EQ(r.inliers, 2);
  EXPECT_EQ(inlier.size(), 2U);
}

TEST(PoseRansac, PointsBehindTheCameraAreOutliers) {
  PoseRansac ransac(options());
  const CameraPose identity;
  EXPECT_TRUE(std::isinf(ransac.squared_error(identity, Eigen::Vector3d(0, 0, -2), Eigen::Vector2d::Zero())));
}

TEST(PoseRansac, MismatchedInputsAreAnError) {
  PoseRansac ransac(options());
  std::vector<unsigned char> inlier;
  EXPECT_THROW(ransac.run(CameraPose{}, {Eigen::Vector3d(0, 0, 1)}, {}, inlier), Error);
}

TEST(PoseRansac, IterationCountFollowsTheInlierRatio) {
  EXPECT_EQ(ransac_iterations_needed(1.0, 0.999, 100), 1);
  EXPECT_EQ(ransac_iterations_needed(0.0, 0.999, 100), 100);
  const int half = ransac_iterations_needed(0.5, 0.99, 1000);
  EXPECT_EQ(half, 35);  // log(0.01) / log(1 - 0.125) = 34.5
}

}  // namespace
}  // namespace hylivo::hybrid
