#include <algorithm>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <hylivo/sim/camera_sim.hpp>
#include <hylivo/sim/rng.hpp>

namespace hylivo::sim {

CameraSimulator::CameraSimulator(const CameraSimConfig& config, const RayCaster& caster, const Texture& texture,
                                 const Illumination& light, std::uint64_t seed, const Eigen::Isometry3d& T_imu_cam)
    : config_(config), caster_(caster), texture_(texture), light_(light), seed_(seed), T_imu_cam_(T_imu_cam),
      projection_(config), channels_(config.encoding == PixelEncoding::kBgr8 ? 3 : 1) {
  const auto n = static_cast<std::size_t>(config.width) * config.height;
  radiance_.assign(n * channels_, 0.F);
  depth_.assign(n, 0.F);
  vignette_.resize(n);
  const double rc2 = config.cx * config.cx + config.cy * config.cy;
  for (int y = 0; y < config.height; ++y) {
    for (int x = 0; x < config.width; ++x) {
      const double r2 = ((x - config.cx) * (x - config.cx) + (y - config.cy) * (y - config.cy)) / rc2;
      vignette_[static_cast<std::size_t>(y) * config.width + x] = static_cast<float>(1.0 - config.vignetting * r2);
    }
  }
}

int CameraSimulator::subexposure_count(double t_mid, double exposure_s, const Trajectory& trajectory) const {
  const BodyState s = trajectory.state(t_mid);
  const Eigen::Vector3d omega_cam = T_imu_cam_.linear().transpose() * s.omega_body;
  // Image motion: rotation about axes other than the optical axis, translation at the typical depth,
  // rotation about the optical axis at the image corner.
  const double f = std::max(config_.fx, config_.fy);
  const double corner = std::hypot(config_.cx, config_.cy);
  const double px_per_s = std::hypot(omega_cam.x(), omega_cam.y()) * f + std::abs(omega_cam.z()) * corner +
                          s.v_world.norm() * f / std::max(last_depth_m_, 0.5);
  const int n = static_cast<int>(std::ceil(px_per_s * exposure_s / std::max(config_.blur_step_px, 0.05)));
  return std::clamp(n, 1, std::max(config_.max_subexposures, 1));
}

double CameraSimulator::blur_extent_px(double t_mid, double exposure_s, const Trajectory& trajectory) const {
  const Eigen::Isometry3d T0 = trajectory.pose(t_mid - 0.5 * exposure_s) * T_imu_cam_;
  const Eigen::Isometry3d T1 = trajectory.pose(t_mid + 0.5 * exposure_s) * T_imu_cam_;
  const Eigen::Isometry3d T10 = T1.inverse() * T0;  // start camera frame -> end camera frame
  const double depth = std::max(last_depth_m_, 0.5);
  const double w = config_.width - 1.0, h = config_.height - 1.0;
  double longest = 0.0;
  for (const auto& [u, v] : {std::pair{config_.cx, config_.cy}, std::pair{0.0, 0.0}, std::pair{w, 0.0},
                             std::pair{0.0, h}, std::pair{w, h}}) {
    const Eigen::Vector3d p0((u - config_.cx) / config_.fx * depth, (v - config_.cy) / config_.fy * depth, depth);
    const Eigen::Vector3d p1 = T10 * p0;
    if (p1.z() < 0.05) return std::hypot(w, h);  // the point passed behind the camera: everything smears
    const double du = config_.fx * p1.x() / p1.z() + config_.cx - u;
    const double dv = config_.fy * p1.y() / p1.z() + config_.cy - v;
    longest = std::max(longest, std::hypot(du, dv));
  }
  return longest;
}

void CameraSimulator::accumulate(double t, const Eigen::Isometry3d& T_world_cam, bool first) {
  const LightState ls = light_.at(t, T_world_cam);
  const Eigen::Matrix3f R = T_world_cam.linear().cast<float>();
  const Eigen::Vector3f origin = T_world_cam.translation().cast<float>();
  const int w = config_.width;
  const auto inv_f = static_cast<float>(1.0 / config_.fx);
  const Eigen::Vector3f sky_rgb = ls.sky * Eigen::Vector3f(0.85F, 0.95F, 1.15F);
  const auto& bearings = projection_.bearings();
  tbb::parallel_for(tbb::blocked_range<int>(0, config_.height, 4), [&](const tbb::blocked_range<int>& rows) {
    std::vector<Ray> rays(static_cast<std::size_t>(w));
    std::vector<Hit> hits(static_cast<std::size_t>(w));
    for (int y = rows.begin(); y < rows.end(); ++y) {
      const std::size_t row = static_cast<std::size_t>(y) * w;
      for (int x = 0; x < w; ++x) {
        rays[x].origin = origin;
        rays[x].dir = R * bearings[row + x];
        rays[x].tnear = 0.01F;
      }
      caster_.intersect(rays.data(), hits.data(), rays.size());
      for (int x = 0; x < w; ++x) {
        const Hit& h = hits[x];
        float* out = &radiance_[(row + x) * channels_];
        if (first) depth_[row + x] = h.valid() ? h.t : 0.F;
        if (!h.valid()) {
          if (channels_ == 1) {
            out[0] += ls.sky;
          } else {
            out[0] += sky_rgb.z(), out[1] += sky_rgb.y(), out[2] += sky_rgb.x();
          }
          continue;
        }
        const Eigen::Vector3f p = origin + h.t * rays[x].dir;
        const Material& m = caster_.mesh().materials[caster_.mesh().material[h.triangle]];
        const float footprint = h.t * inv_f / std::max(std::abs(h.normal.dot(rays[x].dir)), 0.25F);
        const float e = light_.irradiance(ls, p, h.normal);
        if (channels_ == 1) {
          out[0] += e * texture_.grey(m, p, h.normal, footprint);
        } else {
          const Eigen::Vector3f a = texture_.albedo(m, p, h.normal, footprint);
          out[0] += e * a.z(), out[1] += e * a.y(), out[2] += e * a.x();
        }
      }
    }
  });
}

void CameraSimulator::expose(int frame, const ExposureState& exposure, int n_sub, RenderedImage& out) {
  const int w = config_.width, h = config_.height, c = channels_;
  out.image.create(h, w, c == 1 ? CV_8UC1 : CV_8UC3);
  std::vector<double> row_signal(static_cast<std::size_t>(h), 0.0);
  std::vector<int> row_saturated(static_cast<std::size_t>(h), 0);
  const double electrons_per_radiance = config_.sensitivity_e * exposure.exposure_s / n_sub;
  const double full = config_.full_well_e, read2 = config_.read_noise_e * config_.read_noise_e;
  const std::uint64_t key = hash_key(seed_, static_cast<std::uint64_t>(NoiseStream::kCamera),
                                     static_cast<std::uint64_t>(frame));
  tbb::parallel_for(tbb::blocked_range<int>(0, h, 8), [&](const tbb::blocked_range<int>& rows) {
    for (int y = rows.begin(); y < rows.end(); ++y) {
      auto* dst = out.image.ptr<std::uint8_t>(y);
      double sum = 0.0;
      int sat = 0;
      for (int i = 0; i < w * c; ++i) {
        const std::size_t idx = static_cast<std::size_t>(y) * w * c + i;
        const double s = std::max(0.0, radiance_[idx] * vignette_[idx / c] * electrons_per_radiance);
        const double noisy = s + std::sqrt(s + read2) * gaussian_from_key(hash_key(key, idx));
        const double v = std::clamp(exposure.gain * std::clamp(noisy, 0.0, full) / full, 0.0, 1.0);
        sum += v;
        sat += v >= 1.0 ? 1 : 0;
        const double r = config_.response_gamma == 1.0 ? v : std::pow(v, config_.response_gamma);
        dst[i] = static_cast<std::uint8_t>(std::lround(255.0 * r));
      }
      row_signal[y] = sum / (w * c);
      row_saturated[y] = sat;
    }
  });
  double total = 0.0;
  long sat = 0;
  for (int y = 0; y < h; ++y) total += row_signal[y], sat += row_saturated[y];
  out.mean_signal = total / h;
  out.saturated = static_cast<double>(sat) / (static_cast<double>(w) * h * c);
}

RenderedImage CameraSimulator::render(int frame, double t_mid, const ExposureState& exposure,
                                      const Trajectory& trajectory) {
  RenderedImage out;
  out.subexposures = subexposure_count(t_mid, exposure.exposure_s, trajectory);
  out.blur_px = blur_extent_px(t_mid, exposure.exposure_s, trajectory);
  std::fill(radiance_.begin(), radiance_.end(), 0.F);
  for (int j = 0; j < out.subexposures; ++j) {
    const double t = t_mid + ((j + 0.5) / out.subexposures - 0.5) * exposure.exposure_s;
    accumulate(t, trajectory.pose(t) * T_imu_cam_, j == 0);
  }
  expose(frame, exposure, out.subexposures, out);
  std::vector<float> d;
  d.reserve(depth_.size() / 16);
  for (std::size_t i = 0; i < depth_.size(); i += 16) {
    if (depth_[i] > 0.F) d.push_back(depth_[i]);
  }
  if (!d.empty()) {
    std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
    out.median_depth_m = d[d.size() / 2];
    last_depth_m_ = out.median_depth_m;
  }
  return out;
}

ExposureState CameraSimulator::next_exposure(const ExposureState& current, const RenderedImage& frame) const {
  if (!config_.auto_exposure) return current;
  // Metering on the linear signal; saturated pixels hide how bright the scene is, so push harder.
  const double measured = std::max(frame.mean_signal, 1e-4) * (1.0 + 4.0 * frame.saturated);
  const double step = std::pow(config_.ae_target / measured, std::clamp(config_.ae_rate, 0.0, 1.0));
  double product = current.exposure_s * current.gain * step;
  ExposureState next;
  next.exposure_s = std::clamp(product, config_.min_exposure_s, config_.max_exposure_s);
  next.gain = std::clamp(product / next.exposure_s, 1.0, std::max(config_.max_gain, 1.0));
  return next;
}

}  // namespace hylivo::sim
