#pragma once
// IMU side of the filter: static initialisation and midpoint propagation of the
// nominal state and the error-state covariance (FAST-LIVO2, DESIGN.md §3).
//
// Midpoint step between samples a and b (dt = t_b − t_a), with
//   ω = ½(ω_a + ω_b) − b_g,  f = s·½(f_a + f_b) − b_a  (s: accelerometer scale)
//   R⁺ = R·Exp(ω dt),  p⁺ = p + v dt + ½(R f + g) dt²,  v⁺ = v + (R f + g) dt
// and the error-state transition (right perturbation)
//   δθ⁺ = Exp(−ω dt) δθ − Jr(ω dt) dt δb_g
//   δp⁺ = δp + dt δv
//   δv⁺ = δv − R [f]× dt δθ − R dt δb_a + dt δg
// P⁺ = F P Fᵀ + Q, Q from the continuous noise densities times dt.
#include <vector>

#include <hylivo/common/calibration.hpp>
#include <hylivo/common/types.hpp>
#include <hylivo/lio/state.hpp>

namespace hylivo::lio {

struct ImuNoise {
  double gyro = 0.01;
  double accel = 0.1;
  double gyro_bias = 1e-4;
  double accel_bias = 1e-4;
  double exposure = 0.01;
  static ImuNoise from(const ImuCalibration& imu, double exposure_noise);
};

/// Bias-corrected IMU input of one midpoint step.
struct ImuInput {
  Eigen::Vector3d omega = Eigen::Vector3d::Zero();  ///< body rate, bias removed
  Eigen::Vector3d accel = Eigen::Vector3d::Zero();  ///< specific force, scaled, bias removed
};

/// Nominal-state step x⁺ = f(x, u, dt) (covariance untouched).
void propagate_nominal(State& x, const ImuInput& u, double dt);
/// ∂(f(x ⊞ δ) ⊟ f(x))/∂δ at δ = 0.
StateMatrix propagation_jacobian(const State& x, const ImuInput& u, double dt);
/// Process noise of one step.
StateMatrix propagation_noise(const State& x, const ImuNoise& noise, double dt);

/// Static initialisation from the first samples at rest.
class StaticInitializer {
 public:
  StaticInitializer(int samples, AccelUnit unit) : needed_(samples), unit_(unit) {}
  void add(const ImuSample& s);
  [[nodiscard]] bool ready() const { return count_ >= needed_; }
  /// State with gravity along −z of the world (R_world_imu levels the IMU,
  /// zero yaw), gyro bias = mean rate, and the initial covariance: the bias
  /// and gravity uncertainties are those of means of white noise over the
  /// window (σ²/T), the rotation only fixes the world frame (small).
  [[nodiscard]] State initial_state(TimeNs stamp, const ImuNoise& noise) const;
  /// Multiplies raw accelerometer readings: g / |mean| for sensors that
  /// report in g, else 1.
  [[nodiscard]] double accel_scale() const;
  /// RMS deviation of the accelerometer norm over the window (a motion check).
  [[nodiscard]] double accel_spread() const;

 private:
  int needed_;
  AccelUnit unit_;
  int count_ = 0;
  TimeNs first_ = 0;
  TimeNs last_ = 0;
  Eigen::Vector3d sum_acc_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum_gyro_ = Eigen::Vector3d::Zero();
  double sum_acc_norm_ = 0.0;
  double sum_acc_norm2_ = 0.0;
};

constexpr double kGravity = 9.81;

/// One propagated pose, kept for undistortion: the state at `stamp` and the
/// inputs that hold until the next one.
struct ImuPose {
  TimeNs stamp = 0;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  Eigen::Vector3d omega = Eigen::Vector3d::Zero();      ///< body rate after stamp
  Eigen::Vector3d acc_world = Eigen::Vector3d::Zero();  ///< R f + g after stamp
};

/// Propagates a state through a stream of IMU samples, keeping the poses of
/// the current segment for undistortion.
class ImuPropagator {
 public:
  ImuPropagator(const ImuNoise& noise, double accel_scale) : noise_(noise), scale_(accel_scale) {}
  /// Starts a segment at the state's stamp (clears the pose list).
  void begin_segment(const State& x);
  /// Propagates `x` to `t` with the samples (sorted; those outside (x.stamp, t]
  /// are ignored, the last sample before is held). `last` is the most recent
  /// sample at or before x.stamp.
  void propagate(State& x, const std::vector<ImuSample>& samples, const ImuSample& last, TimeNs t);
  [[nodiscard]] const std::vector<ImuPose>& poses() const { return poses_; }

 private:
  void step(State& x, const ImuSample& a, const ImuSample& b, TimeNs t_end);
  ImuNoise noise_;
  double scale_;
  std::vector<ImuPose> poses_;
};

}  // namespace hylivo::lio
