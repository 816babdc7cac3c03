#include <hylivo/lio/imu_propagation.hpp>

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include <hylivo/lio/manifold.hpp>

namespace hylivo::lio {

ImuNoise ImuNoise::from(const ImuCalibration& imu, double exposure_noise) {
  return {imu.gyro_noise, imu.accel_noise, imu.gyro_bias_noise, imu.accel_bias_noise, exposure_noise};
}

void propagate_nominal(State& x, const ImuInput& u, double dt) {
  const Eigen::Vector3d a_world = x.R_world_imu * u.accel + x.g_world;
  x.p_world_imu += x.v_world * dt + 0.5 * a_world * dt * dt;
  x.v_world += a_world * dt;
  x.R_world_imu = x.R_world_imu * exp_so3(u.omega * dt);
}

StateMatrix propagation_jacobian(const State& x, const ImuInput& u, double dt) {
  StateMatrix F = StateMatrix::Identity();
  const Eigen::Vector3d wdt = u.omega * dt;
  F.block<3, 3>(kRot, kRot) = exp_so3(-wdt);
  F.block<3, 3>(kRot, kBg) = -right_jacobian(wdt) * dt;
  F.block<3, 3>(kPos, kVel) = Eigen::Matrix3d::Identity() * dt;
  // Position picks up the second-order terms of the velocity block.
  const Eigen::Matrix3d dv_dtheta = -x.R_world_imu * hat(u.accel) * dt;
  F.block<3, 3>(kPos, kRot) = 0.5 * dv_dtheta * dt;
  F.block<3, 3>(kPos, kBa) = -0.5 * x.R_world_imu * dt * dt;
  F.block<3, 3>(kPos, kGrav) = 0.5 * Eigen::Matrix3d::Identity() * dt * dt;
  F.block<3, 3>(kVel, kRot) = dv_dtheta;
  F.block<3, 3>(kVel, kBa) = -x.R_world_imu * dt;
  F.block<3, 3>(kVel, kGrav) = Eigen::Matrix3d::Identity() * dt;
  return F;
}

StateMatrix propagation_noise(const State& /*x*/, const ImuNoise& n, double dt) {
  StateMatrix Q = StateMatrix::Zero();
  Q.block<3, 3>(kRot, kRot).diagonal().setConstant(n.gyro * n.gyro * dt);
  Q.block<3, 3>(kVel, kVel).diagonal().setConstant(n.accel * n.accel * dt);
  Q.block<3, 3>(kBg, kBg).diagonal().setConstant(n.gyro_bias * n.gyro_bias * dt);
  Q.block<3, 3>(kBa, kBa).diagonal().setConstant(n.accel_bias * n.accel_bias * dt);
  Q(kExp, kExp) = n.exposure * n.exposure * dt;
  return Q;
}

void StaticInitializer::add(const ImuSample& s) {
  if (count_ == 0) first_ = s.stamp;
  last_ = s.stamp;
  ++count_;
  sum_acc_ += s.accel;
  sum_gyro_ += s.gyro;
  const double n = s.accel.norm();
  sum_acc_norm_ += n;
  sum_acc_norm2_ += n * n;
}

double StaticInitializer::accel_scale() const {
  if (unit_ != AccelUnit::kG || count_ == 0) return 1.0;
  return kGravity / (sum_acc_ / count_).norm();
}

double StaticInitializer::accel_spread() const {
  if (count_ == 0) return 0.0;
  const double mean = sum_acc_norm_ / count_;
  return std::sqrt(std::max(0.0, sum_acc_norm2_ / count_ - mean * mean));
}

State StaticInitializer::initial_state(TimeNs stamp, const ImuNoise& noise) const {
  State x;
  x.stamp = stamp;
  const Eigen::Vector3d mean_acc = sum_acc_ / std::max(count_, 1) * accel_scale();
  // Level the IMU: rotate the measured "up" (specific force at rest) onto +z.
  x.R_world_imu =
      Eigen::Quaterniond::FromTwoVectors(mean_acc.normalized(), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  x.g_world = Eigen::Vector3d(0.0, 0.0, -mean_acc.norm());
  x.bg = sum_gyro_ / std::max(count_, 1);
  // The gyro bias is a mean of white noise over the window (σ²/T); the
  // accelerometer bias and gravity are not separable at rest: gravity keeps
  // the measured direction and magnitude (a small variance, it fixes the
  // frame together with the rotation) and the bias starts near zero (FAST-LIO's values).
  const double window_s = std::max(to_seconds(last_ - first_), 0.005);
  const double var_bg = std::clamp(noise.gyro * noise.gyro / window_s, 1e-8, 1e-4);
  x.P = StateMatrix::Zero();
  x.P.block<3, 3>(kRot, kRot).diagonal().setConstant(1e-8);
  x.P.block<3, 3>(kPos, kPos).diagonal().setConstant(1e-8);
  x.P(kExp, kExp) = 1e-4;
  x.P.block<3, 3>(kVel, kVel).diagonal().setConstant(1e-4);
  x.P.block<3, 3>(kBg, kBg).diagonal().setConstant(var_bg);
  x.P.block<3, 3>(kBa, kBa).diagonal().setConstant(1e-3);
  x.P.block<3, 3>(kGrav, kGrav).diagonal().setConstant(1e-5);
  return x;
}

void ImuPropagator::begin_segment(const State& x) {
  poses_.clear();
  poses_.push_back({x.stamp, x.R_world_imu, x.p_world_imu, x.v_world, Eigen::Vector3d::Zero(),
                    Eigen::Vector3d::Zero()});
}

void ImuPropagator::step(State& x, const ImuSample& a, const ImuSample& b, TimeNs t_end) {
  const double dt = to_seconds(t_end - x.stamp);
  if (dt <= 0.0) return;
  ImuInput u;
  u.omega = 0.5 * (a.gyro + b.gyro) - x.bg;
  u.accel = 0.5 * scale_ * (a.accel + b.accel) - x.ba;
  ImuPose& start = poses_.back();
  if (start.stamp == x.stamp) {
    start.omega = u.omega;
    start.acc_world = x.R_world_imu * u.accel + x.g_world;
  }
  const StateMatrix F = propagation_jacobian(x, u, dt);
  x.P = F * x.P * F.transpose() + propagation_noise(x, noise_, dt);
  propagate_nominal(x, u, dt);
  x.stamp = t_end;
  poses_.push_back({x.stamp, x.R_world_imu, x.p_world_imu, x.v_world, u.omega,
                    x.R_world_imu * u.accel + x.g_world});
}

void ImuPropagator::propagate(State& x, const std::vector<ImuSample>& samples, const ImuSample& last,
                              TimeNs t) {
  if (poses_.empty() || poses_.back().stamp != x.stamp) begin_segment(x);
  const ImuSample* prev = &last;
  for (const ImuSample& s : samples) {
    if (s.stamp <= x.stamp) {
      prev = &s;
      continue;
    }
    if (s.stamp > t) {
      // Interpolate the sample at t for the last midpoint step.
      const double w = to_seconds(t - prev->stamp) / std::max(1e-12, to_seconds(s.stamp - prev->stamp));
      ImuSample mid{t, prev->gyro + w * (s.gyro - prev->gyro), prev->accel + w * (s.accel - prev->accel)};
      step(x, *prev, mid, t);
      return;
    }
    step(x, *prev, s, s.stamp);
    prev = &s;
  }
  if (x.stamp < t) step(x, *prev, *prev, t);  // hold the last sample
}

}  // namespace hylivo::lio
