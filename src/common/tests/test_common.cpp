#include <gtest/gtest.h>

#include <hylivo/common/error.hpp>
#include <hylivo/common/frame_stats_csv.hpp>
#include <hylivo/common/so3.hpp>

namespace hylivo {
namespace {

TEST(Time, SecondsRoundTrip) {
  EXPECT_EQ(from_seconds(1.5), 1'500'000'000);
  EXPECT_EQ(from_seconds(-0.25), -250'000'000);
  EXPECT_DOUBLE_EQ(to_seconds(2'000'000'001), 2.000000001);
}

TEST(FrameStats, CsvHasStageNamesAndEmptyCells) {
  const std::string header = frame_stats_csv_header();
  EXPECT_NE(header.find(",retrieveFromVisualSparseMap,"), std::string::npos);
  EXPECT_NE(header.find(",SparseMapSize,"), std::string::npos);
  FrameStats row;
  row.stamp = 1'000'000'000;
  row.kind = StepKind::kCamera;
  row.set(Column::kSparseMapSize, 42);
  row.add(Column::kFeatureNum, 1);
  row.add(Column::kFeatureNum, 2);
  EXPECT_EQ(row.get(Column::kFeatureNum), 3);
  std::string line;
  append_frame_stats_csv(line, row);
  const auto cells = std::count(line.begin(), line.end(), ',');
  EXPECT_EQ(static_cast<std::size_t>(cells), kColumnCount + 1);
  EXPECT_EQ(line.rfind("1.000000000,camera,", 0), 0U);
  EXPECT_NE(line.find(",42,"), std::string::npos);
}

TEST(So3, ExpLogRoundTrip) {
  for (const Eigen::Vector3d& w : {Eigen::Vector3d(0.1, -0.2, 0.3), Eigen::Vector3d(1e-9, 0, 0),
                                  Eigen::Vector3d(0, 3.0, 0.1)}) {
    const Eigen::Matrix3d R = so3::exp(w);
    EXPECT_NEAR((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
    EXPECT_NEAR((so3::log(R) - w).norm(), 0.0, 1e-9);
  }
}

TEST(Error, CarriesCode) {
  try {
    fail(ErrorCode::kBadBag, "bag '{}' is truncated", "x.bag");
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kBadBag);
    EXPECT_STREQ(e.what(), "bag 'x.bag' is truncated");
  }
}

}  // namespace
}  // namespace hylivo
