#include <gtest/gtest.h>

#include <Eigen/LU>

#include <hylivo/lio/iterated_update.hpp>
#include <hylivo/lio/manifold.hpp>

namespace hylivo::lio {
namespace {

// A direct, linear measurement of the position: the update must equal the
// closed-form Kalman update.
TEST(IteratedUpdate, LinearPositionMeasurementMatchesKalman) {
  State x;
  x.P = StateMatrix::Identity() * 0.04;
  x.P(kPos, kPos + 1) = x.P(kPos + 1, kPos) = 0.01;
  const Eigen::Vector3d measured(0.3, -0.2, 0.1);
  const double sigma2 = 0.01;
  const MeasurementModel model = [&](const State& s, NormalEquations& eq) {
    Eigen::Matrix<double, 3, kStateDim> H = Eigen::Matrix<double, 3, kStateDim>::Zero();
    H.block<3, 3>(0, kPos).setIdentity();
    const Eigen::Vector3d z = measured - s.p_world_imu;
    eq.HtRinvH = H.transpose() * H / sigma2;
    eq.HtRinvz = H.transpose() * z / sigma2;
    eq.count = 3;
    eq.cost = z.squaredNorm() / sigma2;
    return true;
  };
  const StateMatrix P0 = x.P;
  const IteratedUpdateResult r = iterated_update(x, model, {});
  EXPECT_TRUE(r.updated);
  EXPECT_TRUE(r.converged);
  Eigen::Matrix<double, 3, kStateDim> H = Eigen::Matrix<double, 3, kStateDim>::Zero();
  H.block<3, 3>(0, kPos).setIdentity();
  const Eigen::Matrix3d S = H * P0 * H.transpose() + Eigen::Matrix3d::Identity() * sigma2;
  const Eigen::Matrix<double, kStateDim, 3> K = P0 * H.transpose() * S.inverse();
  const StateVector expected = K * measured;
  EXPECT_LT((x.p_world_imu - expected.segment<3>(kPos)).norm(), 1e-9);
  EXPECT_LT((x.v_world - expected.segment<3>(kVel)).norm(), 1e-9);
  const StateMatrix P_expected = (StateMatrix::Identity() - K * H) * P0;
  EXPECT_LT((x.P - P_expected).norm(), 1e-9);
}

// A nonlinear rotation measurement (Log(R_meas⁻¹ R) = 0): the iteration must
// converge to the information-weighted combination on the manifold.
TEST(IteratedUpdate, NonlinearRotationMeasurementConverges) {
  State x;
  x.P = StateMatrix::Identity() * 1.0;  // weak prior
  const Eigen::Matrix3d R_meas = exp_so3(Eigen::Vector3d(0.4, -0.3, 0.5));
  const double sigma2 = 1e-6;
  const MeasurementModel model = [&](const State& s, NormalEquations& eq) {
    const Eigen::Vector3d r = log_so3(R_meas.transpose() * s.R_world_imu);
    Eigen::Matrix<double, 3, kStateDim> H = Eigen::Matrix<double, 3, kStateDim>::Zero();
    H.block<3, 3>(0, kRot) = right_jacobian_inverse(r);
    eq.HtRinvH = H.transpose() * H / sigma2;
    eq.HtRinvz = H.transpose() * (-r) / sigma2;
    eq.count = 3;
    eq.cost = r.squaredNorm() / sigma2;
    return true;
  };
  IteratedUpdateOptions o;
  o.max_iterations = 10;
  o.converge_rot_rad = 1e-9;
  const IteratedUpdateResult r = iterated_update(x, model, o);
  EXPECT_TRUE(r.converged);
  EXPECT_GT(r.iterations, 1);
  EXPECT_LT(log_so3(R_meas.transpose() * x.R_world_imu).norm(), 1e-5);
  EXPECT_LT(x.P(kRot, kRot), 2e-6);
  EXPECT_NEAR(x.P(kPos, kPos), 1.0, 1e-9);
}

TEST(IteratedUpdate, NoMeasurementLeavesStateUntouched) {
  State x;
  x.p_world_imu = Eigen::Vector3d(1, 2, 3);
  const StateMatrix P0 = x.P;
  const IteratedUpdateResult r =
      iterated_update(x, [](const State&, NormalEquations&) { return false; }, {});
  EXPECT_FALSE(r.updated);
  EXPECT_EQ(r.iterations, 0);
  EXPECT_EQ(x.p_world_imu, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(x.P, P0);
}

// A model whose linearisation lies (it claims the cost falls along +x but the
// true cost rises): with reject_increasing_cost the bad step is undone.
TEST(IteratedUpdate, RejectsStepThatIncreasesCost) {
  State x;
  x.P = StateMatrix::Identity();
  const MeasurementModel model = [](const State& s, NormalEquations& eq) {
    const double px = s.p_world_imu.x();
    eq.HtRinvH(kPos, kPos) = 1.0;
    eq.HtRinvz(kPos) = 1.0;  // always pushes +x
    eq.count = 1;
    eq.cost = (px - 0.0) * (px - 0.0) + 1.0;  // true minimum at 0
    return true;
  };
  IteratedUpdateOptions o;
  o.reject_increasing_cost = true;
  const IteratedUpdateResult r = iterated_update(x, model, o);
  EXPECT_EQ(r.rejected_steps, 1);
  EXPECT_EQ(r.iterations, 1);
  EXPECT_DOUBLE_EQ(x.p_world_imu.x(), 0.0);
  EXPECT_DOUBLE_EQ(r.final_cost, 1.0);
}

}  // namespace
}  // namespace hylivo::lio
