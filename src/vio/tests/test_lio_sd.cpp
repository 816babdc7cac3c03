// LIO + sparse-direct end to end on a short LiDAR-degenerate corridor with a
// changing image gain: the camera update must pin the translation the LiDAR
// cannot see, and the inverse-exposure state must follow the gain.
#include <cstdio>

#include <gtest/gtest.h>

#include "lio_sd_run.hpp"

namespace hylivo::vio::testing {
namespace {

RunOptions corridor(bool with_sd) {
  RunOptions o;
  o.world = corridor_world();
  o.world.gyro_noise = 2e-3;
  o.world.accel_noise = 3e-2;
  o.lio.max_range_m = 12.0;
  o.lio.exposure_noise = 0.1;
  o.with_sd = with_sd;
  o.duration_s = 6.0;
  o.width = 320;
  o.height = 240;
  o.gain = [](double t) { return 1.0 + 0.25 * std::sin(1.2 * t); };
  return o;
}

TEST(LioSd, CameraPinsTheTranslationTheLidarCannotSee) {
  const RunResult lio = LioSdRun(corridor(false)).run();
  const RunResult sd = LioSdRun(corridor(true)).run();
  ASSERT_GT(sd.steps, 30);
  std::printf("per-axis RMSE (m): LIO %.4f %.4f %.4f, LIO+SD %.4f %.4f %.4f\n", lio.rmse_axis.x(), lio.rmse_axis.y(),
              lio.rmse_axis.z(), sd.rmse_axis.x(), sd.rmse_axis.y(), sd.rmse_axis.z());
  // LIO alone drifts most along the corridor axis. (With the consistent LiDAR
  // weighting the IMU carries it farther; the ratio varies between builds,
  // 3-6, as Eigen's vectorised sums depend on the heap alignment.)
  EXPECT_GT(lio.rmse_axis.x(), 2.0 * std::max(lio.rmse_axis.y(), lio.rmse_axis.z()));
  // The camera cuts that drift (0.20x with vio.patch_variance_scale 1000 on raw images).
  EXPECT_LT(sd.rmse_axis.x(), 0.3 * lio.rmse_axis.x());
  EXPECT_LT(sd.rmse_m, 0.05);
  EXPECT_GT(sd.mean_patches, 30.0);
}

// On raw images: the illumination normalisation (the default) divides the gain out before τ sees it.
TEST(LioSd, InverseExposureFollowsTheGain) {
  RunOptions options = corridor(true);
  options.vio.illumination_window_px = 0;
  const RunResult sd = LioSdRun(options).run();
  EXPECT_GT(sd.exposure_correlation, 0.99);
  EXPECT_LT(sd.exposure_max_rel_error, 0.05);
}

}  // namespace
}  // namespace hylivo::vio::testing
