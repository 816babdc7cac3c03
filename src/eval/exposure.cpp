#include <hylivo/eval/exposure.hpp>

#include <cmath>
#include <limits>
#include <vector>

#include <hylivo/common/error.hpp>

namespace hylivo::eval {
namespace {

struct Fit {
  double r = std::numeric_limits<double>::quiet_NaN();
  double slope = std::numeric_limits<double>::quiet_NaN();
  double sd_x = 0.0;
};

// Regression of y on x.
Fit fit(const std::vector<double>& x, const std::vector<double>& y) {
  const auto n = static_cast<double>(x.size());
  double mx = 0.0, my = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    mx += x[i];
    my += y[i];
  }
  mx /= n;
  my /= n;
  double sxx = 0.0, syy = 0.0, sxy = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
    sxy += (x[i] - mx) * (y[i] - my);
  }
  Fit f;
  f.sd_x = std::sqrt(sxx / n);
  if (sxx > 1e-12 * n) f.slope = sxy / sxx;
  if (sxx > 1e-12 * n && syy > 0.0) f.r = sxy / std::sqrt(sxx * syy);
  return f;
}

}  // namespace

ExposureTracking exposure_tracking(std::span<const double> stamps_s, std::span<const double> tau,
                                   std::span<const double> brightness, double window_s) {
  const std::size_t n = stamps_s.size();
  if (tau.size() != n || brightness.size() != n) fail(ErrorCode::kBadData, "exposure tracking: sizes differ");
  if (n < 3) fail(ErrorCode::kBadData, "exposure tracking: {} images, need at least 3", n);
  std::vector<double> lt(n), lb(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!(tau[i] > 0.0) || !(brightness[i] > 0.0) || !std::isfinite(tau[i]) || !std::isfinite(brightness[i])) {
      fail(ErrorCode::kBadData, "exposure tracking: inverse exposure {} or brightness {} at t={:.3f} s is not positive",
           tau[i], brightness[i], stamps_s[i]);
    }
    if (i > 0 && !(stamps_s[i] > stamps_s[i - 1])) {
      fail(ErrorCode::kBadData, "exposure tracking: stamps must increase (t={:.3f} s)", stamps_s[i]);
    }
    lt[i] = std::log(tau[i]);
    lb[i] = -std::log(brightness[i]);
  }
  ExposureTracking out;
  out.n = n;
  out.window_s = window_s;
  const Fit levels = fit(lb, lt);
  out.corr_levels = levels.r;
  out.slope_levels = levels.slope;
  out.sd_log_b = levels.sd_x;
  // Changes: each image against the first one at least window_s later.
  std::vector<double> dt, db;
  std::size_t j = 0;
  for (std::size_t i = 0; i < n; ++i) {
    while (j < n && stamps_s[j] < stamps_s[i] + window_s - 1e-6) ++j;
    if (j >= n) break;
    dt.push_back(lt[j] - lt[i]);
    db.push_back(lb[j] - lb[i]);
  }
  if (dt.size() >= 3) {
    const Fit changes = fit(db, dt);
    out.corr_changes = changes.r;
    out.slope_changes = changes.slope;
  } else {
    out.corr_changes = out.slope_changes = std::numeric_limits<double>::quiet_NaN();
  }
  return out;
}

}  // namespace hylivo::eval
