#include <hylivo/lio/scan_preprocess.hpp>

#include <algorithm>
#include <cmath>

#include <hylivo/common/hash.hpp>

namespace hylivo::lio {

void filter_range(const std::vector<RawPoint>& in, double blind_m, double max_range_m, int stride,
                  std::vector<RawPoint>& out) {
  out.clear();
  const double b2 = blind_m * blind_m;
  const double m2 = max_range_m * max_range_m;
  const std::size_t step = static_cast<std::size_t>(std::max(1, stride));
  for (std::size_t i = 0; i < in.size(); i += step) {
    const double r2 = in[i].p.cast<double>().squaredNorm();
    if (!std::isfinite(r2) || r2 < b2 || r2 > m2) continue;
    out.push_back(in[i]);
  }
}

Se3 imu_pose_at(const std::vector<ImuPose>& poses, TimeNs t) {
  auto it = std::upper_bound(poses.begin(), poses.end(), t,
                             [](TimeNs value, const ImuPose& p) { return value < p.stamp; });
  const ImuPose& k = it == poses.begin() ? poses.front() : *(it - 1);
  const double dt = to_seconds(t - k.stamp);
  return {k.R * exp_so3(k.omega * dt), k.p + k.v * dt + 0.5 * k.acc_world * dt * dt};
}

void undistort(const std::vector<RawPoint>& in, const std::vector<ImuPose>& poses, const Se3& T_imu_lidar,
               std::vector<Eigen::Vector3d>& out) {
  out.resize(in.size());
  const ImuPose& end = poses.back();
  const Se3 T_end_world = Se3{end.R, end.p}.inverse();
  const Se3 T_lidar_imu = T_imu_lidar.inverse();
  TimeNs cached_t = -1;
  Se3 T_lend_l;
  for (std::size_t i = 0; i < in.size(); ++i) {
    if (in[i].t != cached_t) {  // points of one firing share a time
      cached_t = in[i].t;
      T_lend_l = T_lidar_imu * T_end_world * imu_pose_at(poses, cached_t) * T_imu_lidar;
    }
    out[i] = T_lend_l * in[i].p.cast<double>();
  }
}

namespace {
std::int64_t leaf_key(const Eigen::Vector3d& p, double inv_leaf) {
  const auto ix = static_cast<std::int64_t>(std::floor(p.x() * inv_leaf));
  const auto iy = static_cast<std::int64_t>(std::floor(p.y() * inv_leaf));
  const auto iz = static_cast<std::int64_t>(std::floor(p.z() * inv_leaf));
  return ((ix & 0x1FFFFF) << 42) | ((iy & 0x1FFFFF) << 21) | (iz & 0x1FFFFF);
}
}  // namespace

void VoxelDownsampler::run(const std::vector<Eigen::Vector3d>& in, double leaf_m,
                           std::vector<Eigen::Vector3d>& out) {
  out.clear();
  if (leaf_m <= 0.0) {
    out = in;
    return;
  }
  cells_.clear();
  std::size_t capacity = 1024;
  while (capacity < 2 * in.size()) capacity *= 2;
  if (table_.size() < capacity) table_.resize(capacity);
  const std::size_t mask = table_.size() - 1;
  for (Slot& s : table_) s.cell = -1;
  const double inv = 1.0 / leaf_m;
  for (const Eigen::Vector3d& p : in) {
    const std::int64_t key = leaf_key(p, inv);
    std::size_t h = static_cast<std::size_t>(mix_bits(static_cast<std::uint64_t>(key))) & mask;
    while (table_[h].cell >= 0 && table_[h].key != key) h = (h + 1) & mask;
    if (table_[h].cell < 0) {
      table_[h] = {key, static_cast<int>(cells_.size())};
      cells_.push_back({p, 1});
    } else {
      Cell& c = cells_[static_cast<std::size_t>(table_[h].cell)];
      c.sum += p;
      ++c.count;
    }
  }
  out.reserve(cells_.size());
  for (const Cell& c : cells_) out.push_back(c.sum / c.count);
}

Eigen::Matrix3d point_covariance(const Eigen::Vector3d& p, double range_sigma, double bearing_sigma) {
  return point_covariance_sin(p, range_sigma, std::sin(bearing_sigma));
}

Eigen::Matrix3d point_covariance_sin(const Eigen::Vector3d& p, double range_sigma, double sin_bearing_sigma) {
  const double r = p.norm();
  if (r < 1e-6) return Eigen::Matrix3d::Identity() * range_sigma * range_sigma;
  const Eigen::Vector3d d = p / r;
  // Two unit vectors normal to the ray.
  const Eigen::Vector3d any = std::abs(d.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
  const Eigen::Vector3d e1 = d.cross(any).normalized();
  const Eigen::Vector3d e2 = d.cross(e1);
  const double s_t = r * sin_bearing_sigma;
  return range_sigma * range_sigma * d * d.transpose() +
         s_t * s_t * (e1 * e1.transpose() + e2 * e2.transpose());
}

}  // namespace hylivo::lio
