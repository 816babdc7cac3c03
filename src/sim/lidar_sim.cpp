#include <algorithm>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <hylivo/common/error.hpp>
#include <hylivo/sim/lidar_sim.hpp>
#include <hylivo/sim/rng.hpp>

namespace hylivo::sim {
namespace {

constexpr double kDeg = M_PI / 180.0;

Eigen::Vector3f direction(double azimuth, double elevation) {
  return {static_cast<float>(std::cos(elevation) * std::cos(azimuth)),
          static_cast<float>(std::cos(elevation) * std::sin(azimuth)), static_cast<float>(std::sin(elevation))};
}

}  // namespace

LidarSimulator::LidarSimulator(const LidarSimConfig& config, const RayCaster& caster, std::uint64_t seed)
    : config_(config), caster_(caster), seed_(seed) {
  if (config.rate_hz <= 0 || config.beams < 1 || config.columns < 4 || config.livox_points < 1 ||
      config.livox_lines < 1) {
    fail(ErrorCode::kConfig, "sim: lidar.rate_hz, beams, columns, livox_points and livox_lines must be positive");
  }
  if (!(config.blocked_deg >= 0.0 && config.blocked_deg < 360.0)) {
    fail(ErrorCode::kConfig, "sim: lidar.blocked_deg must be in [0, 360) (got {})", config.blocked_deg);
  }
  T_imu_lidar_.matrix() = config.T_imu_lidar;
}

namespace {
/// Whether column c of a spinning sweep lies in the blocked rear sector (as pattern() decides).
bool column_blocked(const LidarSimConfig& config, int c) {
  const double C = config.columns;
  return std::min(2.0 * M_PI * c / C, 2.0 * M_PI * (C - c) / C) < 0.5 * config.blocked_deg * kDeg;
}
}  // namespace

double last_firing_offset_s(const LidarSimConfig& config) {
  const int firings = config.kind == LidarKind::kSpinning ? config.columns : config.livox_points;
  int last = firings - 1;
  if (config.kind == LidarKind::kSpinning) {
    while (last > 0 && column_blocked(config, last)) --last;  // the sweep ends before the blocked sector
  }
  return (1.0 / config.rate_hz) * last / firings;  // as pattern() spaces them
}

void LidarSimulator::pattern(double t_start, std::vector<Eigen::Vector3f>& dirs,
                             std::vector<double>& offsets, std::vector<std::uint16_t>& rings) const {
  const double period = 1.0 / config_.rate_hz;
  if (config_.kind == LidarKind::kSpinning) {
    const int B = config_.beams, C = config_.columns;
    dirs.resize(static_cast<std::size_t>(B) * C);
    offsets.resize(dirs.size());
    rings.resize(dirs.size());
    const double half = 0.5 * config_.vfov_deg * kDeg;
    for (int c = 0; c < C; ++c) {
      const double az = M_PI - 2.0 * M_PI * c / C;  // clockwise seen from above, starting behind
      // The carrier blocks the first and last columns of the sweep: no direction (no return).
      const bool is_blocked = column_blocked(config_, c);
      for (int b = 0; b < B; ++b) {
        const double el = B == 1 ? 0.0 : half - 2.0 * half * b / (B - 1);
        const std::size_t i = static_cast<std::size_t>(c) * B + b;
        dirs[i] = is_blocked ? Eigen::Vector3f::Zero() : direction(az, el);
        offsets[i] = period * c / C;
        rings[i] = static_cast<std::uint16_t>(b);
      }
    }
    return;
  }
  // Livox: two counter-rotating prisms per line give a rosette that never repeats
  // (incommensurate rates; the phase runs on in absolute time).
  const int N = config_.livox_points, L = config_.livox_lines;
  dirs.resize(static_cast<std::size_t>(N));
  offsets.resize(dirs.size());
  rings.resize(dirs.size());
  const double w1 = 2.0 * M_PI * 63.7, w2 = -2.0 * M_PI * 41.3;
  const double hx = 0.5 * config_.livox_hfov_deg * kDeg, hy = 0.5 * config_.livox_vfov_deg * kDeg;
  for (int i = 0; i < N; ++i) {
    const int line = i % L;
    const double off = period * i / N;
    const double tau = t_start + off;
    const double ph = 2.0 * M_PI * line / L;
    const double u = 0.5 * (std::cos(w1 * tau + ph) + std::cos(w2 * tau + 1.7 * ph));
    const double v = 0.5 * (std::sin(w1 * tau + ph) + std::sin(w2 * tau + 1.7 * ph));
    dirs[i] = direction(u * hx, v * hy);
    offsets[i] = off;
    rings[i] = static_cast<std::uint16_t>(line);
  }
}

SimulatedScan LidarSimulator::scan(int index, double t_start, TimeNs stamp, const PoseAt& T_world_imu) const {
  std::vector<Eigen::Vector3f> dirs;
  std::vector<double> offsets;
  std::vector<std::uint16_t> rings;
  pattern(t_start, dirs, offsets, rings);
  const std::size_t n = dirs.size();
  // Rays are grouped into blocks that share one firing time (a column, or 64 Livox points).
  const std::size_t block = config_.kind == LidarKind::kSpinning ? static_cast<std::size_t>(config_.beams) : 64;
  const std::size_t blocks = (n + block - 1) / block;
  std::vector<Hit> hits(n);
  std::vector<Ray> rays(n);
  std::vector<Eigen::Isometry3d> poses(blocks);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks, 8), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t k = r.begin(); k < r.end(); ++k) {
      const std::size_t b0 = k * block, b1 = std::min(n, b0 + block);
      poses[k] = T_world_imu(t_start + offsets[b0]) * T_imu_lidar_;
      for (std::size_t i = b0; i < b1; ++i) {
        const bool blocked = dirs[i].isZero();
        rays[i].origin = poses[k].translation().cast<float>();
        rays[i].dir = blocked ? Eigen::Vector3f::UnitX()
                              : (poses[k].linear() * dirs[i].cast<double>()).cast<float>().eval();
        rays[i].tnear = static_cast<float>(config_.min_range_m);
        rays[i].tfar = blocked ? rays[i].tnear : static_cast<float>(config_.max_range_m);
      }
      caster_.intersect(&rays[b0], &hits[b0], b1 - b0);
    }
  });
  SimulatedScan out;
  out.scan.stamp = stamp;
  out.scan.points.reserve(n);
  out.truth.reserve(n);
  const std::uint64_t key = hash_key(seed_, static_cast<std::uint64_t>(NoiseStream::kLidar),
                                     static_cast<std::uint64_t>(index));
  const auto& mesh = caster_.mesh();
  for (std::size_t i = 0; i < n; ++i) {
    const Hit& h = hits[i];
    if (!h.valid() || dirs[i].isZero()) continue;
    const float refl = mesh.materials[mesh.material[h.triangle]].reflectivity;
    const float cosi = std::abs(h.normal.dot(rays[i].dir));
    const double reach = config_.max_range_m * std::sqrt(std::max(refl * cosi, 0.F));
    if (h.t > reach) continue;
    if (unit_from_hash(hash_key(key, i, 1)) < config_.dropout) continue;
    const double range = h.t + config_.range_noise_m * gaussian_from_key(hash_key(key, i, 2));
    if (range < config_.min_range_m) continue;
    const Eigen::Vector3f p = dirs[i] * static_cast<float>(range);
    LidarPoint lp;
    lp.x = p.x(), lp.y = p.y(), lp.z = p.z();
    lp.intensity = std::min(255.F, 255.F * refl * cosi);
    lp.offset_ns = static_cast<std::int32_t>(std::llround(offsets[i] * 1e9));
    lp.ring = rings[i];
    out.scan.points.push_back(lp);
    const Eigen::Vector3f pw = rays[i].origin + h.t * rays[i].dir;
    const Eigen::Vector3f pb = (T_imu_lidar_ * (dirs[i] * h.t).cast<double>()).cast<float>();
    out.truth.push_back({pw, h.normal, pb});
  }
  return out;
}

}  // namespace hylivo::sim
