#include <hylivo/pipeline/map_builder.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <fmt/format.h>
#include <opencv2/core.hpp>

#include <hylivo/common/error.hpp>
#include <hylivo/common/hash.hpp>
#include <hylivo/common/timer.hpp>
#include <hylivo/vio/camera.hpp>

namespace hylivo::pipeline {

namespace {
/// The z-buffer of the occlusion check has 1/kZScale of the image resolution.
constexpr int kZScale = 4;
constexpr int kMaxSplatRadius = 8;  ///< z-buffer pixels
constexpr float kMinDepthM = 0.1F;
/// Initial grid: 2^18 voxels (12 MB), 2^19 slots (8 MB); a 6 s indoor run has ~2^18 voxels.
constexpr std::size_t kInitialVoxels = 1 << 18;

std::int64_t voxel_key(const Eigen::Vector3f& p, float inv_voxel) {
  const auto ix = static_cast<std::int64_t>(std::floor(p.x() * inv_voxel));
  const auto iy = static_cast<std::int64_t>(std::floor(p.y() * inv_voxel));
  const auto iz = static_cast<std::int64_t>(std::floor(p.z() * inv_voxel));
  return ((ix & 0x1FFFFF) << 42) | ((iy & 0x1FFFFF) << 21) | (iz & 0x1FFFFF);
}

/// Voxel index of a key (sign-extends the 21-bit fields).
Eigen::Vector3f voxel_corner(std::int64_t key, double voxel_m) {
  const auto field = [](std::int64_t v) { return (v & 0x100000) != 0 ? v - 0x200000 : v; };
  return Eigen::Vector3f(static_cast<float>(static_cast<double>(field((key >> 42) & 0x1FFFFF)) * voxel_m),
                         static_cast<float>(static_cast<double>(field((key >> 21) & 0x1FFFFF)) * voxel_m),
                         static_cast<float>(static_cast<double>(field(key & 0x1FFFFF)) * voxel_m));
}

std::size_t slot_of(std::int64_t key, std::size_t mask) {
  return static_cast<std::size_t>(mix_bits(static_cast<std::uint64_t>(key))) & mask;
}

/// Bilinear RGB of an 8-bit mono or BGR image at (u, v) (inside the image).
Eigen::Vector3f sample_rgb(const cv::Mat& img, float u, float v) {
  const int x0 = static_cast<int>(u), y0 = static_cast<int>(v);
  const int x1 = std::min(x0 + 1, img.cols - 1), y1 = std::min(y0 + 1, img.rows - 1);
  const float ax = u - static_cast<float>(x0), ay = v - static_cast<float>(y0);
  const float w00 = (1 - ax) * (1 - ay), w01 = ax * (1 - ay), w10 = (1 - ax) * ay, w11 = ax * ay;
  if (img.channels() == 1) {
    const float g = w00 * img.at<std::uint8_t>(y0, x0) + w01 * img.at<std::uint8_t>(y0, x1) +
                    w10 * img.at<std::uint8_t>(y1, x0) + w11 * img.at<std::uint8_t>(y1, x1);
    return Eigen::Vector3f::Constant(g);
  }
  const auto px = [&](int y, int x) {
    const cv::Vec3b& b = img.at<cv::Vec3b>(y, x);
    return Eigen::Vector3f(b[2], b[1], b[0]);
  };
  return w00 * px(y0, x0) + w01 * px(y0, x1) + w10 * px(y1, x0) + w11 * px(y1, x1);
}

std::uint8_t to_byte(float v) { return static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L)); }
}  // namespace

MapBuilder::MapBuilder(const Config& config)
    : voxel_m_(config.run.map_voxel_m),
      inv_voxel_(static_cast<float>(1.0 / config.run.map_voxel_m)),
      max_points_(static_cast<std::size_t>(std::max(0, config.run.map_max_points))),
      coloured_(config.run.map == MapMode::kColoured && config.frontend != Frontend::kLio &&
                !config.sensors.topics.camera.empty()) {
  if (!(voxel_m_ > 0.0) || voxel_m_ > 100.0) {
    fail(ErrorCode::kConfig, "run.map_voxel_m must be in (0, 100] m (got {})", voxel_m_);
  }
  if (config.run.map_max_points < 1) {
    fail(ErrorCode::kConfig, "run.map_max_points must be >= 1 (got {})", config.run.map_max_points);
  }
  if (coloured_) {
    CameraCalibration full = config.sensors.camera;
    full.scale = 1.0;  // colour from the images as they arrive
    camera_ = std::make_unique<vio::Camera>(full);
    const Eigen::Matrix4d& T_il = config.sensors.lidar.T_imu_lidar;
    T_cam_imu_ = config.sensors.camera.T_cam_lidar * T_il.inverse();
    zbuffer_.resize(static_cast<std::size_t>((camera_->width() / kZScale + 1) * (camera_->height() / kZScale + 1)));
  }
  voxels_.reserve(std::min(kInitialVoxels, max_points_));
  slots_.assign(2 * kInitialVoxels, Slot{0, 0});
}

