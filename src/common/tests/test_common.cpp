#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>
#include <vector>

#include <hylivo/common/error.hpp>
#include <hylivo/common/hash.hpp>
#include <hylivo/common/huge_pages.hpp>
#include <hylivo/common/radix_sort.hpp>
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

// Packed voxel keys (x << 42 | y << 21 | z) along a line of equal (y, z): a bare Fibonacci multiply put
// every one of them into the same slot of a 2^19 table; mixed, they spread.
TEST(Hash, VoxelKeysAlongXSpreadOverTheTable) {
  constexpr std::uint64_t kMask = (1U << 19) - 1;
  std::set<std::uint64_t> fibonacci, mixed;
  for (std::uint64_t x = 0; x < 1000; ++x) {
    const std::uint64_t key = x << 42 | 7U << 21 | 3U;
    fibonacci.insert(key * 0x9E3779B97F4A7C15ULL >> 20 & kMask);
    mixed.insert(mix_bits(key) & kMask);
  }
  EXPECT_LT(fibonacci.size(), 10U);
  EXPECT_GT(mixed.size(), 990U);
}

TEST(HugePages, LargeAndSmallVectorsHoldTheirContents) {
  for (const std::size_t n : {std::size_t{100}, std::size_t{3} << 20}) {  // below and above the 4 MiB threshold
    std::vector<std::uint32_t, HugePageAllocator<std::uint32_t>> v(n);
    for (std::size_t i = 0; i < n; ++i) v[i] = static_cast<std::uint32_t>(i * 7);
    v.push_back(1);  // reallocates
    EXPECT_EQ(v[n - 1], static_cast<std::uint32_t>((n - 1) * 7));
    EXPECT_EQ(v.back(), 1U);
    if (n * sizeof(std::uint32_t) >= HugePageAllocator<std::uint32_t>::kThreshold) {
      EXPECT_EQ(reinterpret_cast<std::uintptr_t>(v.data()) % HugePageAllocator<std::uint32_t>::kHugePage, 0U);
    }
  }
}

// Voxel keys of one scan (shared high bits, many duplicates): the radix sort gives std::sort's order of the
// (key, index) pairs.
TEST(RadixSort, OrdersLikeStdSortOfThePairs) {
  std::mt19937_64 rng(7);
  for (const std::size_t n : {std::size_t{0}, std::size_t{1}, std::size_t{5}, std::size_t{30000}}) {
    std::vector<std::pair<std::uint64_t, int>> a, scratch;
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint64_t x = 1000 + rng() % 200, y = 2000 + rng() % 50, z = 3000 + rng() % 9;
      a.emplace_back(x << 42 | y << 21 | z, static_cast<int>(i));
    }
    auto b = a;
    std::sort(b.begin(), b.end());
    radix_sort_by_key(a, scratch);
    EXPECT_EQ(a, b) << n;
  }
}

}  // namespace
}  // namespace hylivo
