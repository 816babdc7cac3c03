#pragma once
// Deterministic random numbers for the simulator. Two flavours:
//  - counter-based (hash of a key): the noise of pixel i in frame k is a pure
//    function of (seed, stream, k, i), so parallel loops give identical output
//    whatever the thread schedule;
//  - a small sequential generator (IMU noise and bias random walks).
#include <cmath>
#include <cstdint>

#include <hylivo/common/hash.hpp>

namespace hylivo::sim {

/// splitmix64 finaliser: a bijective 64-bit mixer.
constexpr std::uint64_t mix64(std::uint64_t x) { return mix_bits(x + 0x9E3779B97F4A7C15ULL); }

constexpr std::uint64_t hash_key(std::uint64_t a, std::uint64_t b) { return mix64(a ^ mix64(b)); }
constexpr std::uint64_t hash_key(std::uint64_t a, std::uint64_t b, std::uint64_t c) {
  return hash_key(hash_key(a, b), c);
}
constexpr std::uint64_t hash_key(std::uint64_t a, std::uint64_t b, std::uint64_t c, std::uint64_t d) {
  return hash_key(hash_key(a, b, c), d);
}

/// Uniform in [0, 1) from a hash.
constexpr double unit_from_hash(std::uint64_t h) { return static_cast<double>(h >> 11U) * 0x1.0p-53; }

/// Standard normal from a key (Box-Muller on two derived uniforms).
inline double gaussian_from_key(std::uint64_t key) {
  const double u1 = unit_from_hash(mix64(key)) + 0x1.0p-54;
  const double u2 = unit_from_hash(mix64(key ^ 0xA5A5A5A5A5A5A5A5ULL));
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

/// Sequential generator (state advanced by a Weyl step, output mixed).
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(mix64(seed)) {}
  std::uint64_t next() {
    state_ += 0x9E3779B97F4A7C15ULL;
    return mix64(state_);
  }
  double uniform() { return unit_from_hash(next()); }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  double gaussian() { return gaussian_from_key(next()); }

 private:
  std::uint64_t state_;
};

/// Stream identifiers, so different sensors never share noise.
enum class NoiseStream : std::uint64_t { kImu = 1, kLidar = 2, kCamera = 3, kWorld = 4, kTexture = 5, kMotion = 6 };

}  // namespace hylivo::sim
