// Drift windows: the error a run gains per window and what its frames.csv shows there.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <unistd.h>

#include <hylivo/bench/drift_windows.hpp>
#include <hylivo/common/error.hpp>
#include <hylivo/common/frame_stats_csv.hpp>

namespace hylivo::bench {
namespace {
namespace fs = std::filesystem;

/// 20 s at 10 Hz; the estimate is right until 10 s, drifts 2 cm/s along y until 15 s, then keeps its offset.
eval::ApeResult drifting_ape() {
  eval::ApeResult ape;
  for (int i = 0; i <= 200; ++i) {
    const double t = 0.1 * i;
    StampedPose ref;
    ref.stamp = from_seconds(100.0 + t);
    ref.p_world_body = {t, 0.0, 1.0};
    StampedPose est = ref;
    est.p_world_body.y() += 0.02 * std::clamp(t - 10.0, 0.0, 5.0);
    ape.ref.push_back(ref);
    ape.est_aligned.push_back(est);
    ape.errors.push_back((est.p_world_body - ref.p_world_body).norm());
  }
  return ape;
}

/// frames.csv: 20 Hz camera steps; from 10 to 15 s the LiDAR is degenerate, half the patches are rejected,
/// the hybrid skips its update and τ halves.
CsvTable frames_table() {
  std::string csv = frame_stats_csv_header();
  for (int i = 0; i < 400; ++i) {
    const double t = 0.05 * i;
    const bool bad = t >= 10.0 && t < 15.0;
    FrameStats row;
    row.stamp = from_seconds(100.0 + t);
    row.kind = StepKind::kCamera;
    row.set(Column::kLioEigPosMin, bad ? 1e-5 : 0.2);
    row.set(Column::kLioEigPosMax, 1.0);
    row.set(Column::kSparseMapSize, bad ? 10 : 150);
    row.set(Column::kVioPatchesUsed, 50);
    row.set(Column::kVioPatchesRejected, bad ? 50 : 0);
    row.set(Column::kHybridOutcome, bad ? 3 : 0);
    row.set(Column::kInitialMatches, 100);
    row.set(Column::kInlierMatches, bad ? 20 : 90);
    row.set(Column::kExposureInv, bad ? 1.0 / (1.0 + (t - 10.0) / 5.0) : (t < 10.0 ? 1.0 : 0.5));
    append_frame_stats_csv(csv, row);
  }
  const fs::path path = fs::temp_directory_path() / ("hylivo_drift_" + std::to_string(::getpid()) + ".csv");
  std::ofstream(path) << csv;
  CsvTable table = CsvTable::read(path);
  fs::remove(path);
  return table;
}

TEST(DriftWindows, FindTheStretchWhereTheErrorGrowsAndSayWhy) {
  const auto windows = drift_windows(drifting_ape(), frames_table(), 5.0);
  ASSERT_EQ(windows.size(), 4U);
  EXPECT_NEAR(windows[0].drift_m, 0.0, 1e-12);
  EXPECT_NEAR(windows[1].drift_m, 0.0, 1e-12);
  EXPECT_NEAR(windows[2].drift_m, 0.10, 1e-9);
  EXPECT_NEAR(windows[3].drift_m, 0.0, 1e-12);
  EXPECT_NEAR(windows[3].t1_s, 20.0, 1e-9);
  EXPECT_NEAR(windows[3].max_error_m, 0.10, 1e-9);
  const DriftWindow& worst = worst_window(windows);
  EXPECT_EQ(&worst, &windows[2]);
  EXPECT_NEAR(worst.lidar_eig_ratio, 1e-5, 1e-12);
  EXPECT_NEAR(worst.rejected_fraction, 0.5, 1e-12);
  EXPECT_NEAR(worst.skipped_fraction, 1.0, 1e-12);
  EXPECT_NEAR(worst.inlier_ratio, 0.2, 1e-12);
  EXPECT_DOUBLE_EQ(worst.patches, 10.0);
  const std::string why = describe(worst);
  for (const char* part : {"LiDAR degenerate (1e-05)", "100 % camera updates skipped", "10 patches",
                           "50 % patches rejected", "inlier ratio 0.20", "τ ×0.50"}) {
    EXPECT_NE(why.find(part), std::string::npos) << why;
  }
  EXPECT_EQ(describe(windows[0]), "");
  EXPECT_NEAR(windows[0].lidar_eig_ratio, 0.2, 1e-12);
}

TEST(DriftWindows, WithoutFramesOnlyTheErrorAndBadInputIsAnError) {
  const auto windows = drift_windows(drifting_ape(), CsvTable{}, 7.0);
  ASSERT_EQ(windows.size(), 3U);  // 0–7, 7–14, 14–20
  EXPECT_NEAR(windows[1].drift_m, 0.08, 1e-9);
  EXPECT_NEAR(windows[2].drift_m, 0.02, 1e-9);
  EXPECT_TRUE(std::isnan(windows[1].lidar_eig_ratio));
  EXPECT_EQ(describe(windows[1]), "");
  try {
    (void)drift_windows(drifting_ape(), CsvTable{}, 0.0);
    FAIL() << "window 0 accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kConfig);
  }
  try {
    (void)drift_windows(eval::ApeResult{}, CsvTable{}, 5.0);
    FAIL() << "empty APE accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kBadData);
  }
}

}  // namespace
}  // namespace hylivo::bench
