#include <hylivo/lio/testing/synthetic_world.hpp>

#include <cmath>
#include <limits>

namespace hylivo::lio::testing {

namespace {
constexpr double kG = 9.81;

double smoothstep5(double s) {
  if (s <= 0.0) return 0.0;
  if (s >= 1.0) return 1.0;
  return s * s * s * (10.0 + s * (-15.0 + 6.0 * s));
}

/// Distance along d from o to the exit of box b (o inside).
double exit_distance(const Box& b, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  double t = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    if (d(k) > 1e-12) t = std::min(t, (b.max(k) - o(k)) / d(k));
    if (d(k) < -1e-12) t = std::min(t, (b.min(k) - o(k)) / d(k));
  }
  return t;
}

/// Distance along d from o to the entry of box b (o outside), inf if missed.
double entry_distance(const Box& b, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  double t0 = 0.0;
  double t1 = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d(k)) < 1e-12) {
      if (o(k) < b.min(k) || o(k) > b.max(k)) return std::numeric_limits<double>::infinity();
      continue;
    }
    double a = (b.min(k) - o(k)) / d(k);
    double c = (b.max(k) - o(k)) / d(k);
    if (a > c) std::swap(a, c);
    t0 = std::max(t0, a);
    t1 = std::min(t1, c);
  }
  return t0 <= t1 && t0 > 0.0 ? t0 : std::numeric_limits<double>::infinity();
}
}  // namespace

SyntheticWorld::SyntheticWorld(WorldOptions options) : options_(std::move(options)), rng_(options_.seed) {}

double SyntheticWorld::motion_weight(double t) const {
  return smoothstep5((t - options_.static_s) / options_.ramp_s);
}

Eigen::Vector3d SyntheticWorld::position(double t) const {
  const double w = options_.speed;
  const double a = options_.amplitude_m;
  const double m = motion_weight(t);
  return m * Eigen::Vector3d(a * std::sin(0.5 * w * t), 0.8 * a * std::sin(0.37 * w * t + 1.0) - 0.8 * a * std::sin(1.0),
                             0.2 * a * std::sin(0.61 * w * t));
}

Eigen::Vector3d SyntheticWorld::rotation_vector(double t) const {
  const double w = options_.speed;
  const double r = options_.amplitude_rad;
  const double m = motion_weight(t);
  return m * Eigen::Vector3d(0.4 * r * std::sin(0.9 * w * t), 0.3 * r * std::sin(0.7 * w * t + 0.5),
                             2.0 * r * std::sin(0.31 * w * t));
}

Se3 SyntheticWorld::pose(double t) const { return {exp_so3(rotation_vector(t)), position(t)}; }

ImuSample SyntheticWorld::imu(double t) {
  constexpr double h = 1e-3;
  const Se3 a = pose(t - h);
  const Se3 b = pose(t);
  const Se3 c = pose(t + h);
  const Eigen::Vector3d acc_world = (c.t - 2.0 * b.t + a.t) / (h * h);
  ImuSample s;
  s.stamp = from_seconds(t);
  s.gyro = log_so3(a.R.transpose() * c.R) / (2.0 * h);
  s.accel = b.R.transpose() * (acc_world + Eigen::Vector3d(0.0, 0.0, kG));
  const double dt = 1.0 / options_.imu_rate_hz;
  std::normal_distribution<double> n(0.0, 1.0);
  if (options_.gyro_noise > 0.0) {
    const double sd = options_.gyro_noise / std::sqrt(dt);
    s.gyro += sd * Eigen::Vector3d(n(rng_), n(rng_), n(rng_));
  }
  if (options_.accel_noise > 0.0) {
    const double sd = options_.accel_noise / std::sqrt(dt);
    s.accel += sd * Eigen::Vector3d(n(rng_), n(rng_), n(rng_));
  }
  return s;
}

double SyntheticWorld::cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
  double t = exit_distance(options_.room, o, d);
  for (const Box& b : options_.obstacles) t = std::min(t, entry_distance(b, o, d));
  return t;
}

LidarScan SyntheticWorld::scan(double t_start) {
  LidarScan out;
  out.stamp = from_seconds(t_start);
  const WorldOptions& o = options_;
  const double period = 1.0 / o.lidar_rate_hz;
  std::normal_distribution<double> n(0.0, 1.0);
  out.points.reserve(static_cast<std::size_t>(o.beams * o.columns));
  for (int c = 0; c < o.columns; ++c) {
    const double dt = period * c / o.columns;
    const auto offset = static_cast<std::int32_t>(std::llround(dt * 1e9));
    const Se3 T_world_lidar = pose(to_seconds(out.stamp + offset)) * o.T_imu_lidar;
    const double az = 2.0 * M_PI * c / o.columns;
    for (int b = 0; b < o.beams; ++b) {
      const double el =
          (o.fov_down_deg + (o.fov_up_deg - o.fov_down_deg) * b / std::max(1, o.beams - 1)) * M_PI / 180.0;
      const Eigen::Vector3d d_l(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      double r = cast(T_world_lidar.t, T_world_lidar.R * d_l);
      if (!std::isfinite(r)) continue;
      if (o.range_noise_m > 0.0) r += o.range_noise_m * n(rng_);
      const Eigen::Vector3f p = (r * d_l).cast<float>();
      out.points.push_back({p.x(), p.y(), p.z(), 1.F, offset, static_cast<std::uint16_t>(b)});
    }
  }
  return out;
}

void play(SyntheticWorld& world, double duration_s, SequenceSink& sink) {
  const double imu_dt = 1.0 / world.options().imu_rate_hz;
  const double scan_dt = 1.0 / world.options().lidar_rate_hz;
  const auto imu_count = static_cast<long>(std::floor(duration_s / imu_dt));
  double next_scan = 0.0;
  for (long k = 0; k <= imu_count; ++k) {
    const double t = k * imu_dt;
    // A scan is received at its end, before the IMU sample of the same time.
    while (next_scan + scan_dt <= t + 1e-9) {
      sink.scan(world.scan(next_scan));
      next_scan += scan_dt;
    }
    sink.imu(world.imu(t));
  }
}

}  // namespace hylivo::lio::testing
