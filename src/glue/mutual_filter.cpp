#include <hylivo/glue/mutual_filter.hpp>

#include <cmath>
#include <limits>

namespace hylivo::glue {

void MutualFilter::run(const CRef& scores, float threshold) {
  const auto m = static_cast<std::size_t>(scores.rows());
  const auto n = static_cast<std::size_t>(scores.cols());
  argmax0_.assign(m, 0);
  max0_.assign(m, -std::numeric_limits<float>::infinity());
  argmax1_.assign(n, 0);
  max1_.assign(n, -std::numeric_limits<float>::infinity());
  for (std::size_t i = 0; i < m; ++i) {
    const float* row = scores.row(static_cast<Eigen::Index>(i)).data();
    for (std::size_t j = 0; j < n; ++j) {
      const float s = row[j];
      if (s > max0_[i]) {
        max0_[i] = s;
        argmax0_[i] = static_cast<int>(j);
      }
      if (s > max1_[j]) {
        max1_[j] = s;
        argmax1_[j] = static_cast<int>(i);
      }
    }
  }
  matches0.assign(m, -1);
  matches1.assign(n, -1);
  scores0.assign(m, 0.F);
  scores1.assign(n, 0.F);
  if (n == 0) return;
  for (std::size_t i = 0; i < m; ++i) {
    const int j = argmax0_[i];
    if (argmax1_[static_cast<std::size_t>(j)] != static_cast<int>(i)) continue;  // not mutual
    scores0[i] = std::exp(max0_[i]);
    scores1[static_cast<std::size_t>(j)] = scores0[i];
    if (scores0[i] > threshold) {
      matches0[i] = j;
      matches1[static_cast<std::size_t>(j)] = static_cast<int>(i);
    }
  }
}

}  // namespace hylivo::glue
