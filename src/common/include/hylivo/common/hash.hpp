#pragma once
// Bit mixing for open-addressing tables indexed by their low bits.
//
// A bare Fibonacci multiply (k * 0x9E37...) only carries bits upwards: its low
// bits depend on the key's low bits alone, so a table indexed by
// (k * c >> s) & mask ignores every key bit above the mask's width plus s.
// Packed voxel keys (x << 42 | y << 21 | z) then collide for every x along a
// line of equal (y, z), and linear probing walks those chains. The splitmix64
// finaliser mixes every input bit into every output bit.
#include <cstdint>

namespace hylivo {

[[nodiscard]] constexpr std::uint64_t mix_bits(std::uint64_t h) noexcept {
  h ^= h >> 30;
  h *= 0xBF58476D1CE4E5B9ULL;
  h ^= h >> 27;
  h *= 0x94D049BB133111EBULL;
  h ^= h >> 31;
  return h;
}

}  // namespace hylivo
