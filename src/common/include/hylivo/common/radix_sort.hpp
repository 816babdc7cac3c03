#pragma once
// Stable LSD radix sort of (64-bit key, value) pairs by key, 8 bits a pass;
// passes over digits that are the same in every key are skipped (the keys of
// one scan's voxels share most of their high bits). Input already in value
// order gives the order std::sort gives the pairs.
#include <array>
#include <cstdint>
#include <utility>
#include <vector>

namespace hylivo {

template <class V>
void radix_sort_by_key(std::vector<std::pair<std::uint64_t, V>>& items, std::vector<std::pair<std::uint64_t, V>>& scratch) {
  const std::size_t n = items.size();
  if (n < 2) return;
  std::uint64_t varying = 0;
  for (const auto& it : items) varying |= it.first ^ items.front().first;
  scratch.resize(n);
  std::array<std::size_t, 256> start{};
  for (int shift = 0; shift < 64; shift += 8) {
    if (((varying >> shift) & 0xFFU) == 0) continue;
    start.fill(0);
    for (const auto& it : items) ++start[(it.first >> shift) & 0xFFU];
    std::size_t sum = 0;
    for (std::size_t& s : start) {
      const std::size_t c = s;
      s = sum;
      sum += c;
    }
    for (const auto& it : items) scratch[start[(it.first >> shift) & 0xFFU]++] = it;
    items.swap(scratch);
  }
}

}  // namespace hylivo
