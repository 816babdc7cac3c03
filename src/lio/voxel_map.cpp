#include <hylivo/lio/voxel_map.hpp>

#include <cmath>

namespace hylivo::lio {

struct VoxelMap::Node {
  int layer = 0;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double half = 0.0;  ///< half of the node edge
  std::vector<PointWithCov> points;
  Plane plane;
  int total = 0;
  int since_fit = 0;
  bool initialized = false;
  bool frozen = false;
  bool split = false;
  std::array<std::unique_ptr<Node>, 8> children;
};

namespace {

using Node = VoxelMap::Node;

int child_index(const Node& n, const Eigen::Vector3d& p) {
  return (p.x() > n.center.x() ? 1 : 0) | (p.y() > n.center.y() ? 2 : 0) | (p.z() > n.center.z() ? 4 : 0);
}

Node& child_for(Node& n, const Eigen::Vector3d& p) {
  const int i = child_index(n, p);
  auto& c = n.children[static_cast<std::size_t>(i)];
  if (!c) {
    c = std::make_unique<Node>();
    c->layer = n.layer + 1;
    c->half = 0.5 * n.half;
    c->center = n.center + Eigen::Vector3d((i & 1) ? c->half : -c->half, (i & 2) ? c->half : -c->half,
                                           (i & 4) ? c->half : -c->half);
  }
  return *c;
}

void insert_into(Node& n, const PointWithCov& pc, const VoxelMapOptions& o);

void split_node(Node& n, const VoxelMapOptions& o) {
  n.split = true;
  n.plane.valid = false;
  std::vector<PointWithCov> points;
  points.swap(n.points);
  for (const PointWithCov& pc : points) insert_into(child_for(n, pc.p), pc, o);
}

/// Fits the node's plane; splits a non-planar node that may still split.
void fit_node(Node& n, const VoxelMapOptions& o) {
  n.plane = fit_plane(n.points, o.planarity_threshold);
  n.since_fit = 0;
  n.initialized = true;
  if (!n.plane.valid && n.layer < o.max_layer) split_node(n, o);
}

void freeze(Node& n) {
  n.frozen = true;
  std::vector<PointWithCov>().swap(n.points);
}

void insert_into(Node& n, const PointWithCov& pc, const VoxelMapOptions& o) {
  if (n.split) {
    insert_into(child_for(n, pc.p), pc, o);
    return;
  }
  if (n.frozen) return;
  n.points.push_back(pc);
  ++n.total;
  ++n.since_fit;
  if (!n.initialized) {
    if (n.total > o.plane_min_points) fit_node(n, o);
    return;
  }
  if (n.total >= o.max_points_per_node) {
    fit_node(n, o);
    if (!n.split) freeze(n);
    return;
  }
  if (n.since_fit >= o.refit_every) fit_node(n, o);
}

void match_in(const Node& n, const Eigen::Vector3d& p, const Eigen::Matrix3d& cov, double sigma_num,
              PlaneMatch& best, double& best_prob) {
  if (n.split) {
    for (const auto& c : n.children) {
      if (c) match_in(*c, p, cov, sigma_num, best, best_prob);
    }
    return;
  }
  if (!n.plane.valid) return;
  const PlaneResidual r = plane_residual(n.plane, p, cov);
  const double in_plane2 = (p - n.plane.center).squaredNorm() - r.distance * r.distance;
  if (in_plane2 > 9.0 * n.plane.radius * n.plane.radius) return;
  if (std::abs(r.distance) > sigma_num * std::sqrt(r.variance)) return;
  const double prob = std::exp(-0.5 * r.distance * r.distance / r.variance) / std::sqrt(r.variance);
  if (prob > best_prob) {
    best_prob = prob;
    best = {&n.plane, r.distance, r.variance};
  }
}

}  // namespace

VoxelMap::VoxelMap(const VoxelMapOptions& options) : options_(options) {}
VoxelMap::~VoxelMap() = default;

VoxelKey VoxelMap::key_of(const Eigen::Vector3d& p) const {
  const double inv = 1.0 / options_.voxel_size;
  return {static_cast<std::int64_t>(std::floor(p.x() * inv)), static_cast<std::int64_t>(std::floor(p.y() * inv)),
          static_cast<std::int64_t>(std::floor(p.z() * inv))};
}

void VoxelMap::insert(const PointWithCov& pc) {
  const VoxelKey key = key_of(pc.p);
  auto& slot = roots_[key];
  if (!slot) {
    slot = std::make_unique<Node>();
    slot->half = 0.5 * options_.voxel_size;
    slot->center = (Eigen::Vector3d(static_cast<double>(key.x), static_cast<double>(key.y),
                                    static_cast<double>(key.z)) +
                    Eigen::Vector3d::Constant(0.5)) *
                   options_.voxel_size;
  }
  insert_into(*slot, pc, options_);
}

void VoxelMap::insert(const std::vector<PointWithCov>& points) {
  for (const PointWithCov& pc : points) insert(pc);
}

bool VoxelMap::match(const Eigen::Vector3d& p, const Eigen::Matrix3d& cov, double sigma_num,
                     PlaneMatch& out) const {
  const VoxelKey key = key_of(p);
  double best_prob = 0.0;
  out = PlaneMatch{};
  if (auto it = roots_.find(key); it != roots_.end()) match_in(*it->second, p, cov, sigma_num, out, best_prob);
  if (out.plane != nullptr) return true;
  // Near a voxel face: try the neighbour across the closest face.
  const Eigen::Vector3d local = p / options_.voxel_size -
                                Eigen::Vector3d(static_cast<double>(key.x), static_cast<double>(key.y),
                                                static_cast<double>(key.z)) -
                                Eigen::Vector3d::Constant(0.5);
  int axis = 0;
  local.cwiseAbs().maxCoeff(&axis);
  if (std::abs(local(axis)) < 0.25) return false;
  VoxelKey nb = key;
  std::int64_t* c = axis == 0 ? &nb.x : (axis == 1 ? &nb.y : &nb.z);
  *c += local(axis) > 0 ? 1 : -1;
  if (auto it = roots_.find(nb); it != roots_.end()) match_in(*it->second, p, cov, sigma_num, out, best_prob);
  return out.plane != nullptr;
}

std::size_t VoxelMap::prune(const Eigen::Vector3d& center, double radius) {
  const double r2 = radius * radius;
  std::size_t removed = 0;
  for (auto it = roots_.begin(); it != roots_.end();) {
    if ((it->second->center - center).squaredNorm() > r2) {
      it = roots_.erase(it);
      ++removed;
    } else {
      ++it;
    }
  }
  return removed;
}

namespace {
std::size_t count_planes(const Node& n) {
  if (!n.split) return n.plane.valid ? 1U : 0U;
  std::size_t k = 0;
  for (const auto& c : n.children) {
    if (c) k += count_planes(*c);
  }
  return k;
}
}  // namespace

std::size_t VoxelMap::plane_count() const {
  std::size_t k = 0;
  for (const auto& [key, node] : roots_) k += count_planes(*node);
  return k;
}

}  // namespace hylivo::lio
