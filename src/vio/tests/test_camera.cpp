#include <gtest/gtest.h>

#include <hylivo/common/error.hpp>
#include <hylivo/vio/camera.hpp>

namespace hylivo::vio {
namespace {

CameraCalibration radtan() {
  CameraCalibration c;
  c.model = CameraModel::kPinholeRadtan;
  c.width = 752;
  c.height = 480;
  c.fx = 458.654;
  c.fy = 457.296;
  c.cx = 367.215;
  c.cy = 248.375;
  c.distortion = {-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05, 0.01};
  return c;
}

CameraCalibration fisheye() {
  CameraCalibration c;
  c.model = CameraModel::kEquidistant;
  c.width = 640;
  c.height = 512;
  c.fx = 190.978;
  c.fy = 190.973;
  c.cx = 254.931;
  c.cy = 256.897;
  c.distortion = {0.0034823894, 0.000715034, -0.0020532361, 0.000202936};
  return c;
}

class CameraModels : public ::testing::TestWithParam<CameraCalibration> {};

TEST_P(CameraModels, ProjectUnprojectRoundTrip) {
  const Camera cam(GetParam());
  for (int y = 10; y < cam.height() - 10; y += 37) {
    for (int x = 10; x < cam.width() - 10; x += 41) {
      const Eigen::Vector2d uv(x + 0.3, y + 0.7);
      const Eigen::Vector3d f = cam.unproject(uv);
      EXPECT_NEAR(f.norm(), 1.0, 1e-12);
      if (f.z() < 0.05) continue;  // beyond ~87 deg: project() needs z > 0
      Eigen::Vector2d back;
      ASSERT_TRUE(cam.project(3.7 * f, back));
      EXPECT_LT((back - uv).norm(), 1e-6) << "pixel " << uv.transpose();
    }
  }
}

TEST_P(CameraModels, JacobianMatchesNumericDifferentiation) {
  const Camera cam(GetParam());
  const Eigen::Vector3d points[] = {{0.3, -0.2, 2.0}, {-1.1, 0.7, 1.5}, {0.01, 0.02, 5.0}, {0.9, 0.8, 1.2}};
  for (const Eigen::Vector3d& p : points) {
    Eigen::Vector2d uv, uv2;
    Eigen::Matrix<double, 2, 3> J;
    ASSERT_TRUE(cam.project(p, uv, J));
    ASSERT_TRUE(cam.project(p, uv2));
    EXPECT_LT((uv - uv2).norm(), 1e-12);
    Eigen::Matrix<double, 2, 3> Jn;
    const double h = 1e-6;
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d dp = Eigen::Vector3d::Zero();
      dp(k) = h;
      Eigen::Vector2d a, b;
      cam.project(p + dp, a);
      cam.project(p - dp, b);
      Jn.col(k) = (a - b) / (2.0 * h);
    }
    EXPECT_LT((J - Jn).norm(), 1e-5 * J.norm()) << "at " << p.transpose() << "\n" << J << "\n" << Jn;
  }
}

INSTANTIATE_TEST_SUITE_P(Models, CameraModels, ::testing::Values(radtan(), fisheye()));

TEST(Camera, PointBehindTheCameraDoesNotProject) {
  const Camera cam(radtan());
  Eigen::Vector2d uv;
  EXPECT_FALSE(cam.project(Eigen::Vector3d(0.1, 0.1, -1.0), uv));
}

TEST(Camera, ScaleResizesImageAndIntrinsics) {
  CameraCalibration c = radtan();
  c.width = 2448;
  c.height = 2048;
  c.scale = 0.25;
  const Camera small(c);
  c.scale = 1.0;
  const Camera full(c);
  EXPECT_EQ(small.width(), 612);
  EXPECT_EQ(small.height(), 512);
  const Eigen::Vector3d p(0.4, -0.3, 2.5);
  Eigen::Vector2d a, b;
  ASSERT_TRUE(small.project(p, a));
  ASSERT_TRUE(full.project(p, b));
  // Pixel centres: u_small + 0.5 = 0.25 (u_full + 0.5).
  EXPECT_LT((a - (0.25 * (b.array() + 0.5) - 0.5).matrix()).norm(), 1e-9);
}

TEST(Camera, InvalidCalibrationIsAConfigError) {
  CameraCalibration c = radtan();
  c.distortion = {0.1, 0.2, 0.3};
  EXPECT_THROW({ const Camera cam(c); }, Error);
  c = fisheye();
  c.fx = 0.0;
  EXPECT_THROW({ const Camera cam(c); }, Error);
}

}  // namespace
}  // namespace hylivo::vio
