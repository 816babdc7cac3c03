#pragma once
// Summary statistics of an error series, as evo reports them.
#include <cstddef>
#include <span>

namespace hylivo::eval {

struct ErrorStats {
  double rmse = 0.0;
  double mean = 0.0;
  double median = 0.0;
  double std = 0.0;  ///< population standard deviation (numpy's np.std)
  double min = 0.0;
  double max = 0.0;
  std::size_t n = 0;
};

/// rmse, mean, median (mean of the two middle values for even n), population
/// std, min, max. Throws hylivo::Error(kBadData) for an empty series.
ErrorStats compute_stats(std::span<const double> errors);

}  // namespace hylivo::eval
