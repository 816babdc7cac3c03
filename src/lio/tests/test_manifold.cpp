#include <random>

#include <gtest/gtest.h>

#include <hylivo/lio/iterated_update.hpp>
#include <hylivo/lio/manifold.hpp>

namespace hylivo::lio {
namespace {

Eigen::Vector3d random_vec(std::mt19937& rng, double scale) {
  std::normal_distribution<double> n(0.0, scale);
  return {n(rng), n(rng), n(rng)};
}

TEST(Manifold, ExpLogRoundTrip) {
  std::mt19937 rng(1);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d phi = random_vec(rng, i < 100 ? 1.0 : 1e-6);
    if (phi.norm() > 3.0) continue;
    EXPECT_LT((log_so3(exp_so3(phi)) - phi).norm(), 1e-9);
    const Eigen::Matrix3d R = exp_so3(phi);
    EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 1e-12);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
  }
}

TEST(Manifold, GroupAxioms) {
  std::mt19937 rng(2);
  const Eigen::Matrix3d A = exp_so3(random_vec(rng, 1.0));
  const Eigen::Matrix3d B = exp_so3(random_vec(rng, 1.0));
  const Eigen::Matrix3d C = exp_so3(random_vec(rng, 1.0));
  EXPECT_LT(((A * B) * C - A * (B * C)).norm(), 1e-12);
  EXPECT_LT((A * A.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_LT(log_so3(Eigen::Matrix3d::Identity()).norm(), 1e-15);
  // Exp(a)·Exp(-a) = I, Log near pi.
  const Eigen::Vector3d near_pi = Eigen::Vector3d(0.0, 0.0, 3.14159);
  EXPECT_LT((log_so3(exp_so3(near_pi)) - near_pi).norm(), 1e-9);
}

TEST(Manifold, RightJacobianMatchesNumeric) {
  std::mt19937 rng(3);
  for (double scale : {1.0, 1e-3, 1e-7}) {
    const Eigen::Vector3d phi = random_vec(rng, scale);
    const Eigen::Matrix3d Jr = right_jacobian(phi);
    Eigen::Matrix3d num;
    const double h = 1e-6;
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d d = Eigen::Vector3d::Zero();
      d(k) = h;
      num.col(k) = (log_so3(exp_so3(phi).transpose() * exp_so3(phi + d)) -
                    log_so3(exp_so3(phi).transpose() * exp_so3(phi - d))) /
                   (2.0 * h);
    }
    EXPECT_LT((Jr - num).norm(), 1e-7) << "scale " << scale;
    EXPECT_LT((right_jacobian_inverse(phi) * Jr - Eigen::Matrix3d::Identity()).norm(), 1e-9);
  }
}

TEST(Manifold, RightJacobianInverseMatchesNumericLog) {
  std::mt19937 rng(4);
  const Eigen::Vector3d phi = random_vec(rng, 0.8);
  Eigen::Matrix3d num;
  const double h = 1e-6;
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    d(k) = h;
    num.col(k) = (log_so3(exp_so3(phi) * exp_so3(d)) - log_so3(exp_so3(phi) * exp_so3(-d))) / (2.0 * h);
  }
  EXPECT_LT((right_jacobian_inverse(phi) - num).norm(), 1e-7);
}

TEST(Manifold, Se3ExpLogAndBoxOperators) {
  std::mt19937 rng(5);
  Eigen::Matrix<double, 6, 1> xi;
  xi << random_vec(rng, 2.0), random_vec(rng, 0.7);
  EXPECT_LT((log_se3(exp_se3(xi)) - xi).norm(), 1e-9);
  const Se3 a = exp_se3(xi);
  Eigen::Matrix<double, 6, 1> d;
  d << random_vec(rng, 0.3), random_vec(rng, 0.2);
  const Se3 b = boxplus_se3(a, d);
  EXPECT_LT((boxminus_se3(b, a) - d).norm(), 1e-9);
  const Se3 id = a * a.inverse();
  EXPECT_LT((id.R - Eigen::Matrix3d::Identity()).norm() + id.t.norm(), 1e-12);
}

TEST(Manifold, StateBoxplusBoxminusInverse) {
  std::mt19937 rng(6);
  State x;
  x.R_world_imu = exp_so3(random_vec(rng, 1.0));
  x.p_world_imu = random_vec(rng, 3.0);
  StateVector d;
  for (int i = 0; i < kStateDim; ++i) d(i) = std::normal_distribution<double>(0.0, 0.3)(rng);
  const State y = boxplus(x, d);
  EXPECT_LT((boxminus(y, x) - d).norm(), 1e-9);
  const State z = boxplus(x, boxminus(y, x));
  EXPECT_LT((z.R_world_imu - y.R_world_imu).norm() + (z.g_world - y.g_world).norm(), 1e-9);
}

}  // namespace
}  // namespace hylivo::lio
