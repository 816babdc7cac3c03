#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <new>

#include <opencv2/core.hpp>

#include <hylivo/common/error.hpp>
#include <hylivo/features/mnn.hpp>

// Counts heap allocations of this test binary (steady-state allocation check).
// The replacement operator new uses malloc, which GCC's inliner may flag as
// mismatched with the replacement delete's free.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
namespace {
std::atomic<long> g_allocations{0};
}  // namespace
void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace hylivo::features {
namespace {

Features random_unit(int n, int d, std::uint64_t seed) {
  Features f;
  f.descriptors.create(n, d, CV_32F);
  cv::RNG rng(seed);
  rng.fill(f.descriptors, cv::RNG::NORMAL, 0.0, 1.0);
  for (int i = 0; i < n; ++i) cv::normalize(f.descriptors.row(i), f.descriptors.row(i));
  f.keypoints.resize(static_cast<std::size_t>(n));
  return f;
}

/// Brute force in double: first index of the maximum.
std::vector<Match> brute_force(const Features& a, const Features& b, double min_cossim) {
  const int na = a.descriptors.rows;
  const int nb = b.descriptors.rows;
  cv::Mat s;
  cv::Mat a64;
  cv::Mat b64;
  a.descriptors.convertTo(a64, CV_64F);
  b.descriptors.convertTo(b64, CV_64F);
  s = a64 * b64.t();
  std::vector<int> row(static_cast<std::size_t>(na));
  std::vector<int> col(static_cast<std::size_t>(nb));
  for (int i = 0; i < na; ++i) {
    int best = 0;
    for (int j = 1; j < nb; ++j) best = s.at<double>(i, j) > s.at<double>(i, best) ? j : best;
    row[static_cast<std::size_t>(i)] = best;
  }
  for (int j = 0; j < nb; ++j) {
    int best = 0;
    for (int i = 1; i < na; ++i) best = s.at<double>(i, j) > s.at<double>(best, j) ? i : best;
    col[static_cast<std::size_t>(j)] = best;
  }
  std::vector<Match> out;
  for (int i = 0; i < na; ++i) {
    const int j = row[static_cast<std::size_t>(i)];
    const double v = s.at<double>(i, j);
    if (col[static_cast<std::size_t>(j)] == i && (min_cossim <= 0.0 || v > min_cossim)) {
      out.push_back(Match{i, j, static_cast<float>(v)});
    }
  }
  return out;
}

/// Same matches; confidences within `tolerance` (0: the same float).
void expect_same(const std::vector<Match>& got, const std::vector<Match>& want, double tolerance = 1e-5) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t m = 0; m < got.size(); ++m) {
    EXPECT_EQ(got[m].index_a, want[m].index_a);
    EXPECT_EQ(got[m].index_b, want[m].index_b);
    EXPECT_NEAR(got[m].confidence, want[m].confidence, tolerance);
  }
}

struct Shape {
  int na, nb, d;
};

TEST(Mnn, AgreesWithBruteForceForOddShapesKernelsAndStripes) {
  for (const Shape s : {Shape{1, 1, 1}, Shape{13, 37, 7}, Shape{300, 257, 64}, Shape{517, 600, 256}}) {
    const Features a = random_unit(s.na, s.d, 1);
    Features b = random_unit(s.nb, s.d, 2);
    // Plant matches so that the mutual set is not empty.
    for (int i = 0; i < std::min(s.na, s.nb); i += 3) a.descriptors.row(i).copyTo(b.descriptors.row(s.nb - 1 - i));
    for (const double min_cossim : {-1.0, 0.5}) {
      const auto want = brute_force(a, b, min_cossim);
      for (const GemmKernel kernel : {GemmKernel::kAuto, GemmKernel::kAvx2, GemmKernel::kPortable}) {
        for (const int stripes : {1, 3}) {
          MnnConfig c;
          c.min_cossim = min_cossim;
          MnnMatcher matcher(c, stripes, kernel);
          std::vector<Match> got;
          matcher.match(a, b, got);
          SCOPED_TRACE(testing::Message() << s.na << "x" << s.nb << "x" << s.d << " stripes " << stripes);
          expect_same(got, want);
        }
      }
    }
  }
}

// The AVX-512 and AVX2 tiles differ in shape, not in arithmetic: the same
// similarities to the bit, hence the same matches, wherever the CPU has both.
TEST(Mnn, SimdKernelsGiveTheSameFloats) {
  const Features a = random_unit(1001, 64, 21);
  Features b = random_unit(997, 64, 22);
  for (int i = 0; i < 900; i += 2) a.descriptors.row(i).copyTo(b.descriptors.row(996 - i));
  for (const int stripes : {1, 3}) {
    MnnMatcher best(MnnConfig{}, stripes, GemmKernel::kAuto);
    MnnMatcher avx2(MnnConfig{}, stripes, GemmKernel::kAvx2);
    std::vector<Match> x;
    std::vector<Match> y;
    best.match(a, b, x);
    avx2.match(a, b, y);
    ASSERT_GT(x.size(), 400U);
    expect_same(x, y, 0.0);
  }
}