MapBuilder::~MapBuilder() = default;

void MapBuilder::warn_once(const std::string& message) {
  if (std::find(warnings_.begin(), warnings_.end(), message) == warnings_.end()) warnings_.push_back(message);
}

void MapBuilder::grow() {
  std::vector<Slot, HugePageAllocator<Slot>> bigger(slots_.size() * 2, Slot{0, 0});
  const std::size_t mask = bigger.size() - 1;
  for (std::size_t i = 0; i < voxels_.size(); ++i) {
    std::size_t h = slot_of(voxels_[i].key, mask);
    while (bigger[h].index != 0) h = (h + 1) & mask;
    bigger[h] = {voxels_[i].key, static_cast<std::uint32_t>(i + 1)};
  }
  slots_.swap(bigger);
}

/// Index of the voxel of `key` (probing from slot h), created if new; kNone past the point budget.
std::uint32_t MapBuilder::find_or_insert(std::int64_t key, std::size_t h) {
  const std::size_t mask = slots_.size() - 1;
  while (slots_[h].index != 0) {
    if (slots_[h].key == key) return slots_[h].index - 1;
    h = (h + 1) & mask;
  }
  if (voxels_.size() >= max_points_) return kNone;
  voxels_.push_back({key, Eigen::Vector3f::Zero(), 0.F, Eigen::Vector3f::Zero(), 0, 0, 0});
  const auto index = static_cast<std::uint32_t>(voxels_.size() - 1);
  slots_[h] = {key, index + 1};
  if (2 * voxels_.size() > slots_.size()) grow();
  return index;
}

void MapBuilder::add(const RegisteredScan& scan) {
  Stopwatch sw;
  ++step_;
  touched_.clear();
  const auto& points = *scan.points_world;
  const auto& intensity = *scan.intensity;
  std::size_t dropped = 0;
  // In batches: hash all, prefetch their slots, probe, prefetch the voxels,
  // update. The grid is far larger than the caches; this hides most misses.
  constexpr std::size_t kBatch = 64;
  std::array<std::int64_t, kBatch> keys{};
  std::array<std::size_t, kBatch> hashes{};
  std::array<std::uint32_t, kBatch> found{};
  for (std::size_t begin = 0; begin < points.size(); begin += kBatch) {
    const std::size_t n = std::min(kBatch, points.size() - begin);
    const std::size_t mask = slots_.size() - 1;
    for (std::size_t j = 0; j < n; ++j) {
      keys[j] = voxel_key(points[begin + j], inv_voxel_);
      hashes[j] = slot_of(keys[j], mask);
      __builtin_prefetch(&slots_[hashes[j]]);
    }
    for (std::size_t j = 0; j < n; ++j) {
      // A grow() inside the batch changes the table size: hash again then.
      const std::size_t h = slots_.size() - 1 == mask ? hashes[j] : slot_of(keys[j], slots_.size() - 1);
      found[j] = find_or_insert(keys[j], h);
      if (found[j] != kNone) __builtin_prefetch(&voxels_[found[j]]);
    }
    for (std::size_t j = 0; j < n; ++j) {
      if (found[j] == kNone) {
        ++dropped;
        continue;
      }
      Voxel& v = voxels_[found[j]];
      v.sum += points[begin + j] - voxel_corner(keys[j], voxel_m_);
      v.intensity_sum += intensity[begin + j];
      ++v.count;
      if (v.last_step != step_) {
        v.last_step = step_;
        touched_.push_back(found[j]);
      }
    }
  }
  stats_.returns += points.size() - dropped;
  stats_.dropped_returns += dropped;
  if (dropped > 0) {
    warn_once(fmt::format("map: run.map_max_points ({}) reached; returns in new voxels are dropped (raise it or "
                          "run.map_voxel_m)",
                          max_points_));
  }
  if (coloured_ && scan.image != nullptr) colour(scan);
  stats_.accumulate_ms += sw.elapsed_ms();
}

