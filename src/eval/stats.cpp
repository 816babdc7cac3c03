#include <hylivo/eval/stats.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include <hylivo/common/error.hpp>

namespace hylivo::eval {

ErrorStats compute_stats(std::span<const double> errors) {
  if (errors.empty()) fail(ErrorCode::kBadData, "eval: no errors to summarise (no associated poses)");
  ErrorStats s;
  s.n = errors.size();
  const double n = static_cast<double>(s.n);
  double sum = 0.0;
  double sum_sq = 0.0;
  s.min = errors.front();
  s.max = errors.front();
  for (const double e : errors) {
    sum += e;
    sum_sq += e * e;
    s.min = std::min(s.min, e);
    s.max = std::max(s.max, e);
  }
  s.mean = sum / n;
  s.rmse = std::sqrt(sum_sq / n);
  double var = 0.0;
  for (const double e : errors) var += (e - s.mean) * (e - s.mean);
  s.std = std::sqrt(var / n);
  std::vector<double> sorted(errors.begin(), errors.end());
  const std::size_t mid = s.n / 2;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(mid), sorted.end());
  s.median = sorted[mid];
  if (s.n % 2 == 0) {
    const double lower = *std::max_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(mid));
    s.median = 0.5 * (s.median + lower);
  }
  return s;
}

}  // namespace hylivo::eval