TEST(Mnn, TiesGoToTheFirstIndex) {
  Features a = random_unit(2, 16, 3);
  Features b;
  b.descriptors = cv::Mat(5, 16, CV_32F);
  for (int j = 0; j < 5; ++j) a.descriptors.row(0).copyTo(b.descriptors.row(j));  // all equal
  a.descriptors.row(0).copyTo(a.descriptors.row(1));
  for (const GemmKernel kernel : {GemmKernel::kAuto, GemmKernel::kAvx2, GemmKernel::kPortable}) {
    MnnMatcher matcher(MnnConfig{}, 1, kernel);
    std::vector<Match> got;
    matcher.match(a, b, got);
    ASSERT_EQ(got.size(), 1U);
    EXPECT_EQ(got[0].index_a, 0);
    EXPECT_EQ(got[0].index_b, 0);
  }
}

/// Every k-th row, from `first`.
std::vector<int> every(int n, int k, int first) {
  std::vector<int> rows;
  for (int i = first; i < n; i += k) rows.push_back(i);
  return rows;
}

std::vector<Match> only_rows(std::vector<Match> m, const std::vector<int>& rows) {
  std::erase_if(m, [&](const Match& x) { return !std::binary_search(rows.begin(), rows.end(), x.index_a); });
  return m;
}

TEST(Mnn, MatchRowsIsMatchFilteredToTheRows) {
  for (const Shape s : {Shape{13, 37, 7}, Shape{300, 257, 64}, Shape{1001, 990, 64}}) {
    const Features a = random_unit(s.na, s.d, 11);
    Features b = random_unit(s.nb, s.d, 12);
    for (int i = 0; i < std::min(s.na, s.nb); i += 2) a.descriptors.row(i).copyTo(b.descriptors.row(s.nb - 1 - i));
    // Ties across the subset's boundary: a row outside it equal to one inside.
    a.descriptors.row(0).copyTo(a.descriptors.row(s.na - 1));
    for (const GemmKernel kernel : {GemmKernel::kAuto, GemmKernel::kAvx2, GemmKernel::kPortable}) {
      for (const int stripes : {1, 3}) {
        MnnMatcher matcher(MnnConfig{}, stripes, kernel);
        std::vector<Match> all;
        matcher.match(a, b, all);
        for (const auto& rows : {every(s.na, 7, 0), every(s.na, 2, 1), every(s.na, 1, 0), std::vector<int>{0}}) {
          std::vector<Match> got;
          matcher.match_rows(a, rows, b, got);
          SCOPED_TRACE(testing::Message() << s.na << "x" << s.nb << "x" << s.d << " stripes " << stripes << ", "
                                          << rows.size() << " rows");
          expect_same(got, only_rows(all, rows), 0.0);  // the same floats, not close
        }
      }
    }
  }
  MnnMatcher matcher(MnnConfig{}, 1);
  std::vector<Match> out;
  const Features a = random_unit(5, 8, 13);
  EXPECT_THROW(matcher.match_rows(a, std::vector<int>{3, 1}, a, out), Error);  // not ascending
  EXPECT_THROW(matcher.match_rows(a, std::vector<int>{5}, a, out), Error);     // outside a
}

TEST(Mnn, NoAllocationInTheSteadyState) {
  const Features a = random_unit(1000, 64, 4);
  const Features b = random_unit(900, 64, 5);
  const Features small = random_unit(100, 64, 6);
  // One stripe: the matcher's own buffers are reused. (With several stripes the
  // work is handed to cv::parallel_for_, whose thread pool may allocate per call.)
  MnnMatcher matcher(MnnConfig{}, 1);
  std::vector<Match> out;
  matcher.match(a, b, out);
  const long before = g_allocations.load();
  for (int k = 0; k < 3; ++k) {
    matcher.match(a, b, out);
    matcher.match(small, b, out);
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  const std::vector<int> rows = every(1000, 5, 2);
  matcher.match_rows(a, rows, b, out);
  const long before_rows = g_allocations.load();
  for (int k = 0; k < 3; ++k) matcher.match_rows(a, rows, b, out);
  EXPECT_EQ(g_allocations.load() - before_rows, 0);
}

TEST(Mnn, RejectsBinaryOrMismatchedDescriptors) {
  Features a = random_unit(4, 8, 7);
  Features b = random_unit(4, 9, 8);
  MnnMatcher matcher(MnnConfig{});
  std::vector<Match> out;
  EXPECT_THROW(matcher.match(a, b, out), Error);
  b.descriptors = cv::Mat::zeros(4, 8, CV_8U);
  EXPECT_THROW(matcher.match(a, b, out), Error);
  Features empty;
  matcher.match(a, empty, out);
  EXPECT_TRUE(out.empty());
}

}  // namespace
}  // namespace hylivo::features
