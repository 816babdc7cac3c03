// Jacobians against numeric differentiation, plane covariance against Monte
// Carlo, undistortion against ground truth, the voxel map's plane logic.
#include <algorithm>
#include <random>

#include <gtest/gtest.h>

#include <hylivo/lio/imu_propagation.hpp>
#include <hylivo/lio/lidar_update.hpp>
#include <hylivo/lio/plane.hpp>
#include <hylivo/lio/scan_preprocess.hpp>
#include <hylivo/lio/testing/synthetic_world.hpp>
#include <hylivo/lio/voxel_map.hpp>

namespace hylivo::lio {
namespace {

State random_state(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  State x;
  x.R_world_imu = exp_so3(Eigen::Vector3d(n(rng), n(rng), n(rng)) * 0.7);
  x.p_world_imu = Eigen::Vector3d(n(rng), n(rng), n(rng));
  x.v_world = Eigen::Vector3d(n(rng), n(rng), n(rng));
  x.bg = Eigen::Vector3d(n(rng), n(rng), n(rng)) * 0.01;
  x.ba = Eigen::Vector3d(n(rng), n(rng), n(rng)) * 0.1;
  x.g_world = Eigen::Vector3d(0.1, -0.2, -9.8);
  return x;
}

TEST(Propagation, JacobianMatchesNumeric) {
  std::mt19937 rng(11);
  const State x = random_state(rng);
  const ImuInput u{Eigen::Vector3d(0.3, -0.5, 0.8), Eigen::Vector3d(1.0, 0.5, 9.5)};
  const double dt = 0.005;
  const StateMatrix F = propagation_jacobian(x, u, dt);
  const double h = 1e-6;
  // The bias perturbations enter through the input.
  auto f = [&](const StateVector& d) {
    State y = boxplus(x, d);
    ImuInput v = u;
    v.omega -= d.segment<3>(kBg);
    v.accel -= d.segment<3>(kBa);
    propagate_nominal(y, v, dt);
    return y;
  };
  State fx = x;
  propagate_nominal(fx, u, dt);
  StateMatrix num;
  for (int k = 0; k < kStateDim; ++k) {
    StateVector d = StateVector::Zero();
    d(k) = h;
    num.col(k) = (boxminus(f(d), fx) - boxminus(f(-d), fx)) / (2.0 * h);
  }
  EXPECT_LT((F - num).cwiseAbs().maxCoeff(), 1e-7) << "F\n" << F << "\nnum\n" << num;
}

TEST(Propagation, StaticInitialisationLevelsAndEstimatesBias) {
  StaticInitializer init(30, AccelUnit::kG);
  const Eigen::Matrix3d R_true = exp_so3(Eigen::Vector3d(0.1, -0.05, 0.0));
  for (int i = 0; i < 30; ++i) {
    // A sensor reporting in g (decoded as 9.81·g) with a 2 % scale error.
    init.add({i * 5'000'000, Eigen::Vector3d(0.01, -0.02, 0.005), R_true.transpose() * Eigen::Vector3d(0, 0, 1.02 * 9.81)});
  }
  ASSERT_TRUE(init.ready());
  EXPECT_NEAR(init.accel_scale(), 1.0 / 1.02, 1e-9);
  const State x = init.initial_state(0, ImuNoise{});
  EXPECT_LT((x.bg - Eigen::Vector3d(0.01, -0.02, 0.005)).norm(), 1e-12);
  const Eigen::Vector3d up = x.R_world_imu * (R_true.transpose() * Eigen::Vector3d::UnitZ());
  EXPECT_LT((up - Eigen::Vector3d::UnitZ()).norm(), 1e-9);
  EXPECT_NEAR(x.g_world.z(), -9.81, 1e-9);
}

TEST(PointToPlane, JacobianMatchesNumeric) {
  std::mt19937 rng(12);
  const State x = random_state(rng);
  Plane plane;
  plane.normal = Eigen::Vector3d(0.3, -0.4, 0.866).normalized();
  plane.center = Eigen::Vector3d(1.0, 2.0, -0.5);
  const Eigen::Vector3d pb(3.0, -1.0, 0.5);
  const PointResidual r = point_to_plane(x, pb, plane);
  const double h = 1e-6;
  for (int k = 0; k < 6; ++k) {
    StateVector d = StateVector::Zero();
    d(k) = h;
    const double rp = point_to_plane(boxplus(x, d), pb, plane).r;
    const double rm = point_to_plane(boxplus(x, -d), pb, plane).r;
    EXPECT_NEAR(r.H(k), (rp - rm) / (2.0 * h), 1e-7) << "column " << k;
  }
}

// The 6×6 (normal, centre) covariance of the fit against the sample
// covariance of fits to many noisy draws of the same points.
TEST(PlaneFit, CovarianceMatchesMonteCarlo) {
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> u(-0.25, 0.25);
  const Eigen::Matrix3d R = exp_so3(Eigen::Vector3d(0.3, 0.2, -0.4));
  std::vector<PointWithCov> truth(40);
  for (auto& pc : truth) {
    pc.p = R * Eigen::Vector3d(u(rng), 1.5 * u(rng), 0.0) + Eigen::Vector3d(1, 2, 3);
    pc.cov = R * Eigen::Vector3d(1e-4, 2e-4, 4e-4).asDiagonal() * R.transpose();
  }
  const Plane ref = fit_plane(truth, 0.01);
  ASSERT_TRUE(ref.valid);
  std::normal_distribution<double> n(0.0, 1.0);
  const int trials = 4000;
  std::vector<Eigen::Matrix<double, 6, 1>> samples;
  std::vector<PointWithCov> noisy = truth;
  for (int t = 0; t < trials; ++t) {
    for (std::size_t i = 0; i < truth.size(); ++i) {
      const Eigen::Matrix3d L = truth[i].cov.llt().matrixL();
      noisy[i].p = truth[i].p + L * Eigen::Vector3d(n(rng), n(rng), n(rng));
    }
    const Plane p = fit_plane(noisy, 0.01);
    Eigen::Matrix<double, 6, 1> s;
    s.head<3>() = p.normal.dot(ref.normal) < 0 ? -p.normal : p.normal;
    s.tail<3>() = p.center;
    samples.push_back(s);
  }
  Eigen::Matrix<double, 6, 1> mean = Eigen::Matrix<double, 6, 1>::Zero();
  for (const auto& s : samples) mean += s;
  mean /= trials;
  Matrix6d mc = Matrix6d::Zero();
  for (const auto& s : samples) mc += (s - mean) * (s - mean).transpose();
  mc /= trials - 1;
  // Compare on the dominant entries (relative Frobenius error).
  EXPECT_LT((mc - ref.cov).norm() / ref.cov.norm(), 0.1) << "MC\n" << mc << "\nanalytic\n" << ref.cov;
}

TEST(PlaneFit, ResidualVarianceCombinesPlaneAndPoint) {
  Plane plane;
  plane.normal = Eigen::Vector3d::UnitZ();
  Matrix6d cov = Matrix6d::Zero();
  cov.block<3, 3>(3, 3) = Eigen::Matrix3d::Identity() * 1e-4;  // centre uncertainty
  plane.set_covariance(cov);
  const PlaneResidual r = plane_residual(plane, Eigen::Vector3d(1, 0, 0.2), Eigen::Matrix3d::Identity() * 4e-4);
  EXPECT_DOUBLE_EQ(r.distance, 0.2);
  EXPECT_NEAR(r.variance, 1e-4 + 4e-4, 1e-15);
}

TEST(PlaneFit, ResidualVarianceEqualsTheFullQuadraticForm) {
  // The cached-block evaluation must equal J Σ Jᵀ + nᵀ Σ_p n with the full 6×6 Σ.
  std::mt19937 rng(3);
  std::normal_distribution<double> g;
  for (int k = 0; k < 20; ++k) {
    Plane plane;
    plane.normal = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    plane.center = Eigen::Vector3d(g(rng), g(rng), g(rng));
    Matrix6d A;
    for (int i = 0; i < 36; ++i) A(i) = g(rng);
    plane.set_covariance(A * A.transpose() * 1e-4);
    const Eigen::Vector3d p(g(rng), g(rng), g(rng));
    const Eigen::Matrix3d cov_p = Eigen::Matrix3d::Identity() * 1e-4;
    Eigen::Matrix<double, 1, 6> J;
    J.head<3>() = (p - plane.center).transpose();
    J.tail<3>() = -plane.normal.transpose();
    const double expected = (J * plane.cov * J.transpose())(0, 0) + plane.normal.dot(cov_p * plane.normal);
    EXPECT_NEAR(plane_residual(plane, p, cov_p).variance, expected, 1e-12 * std::max(1.0, expected));
  }
}

TEST(PointCovariance, RangeAndBearingAxes) {
  const Eigen::Vector3d p(10.0, 0.0, 0.0);
  const Eigen::Matrix3d C = point_covariance(p, 0.02, 0.001);
  EXPECT_NEAR(C(0, 0), 4e-4, 1e-12);
  EXPECT_NEAR(C(1, 1), std::pow(10.0 * std::sin(0.001), 2), 1e-12);
  EXPECT_NEAR(C(2, 2), std::pow(10.0 * std::sin(0.001), 2), 1e-12);
  // An oblique ray: σ_r² along it, (r sin σ_b)² in every direction across it.
  const Eigen::Vector3d q(3.0, -4.0, 12.0);  // r = 13
  const Eigen::Matrix3d D = point_covariance(q, 0.02, 0.001);
  const Eigen::Vector3d d = q / 13.0;
  const Eigen::Vector3d e1 = d.cross(Eigen::Vector3d::UnitX()).normalized(), e2 = d.cross(e1);
  const double across = std::pow(13.0 * std::sin(0.001), 2);
  EXPECT_NEAR((D * d - 4e-4 * d).norm(), 0.0, 1e-15);
  EXPECT_NEAR((D * e1 - across * e1).norm(), 0.0, 1e-15);
  EXPECT_NEAR((D * e2 - across * e2).norm(), 0.0, 1e-15);
  EXPECT_NEAR((D - D.transpose()).norm(), 0.0, 1e-18);
}

TEST(VoxelMap, FitsPlanesAndSplitsCorners) {
  VoxelMapOptions o;
  o.planarity_threshold = 1e-3;  // thinner than the corner's spread
  VoxelMap map(o);
  std::vector<PointWithCov> pts;
  const Eigen::Matrix3d cov = Eigen::Matrix3d::Identity() * 1e-5;
  // A floor patch inside one root voxel and a corner (floor + wall) in another.
  for (int i = 0; i < 10; ++i) {
    for (int j = 0; j < 10; ++j) {
      pts.push_back({Eigen::Vector3d(0.02 + 0.045 * i, 0.02 + 0.045 * j, 0.1), cov});
      pts.push_back({Eigen::Vector3d(1.02 + 0.045 * i, 0.02 + 0.045 * j, 0.01), cov});
      pts.push_back({Eigen::Vector3d(1.01, 0.02 + 0.045 * i, 0.02 + 0.045 * j), cov});
    }
  }
  std::mt19937 rng(14);
  std::shuffle(pts.begin(), pts.end(), rng);  // as from a moving sensor: the whole corner early
  map.insert(pts);
  EXPECT_EQ(map.root_voxels(), 2U);
  EXPECT_GE(map.plane_count(), 3U);  // the floor, and the corner split into planar children
  PlaneMatch m;
  ASSERT_TRUE(map.match(Eigen::Vector3d(0.25, 0.25, 0.105), cov, 3.0, m));
  EXPECT_NEAR(std::abs(m.plane->normal.z()), 1.0, 1e-6);
  EXPECT_NEAR(std::abs(m.distance), 0.005, 1e-6);
  EXPECT_FALSE(map.match(Eigen::Vector3d(0.25, 0.25, 0.3), cov, 3.0, m));  // far off the plane
  ASSERT_TRUE(map.match(Eigen::Vector3d(1.4, 0.2, 0.012), cov, 3.0, m));   // the corner's floor part
  EXPECT_NEAR(std::abs(m.plane->normal.z()), 1.0, 1e-3);
  ASSERT_TRUE(map.match(Eigen::Vector3d(1.012, 0.2, 0.4), cov, 3.0, m));   // ... and its wall
  EXPECT_NEAR(std::abs(m.plane->normal.x()), 1.0, 1e-3);
  EXPECT_EQ(map.prune(Eigen::Vector3d(0.25, 0.25, 0.25), 0.5), 1U);
}

// Undistortion with exactly propagated poses must reproduce the scan a static
// sensor at the end pose would have measured.
TEST(Undistortion, MatchesGroundTruthOnSyntheticSweep) {
  testing::WorldOptions wo;
  wo.static_s = 0.0;
  wo.ramp_s = 0.01;
  wo.speed = 3.0;  // fast motion: ~1.4 rad/s, ~2 m/s
  testing::SyntheticWorld world(wo);
  const double t0 = 2.0;
  const double t1 = t0 + 0.1;
  const LidarScan scan = world.scan(t0);
  std::vector<ImuSample> imu;
  for (int k = 0; k <= 100; ++k) imu.push_back(world.imu(t0 - 0.05 + k * 0.005));
  State x;
  x.stamp = from_seconds(t0);
  x.R_world_imu = world.pose(t0).R;
  x.p_world_imu = world.pose(t0).t;
  const double h = 1e-4;
  x.v_world = (world.pose(t0 + h).t - world.pose(t0 - h).t) / (2 * h);
  x.g_world = Eigen::Vector3d(0, 0, -9.81);
  ImuPropagator prop(ImuNoise{}, 1.0);
  prop.begin_segment(x);
  prop.propagate(x, imu, imu.front(), from_seconds(t1));
  ASSERT_LT((x.p_world_imu - world.pose(t1).t).norm(), 1e-4);
  std::vector<RawPoint> raw;
  for (const LidarPoint& p : scan.points) raw.push_back({{p.x, p.y, p.z}, scan.stamp + p.offset_ns});
  std::vector<Eigen::Vector3d> out;
  undistort(raw, prop.poses(), wo.T_imu_lidar, out);
  const Se3 T_l1_world = (world.pose(t1) * wo.T_imu_lidar).inverse();
  double max_err = 0.0;
  double max_motion = 0.0;
  for (std::size_t i = 0; i < raw.size(); ++i) {
    const Se3 T_world_li = world.pose(to_seconds(raw[i].t)) * wo.T_imu_lidar;
    const Eigen::Vector3d truth = T_l1_world * (T_world_li * raw[i].p.cast<double>());
    max_err = std::max(max_err, (out[i] - truth).norm());
    max_motion = std::max(max_motion, (raw[i].p.cast<double>() - truth).norm());
  }
  EXPECT_GT(max_motion, 0.3);  // the distortion is large ...
  EXPECT_LT(max_err, 5e-3);    // ... and removed to a few mm
}

}  // namespace
}  // namespace hylivo::lio
