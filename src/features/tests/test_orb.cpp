#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/imgproc.hpp>

#include <hylivo/common/error.hpp>
#include <hylivo/features/orb.hpp>

namespace hylivo::features {
namespace {

cv::Mat textured_image(int seed) {
  cv::Mat noise(480, 640, CV_8UC1);
  cv::RNG rng(static_cast<std::uint64_t>(seed));
  rng.fill(noise, cv::RNG::UNIFORM, 0, 255);
  cv::Mat image;
  cv::GaussianBlur(noise, image, cv::Size(0, 0), 2.0);
  cv::normalize(image, image, 0, 255, cv::NORM_MINMAX);
  return image;
}

TEST(Orb, ExtractsTheConfiguredNumberOfFeaturesInsideTheImage) {
  OrbExtractor orb(OrbConfig{});
  Features f;
  orb.extract(textured_image(1), f);
  EXPECT_GT(f.keypoints.size(), 800U);
  EXPECT_LE(f.keypoints.size(), 1000U);
  EXPECT_EQ(f.descriptors.rows, static_cast<int>(f.keypoints.size()));
  EXPECT_EQ(f.descriptors.cols, 32);
  EXPECT_EQ(f.descriptors.type(), CV_8U);
  EXPECT_EQ(f.image_size, cv::Size(640, 480));
  for (const Keypoint& k : f.keypoints) {
    EXPECT_GE(k.x, 0.F);
    EXPECT_LT(k.x, 640.F);
    EXPECT_GE(k.y, 0.F);
    EXPECT_LT(k.y, 480.F);
  }
}

TEST(Orb, ColourAndGrayGiveTheSameFeatures) {
  const cv::Mat gray = textured_image(2);
  cv::Mat bgr;
  cv::cvtColor(gray, bgr, cv::COLOR_GRAY2BGR);
  OrbExtractor orb(OrbConfig{});
  Features fg;
  Features fc;
  orb.extract(gray, fg);
  orb.extract(bgr, fc);
  ASSERT_EQ(fg.keypoints.size(), fc.keypoints.size());
  EXPECT_EQ(cv::norm(fg.descriptors, fc.descriptors, cv::NORM_HAMMING), 0.0);
}

TEST(Orb, MatchesATranslatedImageWithTheRightShift) {
  const cv::Mat a = textured_image(3);
  const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, 7, 0, 1, -4);
  cv::Mat b;
  cv::warpAffine(a, b, shift, a.size(), cv::INTER_NEAREST, cv::BORDER_REFLECT);
  OrbExtractor orb(OrbConfig{});
  Features fa;
  Features fb;
  orb.extract(a, fa);
  orb.extract(b, fb);
  HammingMatcher matcher(HammingConfig{});
  std::vector<Match> matches;
  matcher.match(fa, fb, matches);
  ASSERT_GT(matches.size(), 300U);
  int correct = 0;
  for (const Match& m : matches) {
    const Keypoint& ka = fa.keypoints[static_cast<std::size_t>(m.index_a)];
    const Keypoint& kb = fb.keypoints[static_cast<std::size_t>(m.index_b)];
    if (std::hypot(kb.x - ka.x - 7.F, kb.y - ka.y + 4.F) < 3.F) ++correct;
    EXPECT_GT(m.confidence, 0.F);
    EXPECT_LE(m.confidence, 1.F);
  }
  EXPECT_GT(correct, static_cast<int>(0.9 * static_cast<double>(matches.size())));
}

Features binary(const std::vector<std::vector<std::uint8_t>>& rows) {
  Features f;
  f.descriptors = cv::Mat(static_cast<int>(rows.size()), 4, CV_8U);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    for (int c = 0; c < 4; ++c) f.descriptors.at<std::uint8_t>(static_cast<int>(i), c) = rows[i][static_cast<std::size_t>(c)];
    f.keypoints.push_back(Keypoint{});
  }
  return f;
}

TEST(Hamming, DistanceCountsBits) {
  const std::uint8_t a[9] = {0xFF, 0, 0, 0, 0, 0, 0, 0, 0x0F};
  const std::uint8_t b[9] = {0, 0, 0, 0, 0, 0, 0, 1, 0};
  EXPECT_EQ(hamming_distance(a, b, 9), 8 + 1 + 4);
}

TEST(Hamming, MutualCheckRatioAndMaxDistance) {
  // a0 is nearest to b0 (0 bits), a1 is nearest to b0 as well (1 bit), b1 is 8 bits from a1.
  const Features a = binary({{0, 0, 0, 0}, {1, 0, 0, 0}});
  const Features b = binary({{0, 0, 0, 0}, {0xFF, 1, 0, 0}});
  std::vector<Match> out;
  HammingMatcher mutual(HammingConfig{});
  mutual.match(a, b, out);
  ASSERT_EQ(out.size(), 1U);
  EXPECT_EQ(out[0].index_a, 0);
  EXPECT_EQ(out[0].index_b, 0);
  EXPECT_FLOAT_EQ(out[0].confidence, 1.F);

  HammingConfig loose;
  loose.mutual_check = false;
  HammingMatcher one_way(loose);
  one_way.match(a, b, out);
  ASSERT_EQ(out.size(), 2U);
  EXPECT_EQ(out[1].index_b, 0);
  EXPECT_FLOAT_EQ(out[1].confidence, 1.F - 1.F / 32.F);

  loose.ratio = 0.2;  // a0: 0 < 0.2 * 9; a1: 1 < 0.2 * 8 -> both pass
  HammingMatcher ratio(loose);
  ratio.match(a, b, out);
  EXPECT_EQ(out.size(), 2U);
  loose.ratio = 0.1;  // a1: 1 >= 0.1 * 8 -> rejected
  HammingMatcher strict_ratio(loose);
  strict_ratio.match(a, b, out);
  ASSERT_EQ(out.size(), 1U);
  EXPECT_EQ(out[0].index_a, 0);
  loose.ratio = 0.0;
  loose.max_distance = 0;
  HammingMatcher strict(loose);
  strict.match(a, b, out);
  ASSERT_EQ(out.size(), 1U);
  EXPECT_EQ(out[0].index_a, 0);
}

TEST(Hamming, RejectsFloatDescriptorsAndBadRatio) {
  Features a;
  a.descriptors = cv::Mat::zeros(2, 4, CV_32F);
  HammingMatcher m(HammingConfig{});
  std::vector<Match> out;
  EXPECT_THROW(m.match(a, a, out), Error);
  HammingConfig bad;
  bad.ratio = 1.5;
  EXPECT_THROW(HammingMatcher{bad}, Error);
}

}  // namespace
}  // namespace hylivo::features
