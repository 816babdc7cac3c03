// The feature prefetcher: the features of each stamp, in order, whether they
// were extracted ahead on its thread or on the caller's.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include <opencv2/core.hpp>

#include <hylivo/common/error.hpp>
#include <hylivo/hybrid/prefetch.hpp>

namespace hylivo::hybrid {
namespace {

/// One keypoint at the brightest pixel; a 1-pixel image is an error. Slow
/// enough (2 ms) that the caller overtakes the thread. Counts calls and the
/// threads it ran on.
class SlowBrightest : public features::Extractor {
 public:
  std::atomic<int> calls{0};
  std::atomic<int> off_caller{0};
  std::thread::id caller = std::this_thread::get_id();
  void extract(const cv::Mat& image, features::Features& out) override {
    ++calls;
    if (std::this_thread::get_id() != caller) ++off_caller;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    if (image.total() == 1) fail(ErrorCode::kBadData, "one-pixel image");
    cv::Point where;
    cv::minMaxLoc(image, nullptr, nullptr, nullptr, &where);
    out.keypoints = {{static_cast<float>(where.x), static_cast<float>(where.y), 1.0F}};
    out.descriptors = cv::Mat::ones(1, 4, CV_32F);
    out.image_size = image.size();
  }
  [[nodiscard]] std::string name() const override { return "slow-brightest"; }
};

class NoMatcher : public features::Matcher {
 public:
  void match(const features::Features&, const features::Features&, std::vector<features::Match>& out) override {
    out.clear();
  }
  [[nodiscard]] std::string name() const override { return "none"; }
};

/// A 40 x 30 image whose brightest pixel is at (k, k / 2).
cv::Mat image_with_peak(int k) {
  cv::Mat m = cv::Mat::zeros(30, 40, CV_8UC1);
  m.at<unsigned char>(k / 2, k) = 255;
  return m;
}

struct Fixture {
  SlowBrightest* extractor = nullptr;
  std::unique_ptr<FeatureFrontend> frontend;
  Fixture() {
    HybridConfig config;
    config.input_width = 0;
    config.input_height = 0;
    auto e = std::make_unique<SlowBrightest>();
    extractor = e.get();
    frontend = std::make_unique<FeatureFrontend>(std::move(e), std::make_unique<NoMatcher>(), config);
  }
};

TEST(FeaturePrefetcher, HandsOverEachStampsFeaturesInOrder) {
  Fixture f;
  FeaturePrefetcher prefetcher(*f.frontend);
  features::Features out;
  int pushed = 0;
  for (int k = 0; k < 20; ++k) {
    // Keep up to kMaxAhead images ahead, as the pipeline does.
    while (pushed < 20 && prefetcher.push(pushed, image_with_peak(pushed))) ++pushed;
    const double ms = prefetcher.take(k, image_with_peak(k), out);
    ASSERT_EQ(out.keypoints.size(), 1U);
    EXPECT_EQ(out.keypoints[0].x, static_cast<float>(k));
    EXPECT_EQ(out.keypoints[0].y, static_cast<float>(k / 2));
    EXPECT_GE(ms, 1.0);
  }
  EXPECT_EQ(f.extractor->calls.load(), 20);
  EXPECT_EQ(f.extractor->off_caller.load(), 20);  // all of them ahead, on the prefetcher's thread
}

TEST(FeaturePrefetcher, RefusesTooManyAheadAndStampsOutOfOrder) {
  Fixture f;
  FeaturePrefetcher prefetcher(*f.frontend);
  for (int k = 0; k < static_cast<int>(FeaturePrefetcher::kMaxAhead); ++k) {
    EXPECT_TRUE(prefetcher.push(10 + k, image_with_peak(k)));
  }
  EXPECT_FALSE(prefetcher.push(100, image_with_peak(5)));  // full
  features::Features out;
  prefetcher.take(10, image_with_peak(0), out);
  EXPECT_FALSE(prefetcher.push(11, image_with_peak(1)));  // not after the last pushed
  EXPECT_TRUE(prefetcher.push(20, image_with_peak(9)));
}

TEST(FeaturePrefetcher, ExtractsOnTheCallerForAStampNeverPushedAndDropsSkippedOnes) {
  Fixture f;
  FeaturePrefetcher prefetcher(*f.frontend);
  features::Features out;
  ASSERT_TRUE(prefetcher.push(1, image_with_peak(1)));
  ASSERT_TRUE(prefetcher.push(2, image_with_peak(2)));
  // Stamp 3 was never pushed: 1 and 2 are dropped, 3 is extracted here.
  prefetcher.take(3, image_with_peak(3), out);
  EXPECT_EQ(out.keypoints.at(0).x, 3.F);
  EXPECT_EQ(f.extractor->calls.load(), 3);
  EXPECT_EQ(f.extractor->off_caller.load(), 2);
  ASSERT_TRUE(prefetcher.push(4, image_with_peak(4)));
  prefetcher.take(4, image_with_peak(4), out);
  EXPECT_EQ(out.keypoints.at(0).x, 4.F);
}

TEST(FeaturePrefetcher, AnExtractionErrorReachesTheTakeOfItsStamp) {
  Fixture f;
  FeaturePrefetcher prefetcher(*f.frontend);
  features::Features out;
  ASSERT_TRUE(prefetcher.push(1, cv::Mat::zeros(1, 1, CV_8UC1)));
  ASSERT_TRUE(prefetcher.push(2, image_with_peak(2)));
  EXPECT_THROW(prefetcher.take(1, cv::Mat(), out), Error);
  prefetcher.take(2, image_with_peak(2), out);  // the next one is unaffected
  EXPECT_EQ(out.keypoints.at(0).x, 2.F);
}

TEST(FeaturePrefetcher, DestroysWithWorkQueued) {
  Fixture f;
  {
    FeaturePrefetcher prefetcher(*f.frontend);
    for (int k = 0; k < 3; ++k) prefetcher.push(k, image_with_peak(k));
  }  // returns after the running extraction, if any; the rest is dropped
  EXPECT_LE(f.extractor->calls.load(), 1);
}

}  // namespace
}  // namespace hylivo::hybrid
