// The front-end driver: input resizing, keypoint rescaling, matcher plumbing.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <hylivo/common/error.hpp>
#include <hylivo/hybrid/frontend.hpp>

namespace hylivo::hybrid {
namespace {

/// Reports one keypoint at the brightest pixel of the image it is given.
class BrightestPixel : public features::Extractor {
 public:
  cv::Size last_size;
  void extract(const cv::Mat& image, features::Features& out) override {
    last_size = image.size();
    cv::Mat gray = image;
    double max_value = 0.0;
    cv::Point where;
    cv::minMaxLoc(gray, nullptr, &max_value, nullptr, &where);
    out.keypoints = {{static_cast<float>(where.x), static_cast<float>(where.y), 1.0F}};
    out.descriptors = cv::Mat::ones(1, 4, CV_32F);
    out.image_size = image.size();
  }
  [[nodiscard]] std::string name() const override { return "brightest"; }
};

class IdentityMatcher : public features::Matcher {
 public:
  int calls = 0;
  void match(const features::Features& a, const features::Features& b, std::vector<features::Match>& out) override {
    ++calls;
    out.clear();
    for (int i = 0; i < static_cast<int>(std::min(a.keypoints.size(), b.keypoints.size())); ++i) out.push_back({i, i, 1.0F});
  }
  [[nodiscard]] std::string name() const override { return "identity"; }
};

TEST(FeatureFrontend, ExtractsAtTheInputSizeAndScalesBack) {
  auto extractor = std::make_unique<BrightestPixel>();
  BrightestPixel* raw = extractor.get();
  HybridConfig config;
  FeatureFrontend frontend(std::move(extractor), std::make_unique<IdentityMatcher>(), config);
  cv::Mat image = cv::Mat::zeros(960, 1280, CV_8UC1);
  cv::rectangle(image, cv::Rect(800, 600, 8, 8), cv::Scalar(255), cv::FILLED);  // block 800-807, 600-607
  features::Features out;
  frontend.extract(image, out);
  EXPECT_EQ(raw->last_size, cv::Size(640, 480));
  EXPECT_EQ(out.image_size, cv::Size(1280, 960));
  ASSERT_EQ(out.keypoints.size(), 1U);
  // found at (400, 300) in the half-size image -> (800.5, 600.5) in camera pixels
  EXPECT_NEAR(out.keypoints[0].x, 800.5F, 1e-4F);
  EXPECT_NEAR(out.keypoints[0].y, 600.5F, 1e-4F);
  EXPECT_EQ(frontend.name(), "brightest+identity");
}

TEST(FeatureFrontend, ZeroInputSizeUsesTheCameraImage) {
  auto extractor = std::make_unique<BrightestPixel>();
  BrightestPixel* raw = extractor.get();
  HybridConfig config;
  config.input_width = 0;
  config.input_height = 0;
  FeatureFrontend frontend(std::move(extractor), std::make_unique<IdentityMatcher>(), config);
  cv::Mat image = cv::Mat::zeros(100, 120, CV_8UC1);
  image.at<unsigned char>(40, 70) = 200;
  features::Features out;
  frontend.extract(image, out);
  EXPECT_EQ(raw->last_size, cv::Size(120, 100));
  EXPECT_FLOAT_EQ(out.keypoints[0].x, 70.F);
  EXPECT_FLOAT_EQ(out.keypoints[0].y, 40.F);
}

TEST(FeatureFrontend, MatchSkipsEmptyFrames) {
  auto matcher = std::make_unique<IdentityMatcher>();
  IdentityMatcher* raw = matcher.get();
  FeatureFrontend frontend(std::make_unique<BrightestPixel>(), std::move(matcher), HybridConfig{});
  features::Features a;
  features::Features b;
  b.keypoints.resize(3);
  std::vector<features::Match> out = {{1, 1, 1.F}};
  frontend.match(a, b, out);
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(raw->calls, 0);
  a.keypoints.resize(2);
  frontend.match(a, b, out);
  EXPECT_EQ(out.size(), 2U);
}

TEST(FeatureFrontend, BadSetupIsAnError) {
  HybridConfig bad;
  bad.input_width = 640;
  bad.input_height = 0;
  EXPECT_THROW(FeatureFrontend(std::make_unique<BrightestPixel>(), std::make_unique<IdentityMatcher>(), bad), Error);
  EXPECT_THROW(FeatureFrontend(nullptr, std::make_unique<IdentityMatcher>(), HybridConfig{}), Error);
  FeatureFrontend ok(std::make_unique<BrightestPixel>(), std::make_unique<IdentityMatcher>(), HybridConfig{});
  features::Features out;
  EXPECT_THROW(ok.extract(cv::Mat(), out), Error);
  EXPECT_THROW(ok.extract(cv::Mat::zeros(10, 10, CV_32F), out), Error);
}

}  // namespace
}  // namespace hylivo::hybrid
