#include <cmath>

#include <hylivo/sim/trajectory.hpp>

namespace hylivo::sim {
namespace {

/// Value and first two derivatives of a scalar function.
struct Jet {
  double f = 0.0, d1 = 0.0, d2 = 0.0;
};

/// Quintic smooth step from 0 (t <= t0) to 1 (t >= t0 + T); C2.
Jet smooth_step(double t, double t0, double T) {
  if (t <= t0) return {};
  if (t >= t0 + T) return {1.0, 0.0, 0.0};
  const double u = (t - t0) / T;
  const double u2 = u * u;
  return {u2 * u * (10.0 - 15.0 * u + 6.0 * u2), 30.0 * u2 * (1.0 - u) * (1.0 - u) / T,
          60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / (T * T)};
}

/// Integral of the smooth step (path clock) with its derivatives.
Jet path_clock(double t, double t0, double T) {
  const Jet w = smooth_step(t, t0, T);
  double integral = 0.0;
  if (t >= t0 + T) {
    integral = 0.5 * T + (t - t0 - T);
  } else if (t > t0) {
    const double u = (t - t0) / T;
    const double u4 = u * u * u * u;
    integral = T * u4 * (2.5 - 3.0 * u + u * u);
  }
  return {integral, w.f, w.d1};
}

Jet waves(const std::vector<Wave>& terms, double x) {
  Jet j;
  for (const auto& w : terms) {
    const double arg = w.freq * x + w.phase;
    j.f += w.amp * std::sin(arg);
    j.d1 += w.amp * w.freq * std::cos(arg);
    j.d2 -= w.amp * w.freq * w.freq * std::sin(arg);
  }
  return j;
}

/// g(t) = w(t) * h(t) with the product rule.
Jet windowed(const Jet& w, const Jet& h) {
  return {w.f * h.f, w.d1 * h.f + w.f * h.d1, w.d2 * h.f + 2.0 * w.d1 * h.d1 + w.f * h.d2};
}

Jet pulse(const Pulse& p, double t) {
  const double z = (t - p.center_s) / p.sigma_s;
  const double pdf = std::exp(-0.5 * z * z) / std::sqrt(2.0 * M_PI);
  return {p.amp * 0.5 * std::erfc(-z / std::sqrt(2.0)), p.amp * pdf / p.sigma_s,
          -p.amp * z * pdf / (p.sigma_s * p.sigma_s)};
}

}  // namespace

Eigen::Matrix3d euler_zyx(double yaw, double pitch, double roll) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Trajectory::Trajectory(TrajectorySpec spec) : spec_(std::move(spec)) {}

double Trajectory::path_length(double t) const {
  return spec_.speed * path_clock(t, spec_.rest_s, spec_.ramp_s).f;
}

BodyState Trajectory::state(double t) const {
  const Jet w = smooth_step(t, spec_.rest_s, spec_.ramp_s);
  Jet s = path_clock(t, spec_.rest_s, spec_.ramp_s);
  s = {s.f * spec_.speed, s.d1 * spec_.speed, s.d2 * spec_.speed};

  BodyState out;
  Eigen::Vector3d dP_ds, d2P_ds2;
  for (int i = 0; i < 3; ++i) {
    const Jet P = waves(spec_.path[i], s.f);
    const Jet P0 = waves(spec_.path[i], 0.0);
    const double lin = spec_.linear[i];
    dP_ds[i] = lin + P.d1;
    d2P_ds2[i] = P.d2;
    const Jet shake = windowed(w, waves(spec_.shake_pos[i], t));
    out.p_world[i] = spec_.origin[i] + lin * s.f + P.f - P0.f + shake.f;
    out.v_world[i] = dP_ds[i] * s.d1 + shake.d1;
    out.a_world[i] = d2P_ds2[i] * s.d1 * s.d1 + dP_ds[i] * s.d2 + shake.d2;
  }

  std::array<Jet, 3> ang;  // yaw, pitch, roll
  for (int i = 0; i < 3; ++i) {
    const Jet shake = windowed(w, waves(spec_.shake_angles[i], t));
    ang[i] = {spec_.angles0[i] + shake.f, shake.d1, shake.d2};
  }
  if (spec_.follow_heading) {
    const double n2 = dP_ds.x() * dP_ds.x() + dP_ds.y() * dP_ds.y();
    ang[0].f += std::atan2(dP_ds.y(), dP_ds.x());
    ang[0].d1 += (dP_ds.x() * d2P_ds2.y() - dP_ds.y() * d2P_ds2.x()) / n2 * s.d1;
  }
  for (const auto& p : spec_.pulses) {
    const Jet j = pulse(p, t);
    ang[p.axis].f += j.f;
    ang[p.axis].d1 += j.d1;
  }

  const double yaw = ang[0].f, pitch = ang[1].f, roll = ang[2].f;
  out.R_world_body = euler_zyx(yaw, pitch, roll);
  const double dy = ang[0].d1, dp = ang[1].d1, dr = ang[2].d1;
  const double sp = std::sin(pitch), cp = std::cos(pitch), sr = std::sin(roll), cr = std::cos(roll);
  out.omega_body = {dr - dy * sp, dp * cr + dy * cp * sr, -dp * sr + dy * cp * cr};
  return out;
}

}  // namespace hylivo::sim
