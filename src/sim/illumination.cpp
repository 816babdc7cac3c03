#include <algorithm>
#include <cmath>

#include <hylivo/sim/illumination.hpp>

namespace hylivo::sim {
namespace {

double smooth01(double x) {
  const double t = std::clamp(x, 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

/// 1 inside [a, b] with smooth edges of width `edge`, 0 outside.
double window(double t, double a, double b, double edge) {
  return smooth01((t - a) / edge + 1.0) * smooth01((b - t) / edge + 1.0);
}

/// 1 when the light is on, 0 when off, linear within `ramp_s` after a switch
/// (toggle_s is increasing: build_scenario checks it).
double light_level(const PointLight& l, double t, double ramp_s) {
  bool on = l.on;
  double level = on ? 1.0 : 0.0;
  for (std::size_t i = 0; i < l.toggle_s.size() && t >= l.toggle_s[i]; ++i) {
    on = !on;
    const double until = i + 1 < l.toggle_s.size() ? std::min(t, l.toggle_s[i + 1]) : t;
    const double u = ramp_s > 0.0 ? std::clamp((until - l.toggle_s[i]) / ramp_s, 0.0, 1.0) : 1.0;
    level = on ? level + (1.0 - level) * u : level * (1.0 - u);
  }
  return level;
}

}  // namespace

Illumination::Illumination(const IlluminationConfig& config, std::uint64_t seed, const RayCaster* shadows)
    : config_(config), clouds_(seed ^ 0xC10D5ULL), shadows_(shadows) {
  const double half = config.headlamp_cone_deg * M_PI / 180.0;
  cos_outer_ = static_cast<float>(std::cos(half));
  cos_inner_ = static_cast<float>(std::cos(0.6 * half));
}

double Illumination::environment_factor(double t) const {
  double f = 1.0;
  if (config_.ramp > 0.0 && config_.ramp_end_s > config_.ramp_start_s) {
    const double u = smooth01((t - config_.ramp_start_s) / (config_.ramp_end_s - config_.ramp_start_s));
    f *= 1.0 - 0.95 * std::min(config_.ramp, 1.0) * u;
  }
  if (config_.switches > 0.0) {
    int n = 0;
    for (double s : config_.switch_s) n += t >= s ? 1 : 0;
    if (n % 2 == 1) f *= 1.0 - 0.9 * std::min(config_.switches, 1.0);
  }
  return f;
}

double Illumination::global_factor(double t) const {
  double f = 1.0;
  if (config_.low_light > 0.0 && config_.low_light_end_s > config_.low_light_start_s) {
    const double w = window(t, config_.low_light_start_s, config_.low_light_end_s,
                            std::max(config_.low_light_edge_s, 1e-3));
    f *= std::pow(10.0, -2.0 * config_.low_light * w);
  }
  if (config_.overexposure > 0.0) {
    for (std::size_t i = 0; i + 1 < config_.overexposure_s.size(); i += 2) {
      const double w = window(t, config_.overexposure_s[i], config_.overexposure_s[i + 1], 0.15);
      f *= 1.0 + 7.0 * config_.overexposure * w;
    }
  }
  return f;
}

double Illumination::uniform_factor(double t) const {
  return global_factor(t) * (config_.headlamp > 0.0 ? 1.0 : environment_factor(t));
}

LightState Illumination::at(double t, const Eigen::Isometry3d& T_world_cam) const {
  const double env = environment_factor(t);
  const double all = global_factor(t);
  LightState s;
  s.ambient = static_cast<float>(config_.ambient * env * all);
  s.sun = static_cast<float>(config_.sun * env * all);
  const double az = config_.sun_azimuth_deg * M_PI / 180.0, el = config_.sun_elevation_deg * M_PI / 180.0;
  s.sun_dir = Eigen::Vector3f(static_cast<float>(std::cos(el) * std::cos(az)),
                              static_cast<float>(std::cos(el) * std::sin(az)), static_cast<float>(std::sin(el)));
  s.sky = static_cast<float>(config_.sky * env * all);
  for (const auto& l : config_.lights) {
    const double level = light_level(l, t, config_.light_switch_s);
    if (level <= 0.0) continue;
    s.lights.emplace_back(static_cast<float>(l.position.x()), static_cast<float>(l.position.y()),
                          static_cast<float>(l.position.z()), static_cast<float>(l.intensity * level * env * all));
  }
  s.lamp = static_cast<float>(config_.headlamp * all);
  // The lamp sits 5 cm above the lens, pointing along the optical axis.
  s.lamp_pos = (T_world_cam * Eigen::Vector3d(0.0, -0.05, 0.0)).cast<float>();
  s.lamp_axis = T_world_cam.linear().col(2).cast<float>();
  s.cloud_shift = static_cast<float>(config_.wind_mps * t);
  return s;
}

float Illumination::cloud_factor(const LightState& s, const Eigen::Vector3f& p) const {
  if (config_.clouds <= 0.0) return 1.F;
  const auto scale = static_cast<float>(config_.cloud_scale_m);
  const float x = (p.x() + s.cloud_shift) / scale, y = p.y() / scale;
  const float c = 0.7F * clouds_.value_noise(x, y, 60U) + 0.3F * clouds_.value_noise(2.1F * x, 2.1F * y, 61U);
  const float cover = std::clamp((c + 0.05F) / 0.35F, 0.F, 1.F);
  return 1.F - 0.85F * static_cast<float>(std::min(config_.clouds, 1.0)) * cover * cover * (3.F - 2.F * cover);
}

float Illumination::irradiance(const LightState& s, const Eigen::Vector3f& p, const Eigen::Vector3f& n) const {
  float e = s.ambient;
  if (s.sun > 0.F) {
    const float c = n.dot(s.sun_dir);
    if (c > 0.F) {
      bool lit = true;
      if (config_.sun_shadows && shadows_ != nullptr) {
        Ray r;
        r.origin = p + 0.02F * n;
        r.dir = s.sun_dir;
        r.tfar = 1e4F;
        lit = !shadows_->occluded(r);
      }
      if (lit) e += s.sun * c * cloud_factor(s, p);
    }
  }
  for (const auto& l : s.lights) {
    const Eigen::Vector3f d = l.head<3>() - p;
    const float d2 = std::max(d.squaredNorm(), 0.04F);
    const float c = n.dot(d) / std::sqrt(d2);
    if (c > 0.F) e += l.w() * c / d2;
  }
  if (s.lamp > 0.F) {
    const Eigen::Vector3f d = p - s.lamp_pos;
    const float d2 = std::max(d.squaredNorm(), 0.04F);
    const Eigen::Vector3f dir = d / std::sqrt(d2);
    const float ca = dir.dot(s.lamp_axis);
    if (ca > cos_outer_) {
      const float u = std::clamp((ca - cos_outer_) / (cos_inner_ - cos_outer_), 0.F, 1.F);
      const float cone = u * u * (3.F - 2.F * u);
      e += s.lamp * cone * std::max(0.F, -n.dot(dir)) / d2;
    }
  }
  return e;
}

}  // namespace hylivo::sim
