// End to end: every available hybrid configuration on a short simulated
// sequence (the simulator's `steady` hall), through the bag reader and the
// pipeline, with an APE assertion against the LiDAR-inertial baseline
// (the do-no-harm target) and an absolute bound. Configurations
// whose weights are not installed are skipped, naming the missing file.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>

#include <unistd.h>

#include <gtest/gtest.h>

#include <hylivo/common/error.hpp>
#include <hylivo/eval/metrics.hpp>
#include <hylivo/io/sensor_stream.hpp>
#include <hylivo/io/trajectory_io.hpp>
#include <hylivo/pipeline/odometry.hpp>
#include <hylivo/sim/simulator.hpp>

namespace hylivo::hybrid {
namespace {

namespace fs = std::filesystem;

constexpr double kDurationS = 8.0;

struct Collect : pipeline::OutputSink {
  std::vector<StampedPose> poses;
  std::vector<FrameStats> frames;
  void on_pose(const StampedPose& p) override { poses.push_back(p); }
  void on_frame(const FrameStats& f) override { frames.push_back(f); }
};

struct RunResult {
  double rmse = 0.0;
  double max = 0.0;
  double mean_inliers = 0.0;
  int camera_frames = 0;
  std::vector<StampedPose> poses;
};

class HybridEndToEnd : public ::testing::TestWithParam<pipeline::Frontend> {
 protected:
  // One folder per process: ctest runs each configuration in its own process,
  // in parallel, and each simulates the sequence in SetUpTestSuite (a shared
  // folder was rewritten while another process read it).
  static fs::path dir() {
    return fs::path(HYLIVO_BINARY_DIR) / "hybrid_e2e" / ("steady-" + std::to_string(::getpid()));
  }

  static void SetUpTestSuite() {
    fs::remove_all(dir());
    sim::ScenarioOptions o;
    o.scenario = "steady";
    o.seed = 1;
    o.duration_s = kDurationS;
    o.overrides = {"camera.rate_hz=10"};
    sim::simulate(o, dir());
    lio_ = run(pipeline::Frontend::kLio);
  }

  static void TearDownTestSuite() {
    std::error_code ignored;
    fs::remove_all(dir(), ignored);
  }

  static RunResult run(pipeline::Frontend frontend, bool overlap_extraction = true) {
    pipeline::Config config = pipeline::load_config((dir() / "config.yaml").string());
    config.frontend = frontend;
    config.run.overlap_extraction = overlap_extraction;
    Collect sink;
    pipeline::Odometry odometry(config, sink);
    io::StreamOptions options;
    options.camera = frontend != pipeline::Frontend::kLio;
    io::SensorStream stream({dir() / "sequence.bag"}, config.sensors, options);
    io::SensorMessage message;
    while (stream.next(message)) odometry.push(message);
    odometry.finish();
    const auto truth = io::read_trajectory(dir() / "groundtruth.tum", io::TrajectoryFormat::kTum);
    const eval::ApeResult ape = eval::compute_ape(truth, sink.poses);
    RunResult r;
    r.poses = sink.poses;
    r.rmse = ape.stats.rmse;
    r.max = ape.stats.max;
    double inliers = 0.0;
    for (const FrameStats& f : sink.frames) {
      if (f.kind != StepKind::kCamera || !f.has(Column::kInlierMatches)) continue;
      inliers += f.get(Column::kInlierMatches);
      ++r.camera_frames;
    }
    r.mean_inliers = r.camera_frames > 0 ? inliers / r.camera_frames : 0.0;
    return r;
  }

  static RunResult lio_;
};

RunResult HybridEndToEnd::lio_;

TEST_P(HybridEndToEnd, DoesNoHarmAgainstLidarInertialOnly) {
  RunResult r;
  try {
    r = run(GetParam());
  } catch (const Error& e) {
    if (e.code() == ErrorCode::kModelMissing) GTEST_SKIP() << e.what();
    throw;
  }
  const double bound = std::max(1.1 * lio_.rmse, lio_.rmse + 0.005);
  RecordProperty("rmse_m", std::to_string(r.rmse));
  RecordProperty("lio_rmse_m", std::to_string(lio_.rmse));
  std::printf("frontend %d: APE RMSE %.4f m (max %.4f), LIO %.4f m, bound %.4f; %d camera frames, %.0f inliers/frame\n",
              static_cast<int>(GetParam()), r.rmse, r.max, lio_.rmse, bound, r.camera_frames, r.mean_inliers);
  EXPECT_LE(r.rmse, bound);
  EXPECT_LT(r.rmse, 0.1);
  EXPECT_GT(r.camera_frames, static_cast<int>(kDurationS * 10 * 0.8));
  EXPECT_GT(r.mean_inliers, 20.0);  // the features track: validation keeps enough inliers
}

// Feature extraction beside the LiDAR update (run.overlap_extraction) changes
// the threads, not the result: the same trajectory, bit for bit.
TEST_F(HybridEndToEnd, OverlappedExtractionGivesTheSameTrajectory) {
  RunResult a, b;
  try {
    a = run(pipeline::Frontend::kXfeatMnn, true);
  } catch (const Error& e) {
    if (e.code() == ErrorCode::kModelMissing) GTEST_SKIP() << e.what();
    throw;
  }
  b = run(pipeline::Frontend::kXfeatMnn, false);
  ASSERT_EQ(a.poses.size(), b.poses.size());
  ASSERT_GT(a.camera_frames, 0);
  for (std::size_t k = 0; k < a.poses.size(); ++k) {
    ASSERT_EQ(a.poses[k].stamp, b.poses[k].stamp);
    ASSERT_EQ(a.poses[k].p_world_body, b.poses[k].p_world_body) << "pose " << k;
    ASSERT_EQ(a.poses[k].q_world_body.coeffs(), b.poses[k].q_world_body.coeffs()) << "pose " << k;
  }
}

INSTANTIATE_TEST_SUITE_P(Configurations, HybridEndToEnd,
                         ::testing::Values(pipeline::Frontend::kOrbHd, pipeline::Frontend::kXfeatMnn,
                                           pipeline::Frontend::kXfeatLg, pipeline::Frontend::kSpLg,
                                           pipeline::Frontend::kSpSg),
                         [](const ::testing::TestParamInfo<pipeline::Frontend>& info) {
                           for (const auto& [value, name] : enum_names(pipeline::Frontend{})) {
                             if (value == info.param) return std::string(name);
                           }
                           return std::string("unknown");
                         });

}  // namespace
}  // namespace hylivo::hybrid
