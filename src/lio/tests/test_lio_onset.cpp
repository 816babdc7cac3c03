// The motion onset (issue 20): on a short simulated hall run (`steady`, biased
// IMU, 2 s at rest), the LIO error of the first 3 s after the motion starts
// must not stand out from the rest of the run (APE after SE(3) alignment over
// the whole run). With the defaults (plane_threshold 0.001, gate_min_sigma_m
// 0.01, point_variance_scale 50) and every scan at rest added to the map
// (lio.map_min_motion_m = map_min_rotation_deg = 0, the insertion before issue
// 20) this run has 22 mm in the first 3 s of motion and 9.3 mm after (ratio
// 2.4, APE 15.4 mm); with scans added only after motion 1.9 / 1.7 mm (ratio
// 1.15, APE 2.2 mm). (With the defaults before, 0.01 / 0.02 / 100, the
// excursion only showed with lio.scale_by_plane_points: ratio 4.0.)
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include <unistd.h>

#include <gtest/gtest.h>

#include <hylivo/eval/metrics.hpp>
#include <hylivo/io/sensor_stream.hpp>
#include <hylivo/io/trajectory_io.hpp>
#include <hylivo/pipeline/odometry.hpp>
#include <hylivo/sim/simulator.hpp>

namespace hylivo::lio {
namespace {

namespace fs = std::filesystem;

struct Collect : pipeline::OutputSink {
  std::vector<StampedPose> poses;
  void on_pose(const StampedPose& p) override { poses.push_back(p); }
  void on_frame(const FrameStats& /*f*/) override {}
};

double rms(double sum_sq, int n) { return n > 0 ? std::sqrt(sum_sq / n) : 0.0; }

TEST(LioOnset, FirstSecondsOfMotionNoWorseThanTwiceTheRest) {
  const fs::path dir = fs::path(HYLIVO_BINARY_DIR) / "lio_onset" / ("steady-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  sim::ScenarioOptions o;
  o.scenario = "steady";
  o.seed = 2;
  o.duration_s = 9.0;
  o.overrides = {"camera.enabled=false"};
  const sim::SimulationSummary summary = sim::simulate(o, dir);
  ASSERT_GT(summary.lidar_messages, 80U);
  const double rest_s = 2.0;  // steady's motion.rest_s

  pipeline::Config config = pipeline::load_config((dir / "config.yaml").string());
  config.frontend = pipeline::Frontend::kLio;
  Collect sink;
  {
    pipeline::Odometry odometry(config, sink);
    io::StreamOptions options;
    options.camera = false;
    io::SensorStream stream({dir / "sequence.bag"}, config.sensors, options);
    io::SensorMessage message;
    while (stream.next(message)) odometry.push(message);
    odometry.finish();
  }
  const auto truth = io::read_trajectory(dir / "groundtruth.tum", io::TrajectoryFormat::kTum);
  const eval::ApeResult ape = eval::compute_ape(truth, sink.poses);
  std::error_code ignored;
  fs::remove_all(dir, ignored);

  const double t0 = to_seconds(truth.front().stamp);
  double onset_sq = 0.0, later_sq = 0.0, still_sq = 0.0;
  int onset_n = 0, later_n = 0, still_n = 0;
  for (std::size_t i = 0; i < ape.errors.size(); ++i) {
    const double t = to_seconds(ape.ref[i].stamp) - t0;
    const double e2 = ape.errors[i] * ape.errors[i];
    if (t < rest_s) {
      still_sq += e2, ++still_n;
    } else if (t < rest_s + 3.0) {
      onset_sq += e2, ++onset_n;
    } else {
      later_sq += e2, ++later_n;
    }
  }
  const double onset = rms(onset_sq, onset_n), later = rms(later_sq, later_n), still = rms(still_sq, still_n);
  std::printf("steady 9 s: APE RMSE %.2f mm (max %.2f); at rest %.2f mm, first 3 s of motion %.2f mm, after %.2f mm\n",
              1e3 * ape.stats.rmse, 1e3 * ape.stats.max, 1e3 * still, 1e3 * onset, 1e3 * later);
  ASSERT_GT(onset_n, 20);
  ASSERT_GT(later_n, 20);
  EXPECT_LE(onset, 2.0 * later);
  EXPECT_LE(still, 2.0 * later);  // the poses at rest are not displaced from the moving run either
  EXPECT_LT(ape.stats.rmse, 0.01);
}

}  // namespace
}  // namespace hylivo::lio
