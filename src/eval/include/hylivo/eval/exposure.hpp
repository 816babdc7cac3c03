#pragma once
// How well an estimator's inverse exposure τ follows the camera's brightness
// changes (issue #3's check): with b = exposure · gain · uniform light (the
// simulator's exposure.csv), a patch lit steadily reads b times its radiance,
// so τ should be ∝ 1 / b. Compared as logs: log τ against −log b over the
// whole sequence (levels; the constant of proportionality drops out), and the
// changes of both over a window (a slow drift of τ's gauge drops out too).
#include <cstddef>
#include <span>

namespace hylivo::eval {

struct ExposureTracking {
  std::size_t n = 0;          ///< images compared
  double corr_levels = 0.0;   ///< Pearson r of log τ and −log b
  double slope_levels = 0.0;  ///< least-squares slope of log τ on −log b (1: τ follows fully)
  double corr_changes = 0.0;  ///< the same for the changes over `window_s`
  double slope_changes = 0.0;
  double window_s = 0.0;
  double sd_log_b = 0.0;      ///< spread of −log b (0: nothing to follow; r is then NaN)
};

/// stamps in seconds, increasing; τ > 0 and b > 0 per image. Throws
/// hylivo::Error(kBadData) on fewer than 3 images, mismatched sizes or
/// non-positive values.
ExposureTracking exposure_tracking(std::span<const double> stamps_s, std::span<const double> tau,
                                   std::span<const double> brightness, double window_s);

}  // namespace hylivo::eval
