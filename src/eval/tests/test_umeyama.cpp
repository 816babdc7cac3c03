// Umeyama (SVD) against an independent closed form: Horn's quaternion method
// (Horn 1987) for the rotation, with the same least-squares scale.
#include <gtest/gtest.h>

#include <random>

#include <Eigen/Eigenvalues>

#include <hylivo/eval/alignment.hpp>

namespace hylivo::eval {
namespace {

Sim3 horn(const Eigen::Matrix3Xd& x, const Eigen::Matrix3Xd& y, bool with_scale) {
  const Eigen::Vector3d mx = x.rowwise().mean();
  const Eigen::Vector3d my = y.rowwise().mean();
  const Eigen::Matrix3Xd xc = x.colwise() - mx;
  const Eigen::Matrix3Xd yc = y.colwise() - my;
  const Eigen::Matrix3d S = xc * yc.transpose();  // S(a,b) = sum x_a y_b
  Eigen::Matrix4d N;
  N << S(0, 0) + S(1, 1) + S(2, 2), S(1, 2) - S(2, 1), S(2, 0) - S(0, 2), S(0, 1) - S(1, 0),
      S(1, 2) - S(2, 1), S(0, 0) - S(1, 1) - S(2, 2), S(0, 1) + S(1, 0), S(2, 0) + S(0, 2),
      S(2, 0) - S(0, 2), S(0, 1) + S(1, 0), -S(0, 0) + S(1, 1) - S(2, 2), S(1, 2) + S(2, 1),
      S(0, 1) - S(1, 0), S(2, 0) + S(0, 2), S(1, 2) + S(2, 1), -S(0, 0) - S(1, 1) + S(2, 2);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eig(N);
  const Eigen::Vector4d q = eig.eigenvectors().col(3);  // largest eigenvalue
  Sim3 T;
  T.R = Eigen::Quaterniond(q(0), q(1), q(2), q(3)).normalized().toRotationMatrix();
  T.s = with_scale ? (yc.array() * (T.R * xc).array()).sum() / xc.squaredNorm() : 1.0;
  T.t = my - T.s * T.R * mx;
  return T;
}

struct Case {
  Eigen::Matrix3Xd est, ref;
  Sim3 truth;
};

Case random_case(std::mt19937& rng, double noise) {
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.2, 5.0);
  Case c;
  const Eigen::Vector3d axis = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
  c.truth.R = Eigen::AngleAxisd(3.0 * std::tanh(g(rng)), axis).toRotationMatrix();
  c.truth.t = Eigen::Vector3d(g(rng), g(rng), g(rng)) * 10.0;
  c.truth.s = u(rng);
  const int n = 30 + static_cast<int>(rng() % 200);
  c.est.resize(3, n);
  c.ref.resize(3, n);
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) {  // a random walk, like a trajectory
    p += Eigen::Vector3d(g(rng), g(rng), 0.3 * g(rng));
    c.est.col(i) = p;
    c.ref.col(i) = c.truth.apply(p) + noise * Eigen::Vector3d(g(rng), g(rng), g(rng));
  }
  return c;
}

TEST(Umeyama, RecoversExactSim3OnRandomTrajectories) {
  std::mt19937 rng(42);
  for (int k = 0; k < 50; ++k) {
    const Case c = random_case(rng, 0.0);
    const Sim3 T = umeyama(c.est, c.ref, true);
    EXPECT_LT((T.R - c.truth.R).norm(), 1e-9);
    EXPECT_LT((T.t - c.truth.t).norm(), 1e-9);
    EXPECT_NEAR(T.s, c.truth.s, 1e-9);
  }
}

TEST(Umeyama, AgreesWithHornOnNoisyTrajectories) {
  std::mt19937 rng(7);
  for (int k = 0; k < 50; ++k) {
    const Case c = random_case(rng, 0.5);
    for (const bool with_scale : {false, true}) {
      const Sim3 a = umeyama(c.est, c.ref, with_scale);
      const Sim3 b = horn(c.est, c.ref, with_scale);
      EXPECT_LT((a.R - b.R).norm(), 1e-9);
      EXPECT_LT((a.t - b.t).norm(), 1e-9);
      EXPECT_NEAR(a.s, b.s, 1e-9);
      EXPECT_NEAR(a.R.determinant(), 1.0, 1e-12);
    }
  }
}

TEST(Umeyama, ReflectionIsNeverReturned) {
  Eigen::Matrix3Xd x(3, 4);
  x << 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1;
  Eigen::Matrix3Xd y = x;
  y.row(2) *= -1.0;  // mirrored: the best proper rotation is not a reflection
  const Sim3 T = umeyama(x, y, false);
  EXPECT_NEAR(T.R.determinant(), 1.0, 1e-12);
}

}  // namespace
}  // namespace hylivo::eval
