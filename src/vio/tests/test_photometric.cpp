// The photometric model's analytic Jacobians against numeric differentiation,
// and the moment-based normal equations against the stacked Jacobian.
#include <algorithm>

#include <gtest/gtest.h>

#include <hylivo/lio/iterated_update.hpp>
#include <hylivo/vio/photometric.hpp>
#include <hylivo/vio/warp.hpp>

#include "synthetic_scene.hpp"

namespace hylivo::vio {
namespace {

struct Fixture {
  SensorConfig sensors = testing::scene_sensors();
  Camera camera{sensors.camera};
  testing::Room room;
  ImagePyramid pyramid;
  CameraExtrinsics extrinsics;
  lio::State x;
  std::vector<PatchTarget> targets;

  Fixture() {
    x.p_world_imu = Eigen::Vector3d(-1.0, 0.5, 1.4);
    x.R_world_imu = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                    Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY()).toRotationMatrix();
    x.inv_exposure = 1.1;
    extrinsics.R_cam_imu = sensors.camera.T_cam_lidar.topLeftCorner<3, 3>();
    extrinsics.t_cam_imu = sensors.camera.T_cam_lidar.topRightCorner<3, 1>();
    Eigen::Matrix3d R_wc;
    Eigen::Vector3d p_wc;
    testing::camera_of(sensors, x, R_wc, p_wc);
    pyramid.build(room.render(camera, R_wc, p_wc, 1.0), 4);
    for (const Eigen::Vector2d& px : {Eigen::Vector2d(320, 240), Eigen::Vector2d(150, 100), Eigen::Vector2d(500, 380)}) {
      Eigen::Vector3d hit;
      int plane = -1;
      if (!room.cast(p_wc, R_wc * camera.unproject(px), hit, plane)) continue;
      PatchTarget t;
      t.point = static_cast<int>(targets.size());
      t.p_world = hit;
      t.inv_exposure_ref = 0.9;
      t.valid_levels = 0xF;
      for (std::size_t i = 0; i < t.ref_patch.size(); ++i) t.ref_patch[i] = static_cast<float>(60 + (i * 37) % 120);
      targets.push_back(t);
    }
  }
};

/// Analytic and central-difference Jacobians (64x7) of one patch at `level`.
void jacobians(const Fixture& f, const ImagePyramid& pyramid, const PatchTarget& t, int level, double step_px,
               Eigen::Matrix<double, kPatchArea, 7>& J, Eigen::Matrix<double, kPatchArea, 7>& Jn) {
  Eigen::Matrix<double, kPatchArea, 1> r;
  ASSERT_TRUE(patch_residuals(f.camera, pyramid, f.extrinsics, t, level, f.x, r, J));
  const int index[7] = {lio::kRot, lio::kRot + 1, lio::kRot + 2, lio::kPos, lio::kPos + 1, lio::kPos + 2, lio::kExp};
  for (int k = 0; k < 7; ++k) {
    // About `step_px` pixels of motion at the level (depth ≈ 3-6 m, f = 400 px).
    const double h = k < 6 ? (k < 3 ? 2.5e-3 : 1e-2) * step_px * std::ldexp(1.0, level) : 1e-3;
    lio::StateVector d = lio::StateVector::Zero();
    d(index[k]) = h;
    Eigen::Matrix<double, kPatchArea, 1> rp, rm;
    Eigen::Matrix<double, kPatchArea, 7> unused;
    ASSERT_TRUE(patch_residuals(f.camera, pyramid, f.extrinsics, t, level, lio::boxplus(f.x, d), rp, unused));
    ASSERT_TRUE(patch_residuals(f.camera, pyramid, f.extrinsics, t, level, lio::boxplus(f.x, -d), rm, unused));
    Jn.col(k) = (rp - rm) / (2.0 * h);
  }
}

// On an intensity ramp I = 128 + u + v (exact through bilinear sampling, central
// differences and the pyramid), the analytic chain must match to float round-off.
TEST(Photometric, JacobianMatchesNumericDifferentiationOnARamp) {
  const Fixture f;
  cv::Mat ramp(480, 640, CV_8UC1);
  for (int v = 0; v < ramp.rows; ++v) {
    for (int u = 0; u < ramp.cols; ++u) ramp.at<std::uint8_t>(v, u) = static_cast<std::uint8_t>(std::clamp(128 + (u - 320) + (v - 240), 0, 255));
  }
  ImagePyramid pyramid;
  pyramid.build(ramp, 4);
  Eigen::Matrix3d R_wc;
  Eigen::Vector3d p_wc;
  testing::camera_of(f.sensors, f.x, R_wc, p_wc);
  for (const Eigen::Vector3d& p_cam : {Eigen::Vector3d(0.1, -0.05, 3.0), Eigen::Vector3d(-0.2, 0.15, 5.0)}) {
    PatchTarget t = f.targets.front();
    t.p_world = R_wc * p_cam + p_wc;
    for (int level = 0; level < 4; ++level) {
      Eigen::Matrix<double, kPatchArea, 7> J, Jn;
      jacobians(f, pyramid, t, level, 0.05, J, Jn);
      EXPECT_LT((J - Jn).norm(), 1e-3 * J.norm()) << "level " << level << "\n" << J.topRows<2>() << "\n" << Jn.topRows<2>();
    }
  }
}

// On the textured walls the central-difference image gradient is an
// approximation of the true one: agreement within 12 % at full resolution.
TEST(Photometric, JacobianMatchesNumericDifferentiationOnTexture) {
  const Fixture f;
  ASSERT_EQ(f.targets.size(), 3U);
  for (const PatchTarget& t : f.targets) {
    Eigen::Matrix<double, kPatchArea, 7> J, Jn;
    jacobians(f, f.pyramid, t, 0, 0.6, J, Jn);
    EXPECT_LT((J.leftCols<6>() - Jn.leftCols<6>()).norm(), 0.12 * Jn.leftCols<6>().norm());
    EXPECT_LT((J.col(6) - Jn.col(6)).norm(), 1e-6 * J.col(6).norm());
  }
}

/// Nuisance columns of one patch (gain, offset, ramp x, ramp y: the first `k`), as photometric.hpp defines
/// them up to sign.
Eigen::MatrixXd nuisance_columns(const PatchTarget& t, int level, int k) {
  Eigen::MatrixXd N(kPatchArea, k);
  const double half = 0.5 * (kPatchSize - 1);
  for (int y = 0; y < kPatchSize; ++y) {
    for (int x = 0; x < kPatchSize; ++x) {
      const int i = y * kPatchSize + x;
      const double p = t.inv_exposure_ref * t.ref_patch[static_cast<std::size_t>(level * kPatchArea + i)];
      const double cols[4] = {p, 1.0, p * (x - half) / half, p * (y - half) / half};
      for (int j = 0; j < k; ++j) N(i, j) = cols[j];
    }
  }
  return N;
}

/// The normal equations of the fixture's patches at `level` from the stacked 64x7 Jacobians, with the
/// first `k` brightness nuisances eliminated (the residual and Jacobian projected orthogonal to them).
struct Stacked {
  Eigen::Matrix<double, 7, 7> H = Eigen::Matrix<double, 7, 7>::Zero();
  Eigen::Matrix<double, 7, 1> b = Eigen::Matrix<double, 7, 1>::Zero();
  double cost = 0.0;
};
Stacked stacked(const Fixture& f, int level, int k, double img_point_cov) {
  Stacked s;
  for (const PatchTarget& t : f.targets) {
    Eigen::Matrix<double, kPatchArea, 1> r;
    Eigen::Matrix<double, kPatchArea, 7> J;
    EXPECT_TRUE(patch_residuals(f.camera, f.pyramid, f.extrinsics, t, level, f.x, r, J));
    Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(kPatchArea, kPatchArea);
    if (k > 0) {
      const Eigen::MatrixXd N = nuisance_columns(t, level, k);
      Q -= N * (N.transpose() * N).inverse() * N.transpose();
    }
    s.H += J.transpose() * Q * J / img_point_cov;
    s.b -= J.transpose() * Q * r / img_point_cov;
    s.cost += r.dot(Q * r) / img_point_cov;
  }
  return s;
}

TEST(Photometric, MomentNormalEquationsEqualStackedJacobian) {
  const Fixture f;
  const PhotometricOptions options{100.0, true};
  for (int level = 0; level < 4; ++level) {
    lio::NormalEquations eq;
    const int used = accumulate_level(f.camera, f.pyramid, f.extrinsics, f.targets, level, f.x, options, eq);
    ASSERT_EQ(used, static_cast<int>(f.targets.size()));
    const auto [H, b, cost] = stacked(f, level, 0, options.img_point_cov);
    EXPECT_LT((eq.HtRinvH.topLeftCorner<7, 7>() - H).norm(), 1e-4 * H.norm());
    EXPECT_LT((eq.HtRinvz.head<7>() - b).norm(), 1e-4 * b.norm());
    EXPECT_NEAR(eq.cost, cost, 1e-4 * cost);
    EXPECT_EQ(eq.count, used * kPatchArea);
    EXPECT_EQ((eq.HtRinvH.bottomRightCorner<12, 12>().norm()), 0.0);
  }
}

// Gain, affine and ramp: the accumulated normal equations equal the Schur complement of the stacked
// [J N] system (the nuisances eliminated), cost included.
TEST(Photometric, BrightnessNuisancesAreEliminatedExactly) {
  const Fixture f;
  const std::pair<PatchBrightness, int> models[] = {
      {PatchBrightness::kGain, 1}, {PatchBrightness::kAffine, 2}, {PatchBrightness::kRamp, 4}};
  for (const auto& [model, k] : models) {
    const PhotometricOptions options{100.0, true, model};
    for (int level = 0; level < 4; ++level) {
      lio::NormalEquations eq;
      ASSERT_EQ(accumulate_level(f.camera, f.pyramid, f.extrinsics, f.targets, level, f.x, options, eq),
                static_cast<int>(f.targets.size()));
      const auto [H, b, cost] = stacked(f, level, k, options.img_point_cov);
      EXPECT_LT((eq.HtRinvH.topLeftCorner<7, 7>() - H).norm(), 1e-6 * H.norm()) << "k " << k << " level " << level;
      EXPECT_LT((eq.HtRinvz.head<7>() - b).norm(), 1e-5 * b.norm() + 1e-9) << "k " << k << " level " << level;
      EXPECT_NEAR(eq.cost, cost, 1e-5 * cost + 1e-9) << "k " << k << " level " << level;
    }
  }
}

// A reference patch that is the current one under another light (gain 1.4, a gain ramp across the patch
// as from a lamp's cone, offset 6): at the true pose the global model sees a large error and a pull on
// the pose; the ramp model sees neither, and the gain model removes part of it.
TEST(Photometric, RampModelIgnoresALampsLightAcrossThePatch) {
  Fixture f;
  const int level = 0;
  for (PatchTarget& t : f.targets) {
    Eigen::Matrix<double, kPatchArea, 1> r;
    Eigen::Matrix<double, kPatchArea, 7> J;
    t.inv_exposure_ref = 1.0;
    std::fill(t.ref_patch.begin(), t.ref_patch.end(), 0.F);
    ASSERT_TRUE(patch_residuals(f.camera, f.pyramid, f.extrinsics, t, level, f.x, r, J));
    // r = τ I − 0 → τ I is the patch seen now.
    for (int y = 0; y < kPatchSize; ++y) {
      for (int x = 0; x < kPatchSize; ++x) {
        const int i = y * kPatchSize + x;
        const double gain = 1.4 * (1.0 + 0.15 * (x - 3.5) / 3.5 - 0.1 * (y - 3.5) / 3.5);
        t.ref_patch[static_cast<std::size_t>(i)] = static_cast<float>((r(i) - 6.0) / gain);
      }
    }
  }
  auto pull = [&](PatchBrightness model) {
    lio::NormalEquations eq;
    accumulate_level(f.camera, f.pyramid, f.extrinsics, f.targets, level, f.x, PhotometricOptions{100.0, true, model}, eq);
    return std::pair<double, double>(eq.cost, eq.HtRinvz.segment<6>(lio::kRot).norm());
  };
  const auto [global_cost, global_pull] = pull(PatchBrightness::kGlobal);
  const auto [gain_cost, gain_pull] = pull(PatchBrightness::kGain);
  const auto [ramp_cost, ramp_pull] = pull(PatchBrightness::kRamp);
  EXPECT_GT(global_cost, 1.0);
  EXPECT_LT(gain_cost, 0.5 * global_cost);
  EXPECT_LT(ramp_cost, 1e-3 * global_cost);
  EXPECT_LT(ramp_pull, 1e-3 * global_pull);
}

TEST(Photometric, WarpOfAFrontoParallelPlaneIsAScaledRotation) {
  const Fixture f;
  // Reference and current camera differ by a roll and a forward motion.
  Observation ref;
  ref.R_world_cam = Eigen::Matrix3d::Identity();
  ref.p_world_cam = Eigen::Vector3d::Zero();
  const Eigen::Vector3d p(0.0, 0.0, 4.0);
  f.camera.project(p, ref.px);
  const Eigen::Matrix3d R_cam_world = Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d t_cam_world = R_cam_world * Eigen::Vector3d(0.0, 0.0, -2.0);  // camera at z = 2
  Eigen::Matrix2d A;
  ASSERT_TRUE(affine_warp(f.camera, ref, p, Eigen::Vector3d(0, 0, -1), R_cam_world, t_cam_world, A));
  const Eigen::Matrix2d expected = 2.0 * R_cam_world.topLeftCorner<2, 2>();
  EXPECT_LT((A - expected).norm(), 1e-3) << A;
  EXPECT_EQ(search_level(A.inverse(), 3), 0);
  EXPECT_EQ(search_level(4.0 * Eigen::Matrix2d::Identity(), 3), 2);
}

}  // namespace
}  // namespace hylivo::vio