Eigen::Vector3f MapBuilder::centroid(const Voxel& v) const {
  return voxel_corner(v.key, voxel_m_) + v.sum / static_cast<float>(v.count);
}

void MapBuilder::colour(const RegisteredScan& scan) {
  const cv::Mat& img = scan.image->image;
  if (img.cols != camera_->width() || img.rows != camera_->height() || img.depth() != CV_8U ||
      (img.channels() != 1 && img.channels() != 3)) {
    warn_once(fmt::format("map: images of {}x{} (type {}) do not match the camera calibration ({}x{}, 8-bit); "
                          "the map is not coloured from them",
                          img.cols, img.rows, img.type(), camera_->width(), camera_->height()));
    return;
  }
  Eigen::Matrix4d T_world_imu = Eigen::Matrix4d::Identity();
  T_world_imu.topLeftCorner<3, 3>() = scan.pose.q_world_body.toRotationMatrix();
  T_world_imu.topRightCorner<3, 1>() = scan.pose.p_world_body;
  const Eigen::Matrix4f T_cam_world = (T_cam_imu_ * T_world_imu.inverse()).cast<float>();
  const int zw = camera_->width() / kZScale + 1, zh = camera_->height() / kZScale + 1;
  std::fill(zbuffer_.begin(), zbuffer_.end(), std::numeric_limits<float>::infinity());
  projected_.clear();
  const float splat = static_cast<float>(0.5 * voxel_m_ * camera_->fx() / kZScale);
  for (const std::uint32_t i : touched_) {
    const Eigen::Vector3f p = T_cam_world.topLeftCorner<3, 3>() * centroid(voxels_[i]) + T_cam_world.topRightCorner<3, 1>();
    if (p.z() < kMinDepthM) continue;
    Eigen::Vector2d uv;
    if (!camera_->project(p.cast<double>(), uv) || !camera_->in_image(uv, 0.0)) continue;
    const auto u = static_cast<float>(uv.x()), v = static_cast<float>(uv.y());
    projected_.push_back({i, u, v, p.z()});
    // Each voxel covers its projected size in the z-buffer, so that a near
    // surface hides what lies behind it between its (sparse) voxels.
    const int r = std::min(kMaxSplatRadius, static_cast<int>(splat / p.z()));
    const int cx = static_cast<int>(u) / kZScale, cy = static_cast<int>(v) / kZScale;
    for (int y = std::max(0, cy - r); y <= std::min(zh - 1, cy + r); ++y) {
      float* row = &zbuffer_[static_cast<std::size_t>(y * zw)];
      for (int x = std::max(0, cx - r); x <= std::min(zw - 1, cx + r); ++x) row[x] = std::min(row[x], p.z());
    }
  }
  const auto tolerance = static_cast<float>(2.0 * voxel_m_);
  std::size_t coloured = 0;
  for (const Projected& q : projected_) {
    const float nearest = zbuffer_[static_cast<std::size_t>(static_cast<int>(q.v) / kZScale * zw +
                                                            static_cast<int>(q.u) / kZScale)];
    if (q.depth - nearest > tolerance + 0.03F * q.depth) continue;  // occluded
    Voxel& v = voxels_[q.voxel];
    v.colour_sum += sample_rgb(img, q.u, q.v);
    if (v.views < std::numeric_limits<std::uint16_t>::max()) ++v.views;
    ++coloured;
  }
  if (coloured > 0) ++stats_.images;
}

void MapBuilder::append(io::PointCloud& c, const Voxel& v, float top) const {
  const float intensity = v.intensity_sum / static_cast<float>(v.count);
  c.xyz.push_back(centroid(v));
  c.intensity.push_back(intensity);
  c.weight.push_back(v.count);
  if (!coloured_) return;
  if (v.views > 0) {
    const Eigen::Vector3f rgb = v.colour_sum / static_cast<float>(v.views);
    c.rgb.push_back({to_byte(rgb.x()), to_byte(rgb.y()), to_byte(rgb.z())});
  } else {
    const std::uint8_t g = to_byte(255.F * intensity / top);
    c.rgb.push_back({g, g, g});
  }
  c.views.push_back(v.views);
}

