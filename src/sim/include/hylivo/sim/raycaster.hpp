#pragma once
// Embree 3 scene of one triangle mesh: closest-hit and occlusion queries.
// Thread-safe for concurrent queries once built.
#include <cstdint>
#include <limits>
#include <memory>

#include <Eigen/Core>

#include <hylivo/sim/mesh.hpp>

namespace hylivo::sim {

struct Ray {
  Eigen::Vector3f origin = Eigen::Vector3f::Zero();
  Eigen::Vector3f dir = Eigen::Vector3f::UnitX();  ///< unit length
  float tnear = 0.F;
  float tfar = std::numeric_limits<float>::infinity();
};

struct Hit {
  float t = -1.F;                  ///< distance along the ray; < 0: no hit
  std::uint32_t triangle = 0;
  Eigen::Vector3f normal = Eigen::Vector3f::UnitZ();  ///< unit geometric normal facing the ray
  [[nodiscard]] bool valid() const { return t >= 0.F; }
};

class RayCaster {
 public:
  /// Builds the BVH (throws hylivo::Error kInternal when Embree fails).
  explicit RayCaster(const Mesh& mesh);
  ~RayCaster();
  RayCaster(const RayCaster&) = delete;
  RayCaster& operator=(const RayCaster&) = delete;

  /// Closest hits of n rays (coherent batches go through rtcIntersect1M).
  void intersect(const Ray* rays, Hit* hits, std::size_t n) const;
  [[nodiscard]] Hit intersect(const Ray& ray) const;
  /// True when something lies on the ray between tnear and tfar.
  [[nodiscard]] bool occluded(const Ray& ray) const;

  [[nodiscard]] const Mesh& mesh() const { return mesh_; }
  /// Rays cast so far (all threads).
  [[nodiscard]] std::uint64_t rays_cast() const;

 private:
  struct Impl;
  const Mesh& mesh_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hylivo::sim
