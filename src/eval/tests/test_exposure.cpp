// exposure_tracking: correlation and slope of log τ against −log b, as levels
// and as changes over a window.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include <hylivo/common/error.hpp>
#include <hylivo/eval/exposure.hpp>

namespace hylivo::eval {
namespace {

struct Series {
  std::vector<double> t, tau, b;
};

// 20 Hz, 30 s; b swings by ±40 % over 4 s periods.
Series make(double follow, double drift_per_s) {
  Series s;
  for (int i = 0; i < 600; ++i) {
    const double t = 0.05 * i;
    const double b = std::exp(0.4 * std::sin(2.0 * M_PI * t / 4.0));
    s.t.push_back(t);
    s.b.push_back(b);
    s.tau.push_back(std::pow(b, -follow) * std::exp(drift_per_s * t));
  }
  return s;
}

TEST(ExposureTracking, FullFollowingGivesOneAndDriftOnlyHurtsTheLevels) {
  const Series a = make(1.0, 0.0);
  const ExposureTracking f = exposure_tracking(a.t, a.tau, a.b, 1.0);
  EXPECT_EQ(f.n, 600U);
  EXPECT_NEAR(f.corr_levels, 1.0, 1e-9);
  EXPECT_NEAR(f.slope_levels, 1.0, 1e-9);
  EXPECT_NEAR(f.corr_changes, 1.0, 1e-9);
  EXPECT_NEAR(f.slope_changes, 1.0, 1e-9);

  const Series half = make(0.5, 0.0);
  const ExposureTracking h = exposure_tracking(half.t, half.tau, half.b, 1.0);
  EXPECT_NEAR(h.slope_levels, 0.5, 1e-9);
  EXPECT_NEAR(h.corr_levels, 1.0, 1e-9);

  // A gauge drift of τ (−2 %/s): the levels decorrelate, the 1 s changes hardly.
  const Series d = make(1.0, -0.02);
  const ExposureTracking g = exposure_tracking(d.t, d.tau, d.b, 1.0);
  EXPECT_LT(g.corr_levels, 0.95);
  EXPECT_GT(g.corr_changes, 0.99);
}

TEST(ExposureTracking, NothingToFollowGivesNaNAndBadInputIsRefused) {
  Series c = make(1.0, 0.0);
  for (double& b : c.b) b = 2.0;
  const ExposureTracking f = exposure_tracking(c.t, c.tau, c.b, 1.0);
  EXPECT_TRUE(std::isnan(f.corr_levels));
  EXPECT_LT(f.sd_log_b, 1e-12);
  Series bad = make(1.0, 0.0);
  bad.tau[10] = 0.0;
  EXPECT_THROW((void)exposure_tracking(bad.t, bad.tau, bad.b, 1.0), Error);
  Series back = make(1.0, 0.0);
  back.t[10] = back.t[9];
  EXPECT_THROW((void)exposure_tracking(back.t, back.tau, back.b, 1.0), Error);
  EXPECT_THROW((void)exposure_tracking(std::vector<double>{0.0, 1.0}, std::vector<double>{1.0, 1.0},
                                       std::vector<double>{1.0, 1.0}, 1.0),
               Error);
}

}  // namespace
}  // namespace hylivo::eval
