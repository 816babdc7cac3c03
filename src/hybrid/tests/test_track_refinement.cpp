#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/imgproc.hpp>

#include <hylivo/hybrid/track_refinement.hpp>

namespace hylivo::hybrid {
namespace {

/// Band-limited texture (smoothed uniform noise, 8-bit, fixed seed).
cv::Mat texture(int width = 320, int height = 240) {
  cv::Mat noise(height, width, CV_32F);
  cv::RNG rng(7);
  rng.fill(noise, cv::RNG::UNIFORM, 0.0, 255.0);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 2.5);
  cv::Mat out;
  cv::normalize(noise, noise, 20.0, 235.0, cv::NORM_MINMAX);
  noise.convertTo(out, CV_8U);
  return out;
}

/// `image` moved by the affine map x -> A x + t (bilinear), with gain and offset on the intensities.
cv::Mat warped(const cv::Mat& image, const cv::Matx23d& M, double gain = 1.0, double offset = 0.0) {
  cv::Mat out;
  cv::warpAffine(image, out, cv::Mat(M), image.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  out.convertTo(out, CV_8U, gain, offset);
  return out;
}

Eigen::Vector2d apply(const cv::Matx23d& M, const Eigen::Vector2d& p) {
  return {M(0, 0) * p.x() + M(0, 1) * p.y() + M(0, 2), M(1, 0) * p.x() + M(1, 1) * p.y() + M(1, 2)};
}

/// Refines a grid of tracks of `a` into `b` (= a under M), each started at the truth rounded to the pixel
/// grid (a detection) or at the truth plus `offset`; returns the RMS, mean and largest position errors, and
/// how many were refined.
struct GridResult {
  double rms = 0.0;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  double max = 0.0;
  int refined = 0;
};
GridResult refine_grid(const cv::Mat& a, const cv::Mat& b, const cv::Matx23d& M, bool rounded, double dx = 0.0,
                       double dy = 0.0) {
  GridResult g;
  double sq = 0.0;
  for (int y = 30; y < a.rows - 30; y += 11) {
    for (int x = 30; x < a.cols - 30; x += 13) {
      const Eigen::Vector2d from(x, y);
      const Eigen::Vector2d truth = apply(M, from);
      Eigen::Vector2d p(rounded ? std::round(truth.x()) : truth.x() + dx, rounded ? std::round(truth.y()) : truth.y() + dy);
      if (!refine_track(a, b, from, p)) continue;
      const Eigen::Vector2d e = p - truth;
      sq += e.squaredNorm();
      g.mean += e;
      g.max = std::max(g.max, e.norm());
      ++g.refined;
    }
  }
  if (g.refined > 0) {
    g.rms = std::sqrt(sq / g.refined);
    g.mean /= g.refined;
  }
  return g;
}

TEST(TrackRefinement, RecoversASubPixelShiftFromTheRoundedDetection) {
  const cv::Mat a = texture();
  const cv::Matx23d M(1, 0, 1.37, 0, 1, -0.62);
  const GridResult g = refine_grid(a, warped(a, M), M, true);
  EXPECT_GE(g.refined, 250);
  // Random errors from the bilinear resampling of the 8-bit test image (0.07 px RMS), no bias.
  EXPECT_LT(g.rms, 0.1);
  EXPECT_LT(g.mean.norm(), 0.015);
  EXPECT_LT(g.max, 0.35);
}

TEST(TrackRefinement, FollowsTheContentThroughAGainAndOffsetChange) {
  const cv::Mat a = texture();
  const cv::Matx23d M(1, 0, -0.8, 0, 1, 0.45);
  const cv::Mat b = warped(a, M, 0.55, 40.0);  // a light switched off, the offset of a lamp elsewhere
  const GridResult g = refine_grid(a, b, M, false, 0.9, -0.7);
  EXPECT_GE(g.refined, 100);  // the lower contrast leaves fewer patches above refine_min_gradient_dn
  EXPECT_LT(g.rms, 0.1);
  EXPECT_LT(g.mean.norm(), 0.03);
}

TEST(TrackRefinement, TracksFollowAZoomWithoutLag) {
  // The failure it fixes: under a 1 % zoom (1-2 px of motion) matched detections stay near their previous
  // pixel. The refined positions follow the zoom: mean radial error about the centre below 0.03 px.
  const cv::Mat a = texture(640, 480);
  const double s = 1.01;
  const Eigen::Vector2d c(319.5, 239.5);
  const cv::Matx23d M(s, 0, c.x() - s * c.x(), 0, s, c.y() - s * c.y());
  const cv::Mat b = warped(a, M);
  double radial = 0.0;
  int n = 0;
  for (int y = 30; y < 450; y += 17) {
    for (int x = 30; x < 610; x += 19) {
      const Eigen::Vector2d from(x, y);
      Eigen::Vector2d p = from;  // the detection stayed on the previous pixel
      if (!refine_track(a, b, from, p)) continue;
      const Eigen::Vector2d r = from - c;
      if (r.norm() < 50.0) continue;
      radial += (p - apply(M, from)).dot(r.normalized());
      ++n;
    }
  }
  ASSERT_GE(n, 300);
  EXPECT_LT(std::abs(radial / n), 0.03);
}

TEST(TrackRefinement, LeavesAPositionWhereTheImageDoesNotFixIt) {
  // A horizontal ramp fixes x only; a flat patch nothing: the detection stays.
  cv::Mat ramp(120, 160, CV_8U);
  for (int y = 0; y < ramp.rows; ++y) {
    for (int x = 0; x < ramp.cols; ++x) ramp.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(40 + x);
  }
  Eigen::Vector2d p(80.6, 60.3);
  EXPECT_FALSE(refine_track(ramp, ramp, Eigen::Vector2d(80.0, 60.0), p));
  EXPECT_EQ(p, Eigen::Vector2d(80.6, 60.3));
  const cv::Mat flat(120, 160, CV_8U, cv::Scalar(128));
  EXPECT_FALSE(refine_track(flat, flat, Eigen::Vector2d(80.0, 60.0), p));
  EXPECT_EQ(p, Eigen::Vector2d(80.6, 60.3));
}

TEST(TrackRefinement, RejectsPatchesOutsideTheImageAndWrongInputs) {
  const cv::Mat a = texture();
  Eigen::Vector2d p(2.0, 100.0);
  EXPECT_FALSE(refine_track(a, a, Eigen::Vector2d(2.0, 100.0), p));                  // patch leaves the image
  p = {100.0, 100.0};
  EXPECT_FALSE(refine_track(a, a, Eigen::Vector2d(std::nan(""), 100.0), p));          // NaN
  cv::Mat colour;
  cv::cvtColor(a, colour, cv::COLOR_GRAY2BGR);
  EXPECT_FALSE(refine_track(colour, colour, Eigen::Vector2d(100.0, 100.0), p));       // not 8-bit mono
  EXPECT_FALSE(refine_track(a, a(cv::Rect(0, 0, 200, 200)).clone(), Eigen::Vector2d(100.0, 100.0), p));  // sizes
  // A match 5 px off: farther than max_shift_px from where the content is, so not taken.
  const cv::Matx23d M(1, 0, 5.0, 0, 1, 0.0);
  const cv::Mat b = warped(a, M);
  p = {100.0, 100.0};
  EXPECT_FALSE(refine_track(a, b, Eigen::Vector2d(100.0, 100.0), p));
  EXPECT_EQ(p, Eigen::Vector2d(100.0, 100.0));
}

}  // namespace
}  // namespace hylivo::hybrid
