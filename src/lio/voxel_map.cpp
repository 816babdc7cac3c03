#include <hylivo/lio/voxel_map.hpp>

#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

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
  std::uint64_t batch = 0;  ///< scratch of VoxelMap::insert(vector): epoch of the last batch
  int batch_group = 0;      ///< ... and this root's group in it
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
    // Request every child before descending: their loads overlap instead of missing one after another.
    for (const auto& c : n.children) {
      if (c) {
        __builtin_prefetch(&c->split);
        __builtin_prefetch(&c->plane.radius);
      }
    }
    for (const auto& c : n.children) {
      if (c) match_in(*c, p, cov, sigma_num, best, best_prob);
    }
    return;
  }
  if (!n.plane.valid) return;
  PlaneMatch m;
  if (!VoxelMap::within_gate(n.plane, p, cov, sigma_num, m)) return;
  // The most probable candidate wins; the densities are only needed once there are two (best_prob < 0:
  // the first candidate's is not computed yet).
  const auto density = [](const PlaneMatch& c) {
    return std::exp(-0.5 * c.distance * c.distance / c.variance) / std::sqrt(c.variance);
  };
  if (best.plane == nullptr) {
    best = m;
    best_prob = -1.0;
    return;
  }
  if (best_prob < 0.0) best_prob = density(best);
  const double prob = density(m);
  if (prob > best_prob) {
    best_prob = prob;
    best = m;
  }
}

}  // namespace

VoxelMap::RootTable::RootTable() : slots_(1024) {}
VoxelMap::RootTable::~RootTable() = default;
VoxelMap::RootTable::RootTable(RootTable&&) noexcept = default;
VoxelMap::RootTable& VoxelMap::RootTable::operator=(RootTable&&) noexcept = default;

VoxelMap::Node* VoxelMap::RootTable::find(const VoxelKey& key) const {
  const std::size_t mask = slots_.size() - 1;
  for (std::size_t i = home(key);; i = (i + 1) & mask) {
    const Entry& e = slots_[i];
    if (!e.node) return nullptr;
    if (e.key == key) return e.node.get();
  }
}

std::unique_ptr<VoxelMap::Node>& VoxelMap::RootTable::operator[](const VoxelKey& key) {
  if (2 * (size_ + 1) > slots_.size()) grow();  // load factor ≤ 1/2
  const std::size_t mask = slots_.size() - 1;
  std::size_t i = home(key);
  for (; slots_[i].node; i = (i + 1) & mask) {
    if (slots_[i].key == key) return slots_[i].node;
  }
  // New entry: the caller fills the node; an empty slot here would end probes
  // early, so it is created now.
  slots_[i].key = key;
  slots_[i].node = std::make_unique<Node>();
  ++size_;
  return slots_[i].node;
}

void VoxelMap::RootTable::grow() {
  std::vector<Entry> old(slots_.size() * 2);
  old.swap(slots_);
  const std::size_t mask = slots_.size() - 1;
  for (Entry& e : old) {
    if (!e.node) continue;
    std::size_t i = home(e.key);
    while (slots_[i].node) i = (i + 1) & mask;
    slots_[i] = std::move(e);
  }
}

template <class F>
std::size_t VoxelMap::RootTable::retain(F keep) {
  std::vector<Entry> old(slots_.size());
  old.swap(slots_);
  const std::size_t mask = slots_.size() - 1;
  std::size_t removed = 0;
  for (Entry& e : old) {
    if (!e.node) continue;
    if (!keep(*e.node)) {
      ++removed;
      continue;
    }
    std::size_t i = home(e.key);
    while (slots_[i].node) i = (i + 1) & mask;
    slots_[i] = std::move(e);
  }
  size_ -= removed;
  return removed;
}

VoxelMap::VoxelMap(const VoxelMapOptions& options) : options_(options) {}
VoxelMap::~VoxelMap() = default;

VoxelKey VoxelMap::key_of(const Eigen::Vector3d& p) const {
  const double inv = 1.0 / options_.voxel_size;
  return {static_cast<std::int64_t>(std::floor(p.x() * inv)), static_cast<std::int64_t>(std::floor(p.y() * inv)),
          static_cast<std::int64_t>(std::floor(p.z() * inv))};
}

VoxelMap::Node& VoxelMap::root_for_insert(const VoxelKey& key) {
  auto& slot = roots_[key];
  if (slot->half == 0.0) {  // new root
    slot->half = 0.5 * options_.voxel_size;
    slot->center = (Eigen::Vector3d(static_cast<double>(key.x), static_cast<double>(key.y),
                                    static_cast<double>(key.z)) +
                    Eigen::Vector3d::Constant(0.5)) *
                   options_.voxel_size;
  }
  return *slot;
}

