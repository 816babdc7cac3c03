// A light switch in a LiDAR-degenerate corridor (the simulator's `corridor`):
// the ceiling lamps go off for 1.5 s (the image ×6.5 darker between two
// frames, the headlamp stays on). The sparse-direct update must keep its
// patches through it: FAST-LIVO2's gate at the predicted inverse exposure
// rejects nearly all of them, and the estimate then drifts along the axis.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>

#include <hylivo/io/sensor_stream.hpp>
#include <hylivo/pipeline/odometry.hpp>
#include <hylivo/sim/simulator.hpp>

namespace hylivo::pipeline {
namespace {

namespace fs = std::filesystem;

constexpr double kSwitchOffS = 6.0, kDarkS = 1.5;

struct Collect : OutputSink {
  std::vector<FrameStats> frames;
  void on_pose(const StampedPose&) override {}
  void on_frame(const FrameStats& f) override { frames.push_back(f); }
};

class LightSwitch : public ::testing::Test {
 protected:
  static fs::path dir() {
    return fs::path(HYLIVO_BINARY_DIR) / "light_switch" / ("corridor-" + std::to_string(::getpid()));
  }
  static void SetUpTestSuite() {
    fs::remove_all(dir());
    sim::ScenarioOptions o;
    o.scenario = "corridor";
    o.seed = 3;
    o.duration_s = kSwitchOffS + kDarkS + 0.5;
    o.overrides = {"corridor.lamps_off_s=[" + std::to_string(kSwitchOffS) + "]",
                   "corridor.lamps_dark_s=[" + std::to_string(kDarkS) + "]", "illumination.low_light=0",
                   "camera.width=320", "camera.height=240", "camera.fx=200", "camera.fy=200", "camera.cx=159.5",
                   "camera.cy=119.5"};
    sim::simulate(o, dir());
  }
  static void TearDownTestSuite() {
    std::error_code ignored;
    fs::remove_all(dir(), ignored);
  }

  /// Mean patches used per camera frame in [a, b) s of sequence time.
  static double patches_used(const std::vector<FrameStats>& frames, double a, double b) {
    double sum = 0.0;
    int n = 0;
    for (const FrameStats& f : frames) {
      const double t = to_seconds(f.stamp) - 1000.0;  // sequence time 0 is ROS time 1000 s
      if (f.kind != StepKind::kCamera || t < a || t >= b) continue;
      sum += f.has(Column::kVioPatchesUsed) ? f.get(Column::kVioPatchesUsed) : 0.0;
      ++n;
    }
    return n > 0 ? sum / n : 0.0;
  }

  static std::vector<FrameStats> run(double exposure_step, int illumination_window_px) {
    Config config = load_config((dir() / "config.yaml").string());
    config.frontend = Frontend::kSd;
    config.vio.exposure_step = exposure_step;
    config.vio.illumination_window_px = illumination_window_px;
    Collect sink;
    Odometry odometry(config, sink);
    io::StreamOptions options;
    io::SensorStream stream({dir() / "sequence.bag"}, config.sensors, options);
    io::SensorMessage message;
    while (stream.next(message)) odometry.push(message);
    odometry.finish();
    return sink.frames;
  }
};

// The defaults: the illumination normalisation divides each image by its local mean, so the switch
// leaves the texture; the patches stay above half of those before it (the corridor issue's target).
TEST_F(LightSwitch, PatchesSurviveASixfoldDarkerFrame) {
  const std::vector<FrameStats> frames = run(1.5, vio::VioConfig{}.illumination_window_px);
  const double before = patches_used(frames, kSwitchOffS - 1.0, kSwitchOffS);
  const double first = patches_used(frames, kSwitchOffS + 0.05, kSwitchOffS + 0.5);
  const double dark = patches_used(frames, kSwitchOffS + 0.05, kSwitchOffS + kDarkS);
  const double after = patches_used(frames, kSwitchOffS + kDarkS + 0.05, kSwitchOffS + kDarkS + 0.5);
  std::printf("patches used: %.0f before the switch, %.0f in its first 0.5 s, %.0f over the dark %.1f s, %.0f after\n",
              before, first, dark, kDarkS, after);
  ASSERT_GT(before, 20.0);
  EXPECT_GT(first, 0.5 * before);
  EXPECT_GT(dark, 0.5 * before);
  EXPECT_GT(after, 0.5 * before);
}

// On raw images (vio.illumination_window_px 0) the step detection alone: the frames right after the switch
// keep a good share of the patches (those the headlamp lights change less than the global step and fail
// the gate at it: 41 % here, 56 % at 640x480 on seed 1); through the dark period the count then falls as the
// lit points leave the view (no new points: the gradients are 6.5x weaker), and it is back after the lamps
// return. Without the step detection 9 % remain.
TEST_F(LightSwitch, OnRawImagesTheStepDetectionKeepsThem) {
  const std::vector<FrameStats> frames = run(1.5, 0);
  const double before = patches_used(frames, kSwitchOffS - 1.0, kSwitchOffS);
  const double first = patches_used(frames, kSwitchOffS + 0.05, kSwitchOffS + 0.5);
  const double dark = patches_used(frames, kSwitchOffS + 0.05, kSwitchOffS + kDarkS);
  const double after = patches_used(frames, kSwitchOffS + kDarkS + 0.05, kSwitchOffS + kDarkS + 0.5);
  std::printf("patches used: %.0f before the switch, %.0f in its first 0.5 s, %.0f over the dark %.1f s, %.0f after\n",
              before, first, dark, kDarkS, after);
  ASSERT_GT(before, 20.0);
  EXPECT_GT(first, 0.35 * before);
  EXPECT_GT(dark, 0.25 * before);
  EXPECT_GT(after, 0.5 * before);
}

// FAST-LIVO2's behaviour (raw images, no step detection) loses them: the tests above can fail.
TEST_F(LightSwitch, WithoutStepDetectionTheGateRejectsThem) {
  const std::vector<FrameStats> frames = run(0.0, 0);
  const double before = patches_used(frames, kSwitchOffS - 1.0, kSwitchOffS);
  const double first = patches_used(frames, kSwitchOffS + 0.05, kSwitchOffS + 0.5);
  std::printf("without step detection: %.0f before, %.0f in the first 0.5 s of the dark\n", before, first);
  EXPECT_LT(first, 0.15 * before);
}

}  // namespace
}  // namespace hylivo::pipeline