io::PointCloud MapBuilder::cloud() const {
  // Voxels no image saw: grey from the intensity, scaled by its 99th percentile.
  float top = 1.F;
  if (coloured_ && !voxels_.empty()) {
    std::vector<float> sorted;
    sorted.reserve(voxels_.size());
    for (const Voxel& v : voxels_) sorted.push_back(v.intensity_sum / static_cast<float>(std::max(1U, v.count)));
    const auto at = sorted.begin() + static_cast<std::ptrdiff_t>(0.99 * static_cast<double>(sorted.size() - 1));
    std::nth_element(sorted.begin(), at, sorted.end());
    top = std::max(*at, 1e-6F);
  }
  io::PointCloud c;
  c.xyz.reserve(voxels_.size());
  for (const Voxel& v : voxels_) {
    if (v.count > 0) append(c, v, top);
  }
  return c;
}

io::PointCloud MapBuilder::last_scan() const {
  float top = 1e-6F;
  for (const std::uint32_t i : touched_) {
    top = std::max(top, voxels_[i].intensity_sum / static_cast<float>(voxels_[i].count));
  }
  io::PointCloud c;
  c.xyz.reserve(touched_.size());
  for (const std::uint32_t i : touched_) append(c, voxels_[i], top);
  return c;
}

MapStats MapBuilder::stats() const {
  MapStats s = stats_;
  s.points = 0;
  s.coloured_points = 0;
  for (const Voxel& v : voxels_) {
    s.points += v.count > 0 ? 1 : 0;
    s.coloured_points += v.views > 0 ? 1 : 0;
  }
  s.memory_mb = static_cast<double>(voxels_.capacity() * sizeof(Voxel) + slots_.capacity() * sizeof(Slot) +
                                    touched_.capacity() * sizeof(std::uint32_t) +
                                    projected_.capacity() * sizeof(Projected)) /
                (1024.0 * 1024.0);
  return s;
}

io::PointCloud downsample(const io::PointCloud& in, double voxel_m) {
  if (!(voxel_m > 0.0)) fail(ErrorCode::kUsage, "--voxel must be > 0 (got {})", voxel_m);
  const auto inv = static_cast<float>(1.0 / voxel_m);
  struct Acc {
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    Eigen::Vector3d rgb = Eigen::Vector3d::Zero();
    double intensity = 0.0, w = 0.0;
    std::uint32_t weight = 0, views = 0;
  };
  std::vector<Acc> acc;
  std::vector<std::int64_t> keys(in.size());
  for (std::size_t i = 0; i < in.size(); ++i) keys[i] = voxel_key(in.xyz[i], inv);
  std::vector<std::size_t> order(in.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return keys[a] < keys[b]; });
  for (std::size_t k = 0; k < order.size(); ++k) {
    const std::size_t i = order[k];
    if (k == 0 || keys[i] != keys[order[k - 1]]) acc.emplace_back();
    Acc& a = acc.back();
    const std::uint32_t wi = in.weight.empty() ? 1U : std::max<std::uint32_t>(1U, in.weight[i]);
    const double w = wi;
    a.p += w * in.xyz[i].cast<double>();
    if (in.has_colour()) a.rgb += w * Eigen::Vector3d(in.rgb[i][0], in.rgb[i][1], in.rgb[i][2]);
    if (!in.intensity.empty()) a.intensity += w * in.intensity[i];
    a.w += w;
    a.weight += wi;
    if (!in.views.empty()) a.views += in.views[i];
  }
  io::PointCloud out;
  for (const Acc& a : acc) {
    out.xyz.push_back((a.p / a.w).cast<float>());
    if (in.has_colour()) {
      const Eigen::Vector3d c = a.rgb / a.w;
      out.rgb.push_back({to_byte(static_cast<float>(c.x())), to_byte(static_cast<float>(c.y())),
                         to_byte(static_cast<float>(c.z()))});
    }
    if (!in.intensity.empty()) out.intensity.push_back(static_cast<float>(a.intensity / a.w));
    out.weight.push_back(a.weight);
    if (!in.views.empty()) out.views.push_back(static_cast<std::uint16_t>(std::min<std::uint32_t>(a.views, 65535U)));
  }
  return out;
}

}  // namespace hylivo::pipeline
