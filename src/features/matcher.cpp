#include <algorithm>

#include <hylivo/features/features.hpp>

namespace hylivo::features {

void Matcher::match_rows(const Features& a, std::span<const int> rows_a, const Features& b, std::vector<Match>& out) {
  match(a, b, out);
  std::erase_if(out, [&](const Match& m) { return !std::binary_search(rows_a.begin(), rows_a.end(), m.index_a); });
}

}  // namespace hylivo::features
