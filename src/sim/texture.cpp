#include <algorithm>
#include <cmath>

#include <hylivo/sim/rng.hpp>
#include <hylivo/sim/texture.hpp>

namespace hylivo::sim {
namespace {

constexpr int kOctaves = 7;
/// cos, sin of the per-octave lattice rotations (0.0, 0.72, 1.44, ... rad).
constexpr float kRot[kOctaves][2] = {{1.F, 0.F},           {0.7518F, 0.6594F},  {0.1304F, 0.9915F}, {-0.5557F, 0.8314F},
                                     {-0.9660F, 0.2586F}, {-0.8968F, -0.4425F}, {-0.3824F, -0.9240F}};

inline std::uint32_t lattice_hash(std::int32_t ix, std::int32_t iy, std::uint32_t layer, std::uint64_t seed) {
  std::uint64_t h = seed ^ (static_cast<std::uint64_t>(layer) << 48U);
  h ^= static_cast<std::uint64_t>(static_cast<std::uint32_t>(ix)) * 0x9E3779B185EBCA87ULL;
  h ^= static_cast<std::uint64_t>(static_cast<std::uint32_t>(iy)) * 0xC2B2AE3D27D4EB4FULL;
  h ^= h >> 29U;
  h *= 0xBF58476D1CE4E5B9ULL;
  h ^= h >> 32U;
  return static_cast<std::uint32_t>(h);
}

inline float fade(float t) { return t * t * t * (t * (t * 6.F - 15.F) + 10.F); }

inline float smoothstep(float a, float b, float x) {
  const float t = std::clamp((x - a) / (b - a), 0.F, 1.F);
  return t * t * (3.F - 2.F * t);
}

/// Surface coordinates: drop the dominant axis of the normal.
inline Eigen::Vector2f surface_uv(const Eigen::Vector3f& p, const Eigen::Vector3f& n) {
  const Eigen::Vector3f a = n.cwiseAbs();
  if (a.z() >= a.x() && a.z() >= a.y()) return {p.x(), p.y()};
  if (a.y() >= a.x()) return {p.x(), p.z()};
  return {p.y(), p.z()};
}

}  // namespace

float Texture::value_noise(float x, float y, std::uint32_t layer) const {
  const float fx = std::floor(x), fy = std::floor(y);
  const auto ix = static_cast<std::int32_t>(fx), iy = static_cast<std::int32_t>(fy);
  const float tx = fade(x - fx), ty = fade(y - fy);
  constexpr float kScale = 2.F / 4294967295.F;
  const float v00 = static_cast<float>(lattice_hash(ix, iy, layer, seed_)) * kScale - 1.F;
  const float v10 = static_cast<float>(lattice_hash(ix + 1, iy, layer, seed_)) * kScale - 1.F;
  const float v01 = static_cast<float>(lattice_hash(ix, iy + 1, layer, seed_)) * kScale - 1.F;
  const float v11 = static_cast<float>(lattice_hash(ix + 1, iy + 1, layer, seed_)) * kScale - 1.F;
  const float a = v00 + (v10 - v00) * tx;
  const float b = v01 + (v11 - v01) * tx;
  return a + (b - a) * ty;
}

float Texture::pattern(const Material& m, const Eigen::Vector3f& p, const Eigen::Vector3f& n,
                       float footprint_m) const {
  const Eigen::Vector2f uv = surface_uv(p, n);
  // Natural images have an amplitude spectrum ~ 1/f: equal energy per octave, so every
  // octave gets (nearly) the same amplitude.
  float sum = 0.F, norm2 = 0.F, amp = 1.F, wavelength = m.scale_m;
  for (int k = 0; k < kOctaves; ++k) {
    // Fade octaves whose wavelength approaches the pixel footprint (their mean is 0).
    const float weight = std::clamp(wavelength / (3.F * footprint_m) - 1.F, 0.F, 1.F);
    norm2 += amp * amp;
    if (weight > 0.F) {
      // Each octave on its own rotated lattice: no axis-aligned block structure.
      const float f = 1.F / wavelength;
      const float x = (kRot[k][0] * uv.x() - kRot[k][1] * uv.y()) * f + 17.3F * static_cast<float>(k);
      const float y = (kRot[k][1] * uv.x() + kRot[k][0] * uv.y()) * f;
      sum += weight * amp * value_noise(x, y, static_cast<std::uint32_t>(k));
    }
    amp *= 0.9F;
    wavelength *= 0.5F;
  }
  const float fbm = sum / std::sqrt(norm2);
  const float s1 = 1.F / (0.8F * m.scale_m);
  const float stain_field =
      value_noise(uv.x() * s1, uv.y() * s1, 40U) + 0.5F * value_noise(2.3F * uv.x() * s1, 2.3F * uv.y() * s1, 42U);
  const float stain = smoothstep(0.3F, 0.7F, stain_field);
  return (1.F + m.contrast * fbm) * (1.F - m.stains * stain);
}

Eigen::Vector3f Texture::albedo(const Material& m, const Eigen::Vector3f& p, const Eigen::Vector3f& n,
                                float footprint_m) const {
  const float f = pattern(m, p, n, footprint_m);
  const Eigen::Vector2f uv = surface_uv(p, n);
  const float hue = 0.15F * value_noise(uv.x() / m.scale_m, uv.y() / m.scale_m, 41U);
  Eigen::Vector3f c = m.albedo * f;
  c.x() *= 1.F + hue;
  c.z() *= 1.F - hue;
  return c.cwiseMax(0.01F).cwiseMin(0.98F);
}

float Texture::grey(const Material& m, const Eigen::Vector3f& p, const Eigen::Vector3f& n,
                    float footprint_m) const {
  const Eigen::Vector3f c = albedo(m, p, n, footprint_m);
  return 0.2126F * c.x() + 0.7152F * c.y() + 0.0722F * c.z();
}

}  // namespace hylivo::sim
