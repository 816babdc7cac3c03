#pragma once
// Procedural albedo with natural-image statistics: value-noise octaves whose
// amplitude falls as 1/f (the spectrum of natural images), plus dark blob-like
// stains at a coarser scale. The lookup uses surface coordinates (the two world
// axes orthogonal to the dominant normal axis), so one world point always has
// one albedo; octaves finer than the pixel footprint are faded out (the
// integral over the pixel), which also keeps distant surfaces alias-free.
#include <cstdint>

#include <Eigen/Core>

#include <hylivo/sim/mesh.hpp>

namespace hylivo::sim {

class Texture {
 public:
  explicit Texture(std::uint64_t seed) : seed_(seed) {}

  /// Scalar albedo factor around 1 (mean 1 before clamping), footprint in metres.
  [[nodiscard]] float pattern(const Material& m, const Eigen::Vector3f& p, const Eigen::Vector3f& n,
                              float footprint_m) const;
  /// Linear RGB albedo of material m at p with normal n.
  [[nodiscard]] Eigen::Vector3f albedo(const Material& m, const Eigen::Vector3f& p, const Eigen::Vector3f& n,
                                       float footprint_m) const;
  /// Grey albedo (Rec. 709 luminance of albedo()).
  [[nodiscard]] float grey(const Material& m, const Eigen::Vector3f& p, const Eigen::Vector3f& n,
                           float footprint_m) const;

  /// Value noise in [-1, 1] on the 2D lattice of `layer` (smooth, C2 fade).
  [[nodiscard]] float value_noise(float x, float y, std::uint32_t layer) const;

 private:
  std::uint64_t seed_;
};

}  // namespace hylivo::sim