void VoxelMap::insert(const PointWithCov& pc) {
  ++epoch_;
  insert_into(root_for_insert(key_of(pc.p)), pc, options_);
}

void VoxelMap::insert(const std::vector<PointWithCov>& points) {
  ++epoch_;
  // Group the points by root voxel (groups numbered in order of first
  // appearance, points in scan order within a group), then fill the roots in
  // parallel: each root only sees its own points, in the same order as a
  // serial insert, so the map does not depend on the thread schedule.
  const std::size_t n = points.size();
  group_of_.resize(n);
  group_roots_.clear();
  // The existing roots are looked up in parallel (read-only); only new ones are created in the serial pass.
  found_.resize(n);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1024), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) found_[i] = roots_.find(key_of(points[i].p));
  });
  for (std::size_t i = 0; i < n; ++i) {
    Node& r = found_[i] != nullptr ? *found_[i] : root_for_insert(key_of(points[i].p));
    if (r.batch != epoch_) {
      r.batch = epoch_;
      r.batch_group = static_cast<int>(group_roots_.size());
      group_roots_.push_back(&r);
    }
    group_of_[i] = r.batch_group;
  }
  const std::size_t groups = group_roots_.size();
  group_begin_.assign(groups + 1, 0);
  for (const int g : group_of_) ++group_begin_[static_cast<std::size_t>(g) + 1];
  for (std::size_t g = 0; g < groups; ++g) group_begin_[g + 1] += group_begin_[g];
  order_.resize(n);
  fill_.assign(group_begin_.begin(), group_begin_.end() - 1);
  for (std::size_t i = 0; i < n; ++i) order_[fill_[static_cast<std::size_t>(group_of_[i])]++] = i;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, groups, 16), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t g = r.begin(); g != r.end(); ++g) {
      for (std::size_t k = group_begin_[g]; k < group_begin_[g + 1]; ++k) {
        insert_into(*group_roots_[g], points[order_[k]], options_);
      }
    }
  });
}

bool VoxelMap::within_gate(const Plane& plane, const Eigen::Vector3d& p, const Eigen::Matrix3d& cov, double sigma_num,
                           PlaneMatch& out) {
  // The distance and the in-plane check first: most leaves of a root fail there, before the variance's
  // quadratic forms.
  const Eigen::Vector3d d = p - plane.center;
  const double distance = plane.normal.dot(d);
  const double in_plane2 = d.squaredNorm() - distance * distance;
  if (in_plane2 > 9.0 * plane.radius * plane.radius) return false;
  const double plane_variance = plane_variance_at(plane, d);
  const double variance = plane_variance + plane.normal.dot(cov * plane.normal);
  if (std::abs(distance) > sigma_num * std::sqrt(variance)) return false;
  out = {&plane, distance, variance, plane_variance};
  return true;
}

const VoxelMap::Node* VoxelMap::root(const VoxelKey& key) const {
  return roots_.find(key);
}

bool VoxelMap::match(const Eigen::Vector3d& p, const Eigen::Matrix3d& cov, double sigma_num,
                     PlaneMatch& out) const {
  MatchCache cache;
  return match(p, cov, sigma_num, out, cache);
}

bool VoxelMap::match(const Eigen::Vector3d& p, const Eigen::Matrix3d& cov, double sigma_num, PlaneMatch& out,
                     MatchCache& cache) const {
  const VoxelKey key = key_of(p);
  if (cache.epoch != epoch_ || !(cache.key == key)) {
    cache.epoch = epoch_;
    cache.key = key;
    cache.root = root(key);
    cache.has_neighbour = false;
  }
  double best_prob = 0.0;
  out = PlaneMatch{};
  if (cache.root != nullptr) match_in(*cache.root, p, cov, sigma_num, out, best_prob);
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
  if (!cache.has_neighbour || !(cache.neighbour_key == nb)) {
    cache.neighbour_key = nb;
    cache.neighbour = root(nb);
    cache.has_neighbour = true;
  }
  if (cache.neighbour != nullptr) match_in(*cache.neighbour, p, cov, sigma_num, out, best_prob);
  return out.plane != nullptr;
}

std::size_t VoxelMap::prune(const Eigen::Vector3d& center, double radius) {
  ++epoch_;
  const double r2 = radius * radius;
  return roots_.retain([&](const Node& n) { return (n.center - center).squaredNorm() <= r2; });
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
  roots_.for_each([&](const Node& n) { k += count_planes(n); });
  return k;
}

}  // namespace hylivo::lio
