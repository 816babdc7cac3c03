#pragma once
// Probabilistic voxel map (VoxelMap / FAST-LIVO2, DESIGN.md §4): a hash of
// root voxels, each an octree of up to `max_layer` extra layers. A node fits a
// plane with a 6×6 (normal, centre) covariance once it holds more than
// `plane_min_points` points, refits as points arrive, freezes after
// `max_points_per_node`, and splits into eight children when it is not planar.
// Lookup (`match`) is read-only and safe to call from several threads.
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include <hylivo/common/hash.hpp>
#include <hylivo/lio/plane.hpp>

namespace hylivo::lio {

struct VoxelMapOptions {
  double voxel_size = 0.5;
  int max_layer = 2;
  int plane_min_points = 5;
  int max_points_per_node = 50;
  double planarity_threshold = 0.001;
  int refit_every = 5;  ///< refit a growing plane after this many new points
};

struct VoxelKey {
  std::int64_t x = 0, y = 0, z = 0;
  bool operator==(const VoxelKey&) const = default;
};
struct VoxelKeyHash {
  /// Packs 21 bits per axis and mixes them (splitmix64 finaliser): the
  /// classic xor of prime multiples collides heavily on the small, dense
  /// integer keys of a local map and made lookups walk long bucket chains.
  std::size_t operator()(const VoxelKey& k) const noexcept {
    const std::uint64_t packed = (static_cast<std::uint64_t>(k.x) & 0x1FFFFF) << 42 |
                                 (static_cast<std::uint64_t>(k.y) & 0x1FFFFF) << 21 |
                                 (static_cast<std::uint64_t>(k.z) & 0x1FFFFF);
    return static_cast<std::size_t>(mix_bits(packed));
  }
};

/// The best plane for a point: the one with the highest likelihood among those
/// whose residual lies within `sigma_num` σ and within 3 plane radii.
struct PlaneMatch {
  const Plane* plane = nullptr;
  double distance = 0.0;
  double variance = 0.0;        ///< plane part + the query covariance along the normal
  double plane_variance = 0.0;  ///< the plane part alone (plane_variance_at)
};

class VoxelMap {
 public:
  struct Node;
  /// Memo of the root voxels one point looked up last (its own and the
  /// neighbour across the nearest face). It stays valid while the map is
  /// unchanged, so the iterations of one update hash each point only once.
  struct MatchCache {
    std::uint64_t epoch = 0;
    VoxelKey key, neighbour_key;
    const Node* root = nullptr;
    const Node* neighbour = nullptr;
    bool has_neighbour = false;
  };

  explicit VoxelMap(const VoxelMapOptions& options);
  ~VoxelMap();
  VoxelMap(const VoxelMap&) = delete;
  VoxelMap& operator=(const VoxelMap&) = delete;

  /// Adds points (world frame, with world-frame covariance); root voxels are
  /// filled in parallel (TBB), with the same result as inserting one by one.
  void insert(const std::vector<PointWithCov>& points);
  void insert(const PointWithCov& point);
  /// Finds the plane matching p (world frame, covariance cov); false if none.
  bool match(const Eigen::Vector3d& p, const Eigen::Matrix3d& cov, double sigma_num, PlaneMatch& out) const;
  /// The same, reusing (and refreshing) the point's root-voxel memo.
  bool match(const Eigen::Vector3d& p, const Eigen::Matrix3d& cov, double sigma_num, PlaneMatch& out,
             MatchCache& cache) const;
  /// Whether p (covariance cov) lies on `plane` within its reach (3 radii in the plane) and within sigma_num σ
  /// of it: the test match applies to every leaf plane; fills out.
  static bool within_gate(const Plane& plane, const Eigen::Vector3d& p, const Eigen::Matrix3d& cov, double sigma_num,
                          PlaneMatch& out);
  /// Drops root voxels whose centre is farther than `radius` from `center`.
  std::size_t prune(const Eigen::Vector3d& center, double radius);

  [[nodiscard]] std::size_t root_voxels() const { return roots_.size(); }
  [[nodiscard]] std::size_t plane_count() const;
  [[nodiscard]] VoxelKey key_of(const Eigen::Vector3d& p) const;
  [[nodiscard]] const VoxelMapOptions& options() const { return options_; }

 private:
  [[nodiscard]] const Node* root(const VoxelKey& key) const;
  Node& root_for_insert(const VoxelKey& key);

  VoxelMapOptions options_;
  std::uint64_t epoch_ = 1;  ///< changes whenever the map does (invalidates MatchCache)
  /// Root voxels: open addressing with linear probing, keys stored inline, so
  /// that a lookup costs one cache line rather than a bucket-chain walk.
  class RootTable {
   public:
    RootTable();
    ~RootTable();
    RootTable(RootTable&&) noexcept;
    RootTable& operator=(RootTable&&) noexcept;
    [[nodiscard]] Node* find(const VoxelKey& key) const;
    /// The slot of `key`, inserted empty (null) if absent.
    std::unique_ptr<Node>& operator[](const VoxelKey& key);
    [[nodiscard]] std::size_t size() const { return size_; }
    /// Keeps the entries for which keep(node) is true.
    template <class F>
    std::size_t retain(F keep);
    template <class F>
    void for_each(F f) const {
      for (const Entry& e : slots_) {
        if (e.node) f(*e.node);
      }
    }

   private:
    struct Entry {
      VoxelKey key;
      std::unique_ptr<Node> node;  ///< null: empty slot
    };
    [[nodiscard]] std::size_t home(const VoxelKey& key) const { return VoxelKeyHash{}(key) & (slots_.size() - 1); }
    void grow();
    std::vector<Entry> slots_;
    std::size_t size_ = 0;
  };
  RootTable roots_;
  // Scratch of insert(vector), kept to avoid allocating per scan.
  std::vector<int> group_of_;
  std::vector<Node*> group_roots_;
  std::vector<Node*> found_;  ///< per point: its root if it existed before this insert
  std::vector<std::size_t> group_begin_, fill_, order_;
};

}  // namespace hylivo::lio
