#pragma once
// The feature front-end of the hybrid module: one extractor and one matcher
// (chosen by name from the features registry), run on the configured input
// size (640x480 by default, the paper's) with the keypoints scaled back to
// the camera image. extract() only reads the image, so FeaturePrefetcher runs
// it on its own thread ahead of the camera update (prefetch.hpp); match() may
// run meanwhile, extract() not.
#include <memory>
#include <span>

#include <opencv2/core/mat.hpp>

#include <hylivo/features/features.hpp>
#include <hylivo/hybrid/config.hpp>

namespace hylivo::hybrid {

class FeatureFrontend {
 public:
  /// Throws hylivo::Error(kConfig) for a null extractor/matcher or a negative input size.
  FeatureFrontend(std::unique_ptr<features::Extractor> extractor, std::unique_ptr<features::Matcher> matcher,
                  const HybridConfig& config);

  /// Features of `image` (CV_8UC1/CV_8UC3) in its own pixels; returns the time in ms.
  double extract(const cv::Mat& image, features::Features& out);
  /// Matches previous (a) against current (b); returns the time in ms.
  double match(const features::Features& previous, const features::Features& current,
               std::vector<features::Match>& out);
  /// The matches of match() whose previous keypoint is in `rows` (ascending);
  /// returns the time in ms.
  double match_rows(const features::Features& previous, std::span<const int> rows,
                    const features::Features& current, std::vector<features::Match>& out);

  [[nodiscard]] std::string name() const;

 private:
  std::unique_ptr<features::Extractor> extractor_;
  std::unique_ptr<features::Matcher> matcher_;
  int input_width_ = 0;
  int input_height_ = 0;
  cv::Mat resized_;
};

/// Maps keypoints found in an image of size `from` to an image of size `to`
/// (pixel centres at integer coordinates) and sets out.image_size = to.
void rescale_keypoints(features::Features& out, const cv::Size& from, const cv::Size& to);

}  // namespace hylivo::hybrid
