#include <hylivo/lio/lidar_update.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <hylivo/common/hash.hpp>
#include <hylivo/lio/manifold.hpp>

namespace hylivo::lio {

namespace {
constexpr std::size_t kChunkSize = 256;
}

PointResidual point_to_plane(const State& x, const Eigen::Vector3d& p_body, const Plane& plane) {
  PointResidual out;
  const Eigen::Vector3d p_w = x.R_world_imu * p_body + x.p_world_imu;
  out.r = plane.normal.dot(p_w - plane.center);
  out.H.head<3>() = -plane.normal.transpose() * x.R_world_imu * hat(p_body);
  out.H.tail<3>() = plane.normal.transpose();
  return out;
}

void LidarMeasurement::set_scan(const std::vector<Eigen::Vector3d>& points_body,
                                const std::vector<Eigen::Matrix3d>& cov_body) {
  body_ = &points_body;
  cov_ = &cov_body;
  world_.resize(points_body.size());
  normals_.resize(points_body.size());
  matched_.assign(points_body.size(), 0);
  cache_.assign(points_body.size(), VoxelMap::MatchCache{});
  residuals_.resize(points_body.size());
  plane_points_.resize(points_body.size());
  std::size_t capacity = 1024;
  while (capacity < 2 * points_body.size()) capacity *= 2;
  if (table_.size() < capacity) table_.resize(capacity);
  std::fill(normals_.begin(), normals_.end(), Eigen::Vector3d::Zero());
  chunks_.resize((points_body.size() + kChunkSize - 1) / kChunkSize);
}

void LidarMeasurement::evaluate_point(const State& x, const VoxelMap& map, double sigma_num, std::size_t i) {
  Residual& out = residuals_[i];
  out.plane = nullptr;
  const Eigen::Vector3d& pb = (*body_)[i];
  const Eigen::Matrix3d& cb = (*cov_)[i];
  const Eigen::Matrix3d& R = x.R_world_imu;
  const Eigen::Vector3d pw = R * pb + x.p_world_imu;
  world_[i] = pw;
  matched_[i] = 0;
  normals_[i].setZero();
  // Gate with the pose uncertainty included; weight without it (it is the state).
  const Eigen::Matrix3d cov_meas = R * cb * R.transpose();
  const Eigen::Matrix3d A = -R * hat(pb);
  Eigen::Matrix3d cov_gate = cov_meas + A * x.P.block<3, 3>(kRot, kRot) * A.transpose() +
                             x.P.block<3, 3>(kPos, kPos);
  cov_gate.diagonal().array() += gate_floor_var_;
  PlaneMatch m;
  if (!map.match(pw, cov_gate, sigma_num, m, cache_[i])) return;
  // plane_residual(*m.plane, pw, cov_meas) without recomputing the plane's part.
  const double variance = m.plane_variance + m.plane->normal.dot(cov_meas * m.plane->normal);
  if (!(variance > 0.0)) return;
  const PointResidual res = point_to_plane(x, pb, *m.plane);
  out.plane = m.plane;
  out.r = res.r;
  out.H = res.H;
  out.variance = variance;
  matched_[i] = 1;
  normals_[i] = m.plane->normal;
}

void LidarMeasurement::count_plane_points() {
  const std::size_t mask = table_.size() - 1;
  for (Slot& s : table_) s = Slot{};
  auto slot = [&](const Plane* p) -> Slot& {
    std::size_t h = static_cast<std::size_t>(mix_bits(reinterpret_cast<std::uintptr_t>(p))) & mask;
    while (table_[h].plane != nullptr && table_[h].plane != p) h = (h + 1) & mask;
    return table_[h];
  };
  for (const Residual& r : residuals_) {
    if (r.plane == nullptr) continue;
    Slot& s = slot(r.plane);
    s.plane = r.plane;
    ++s.count;
  }
  for (std::size_t i = 0; i < residuals_.size(); ++i) {
    plane_points_[i] = residuals_[i].plane == nullptr ? 0 : slot(residuals_[i].plane).count;
  }
}

bool LidarMeasurement::operator()(const State& x, const VoxelMap& map, double sigma_num, NormalEquations& eq) {
  const std::size_t n = body_ == nullptr ? 0 : body_->size();
  if (n == 0) return false;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, chunks_.size()), [&](const auto& range) {
    for (std::size_t k = range.begin(); k != range.end(); ++k) {
      const std::size_t end = std::min(n, (k + 1) * kChunkSize);
      for (std::size_t i = k * kChunkSize; i < end; ++i) evaluate_point(x, map, sigma_num, i);
    }
  });
  if (per_plane_) count_plane_points();
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, chunks_.size()), [&](const auto& range) {
    for (std::size_t k = range.begin(); k != range.end(); ++k) {
      Chunk& c = chunks_[k];
      c.HtH.setZero();
      c.Htz.setZero();
      c.count = 0;
      c.cost = 0.0;
      const std::size_t end = std::min(n, (k + 1) * kChunkSize);
      for (std::size_t i = k * kChunkSize; i < end; ++i) {
        const Residual& res = residuals_[i];
        if (res.plane == nullptr) continue;
        const double scale =
            per_plane_ ? std::min(variance_scale_, static_cast<double>(plane_points_[i])) : variance_scale_;
        const double w = 1.0 / (scale * res.variance);
        c.HtH.noalias() += res.H.transpose() * (w * res.H);
        c.Htz.noalias() += res.H.transpose() * (-w * res.r);
        c.cost += w * res.r * res.r;
        ++c.count;
      }
    }
  });
  info_.setZero();
  Vector6d b = Vector6d::Zero();
  for (const Chunk& c : chunks_) {  // fixed order: deterministic
    info_ += c.HtH;
    b += c.Htz;
    eq.count += c.count;
    eq.cost += c.cost;
  }
  eq.HtRinvH.topLeftCorner<6, 6>() = info_;
  eq.HtRinvz.head<6>() = b;
  return eq.count > 0;
}

}  // namespace hylivo::lio
