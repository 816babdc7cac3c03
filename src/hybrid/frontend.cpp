#include <hylivo/hybrid/frontend.hpp>

#include <opencv2/imgproc.hpp>

#include <hylivo/common/error.hpp>
#include <hylivo/common/timer.hpp>

namespace hylivo::hybrid {

void rescale_keypoints(features::Features& out, const cv::Size& from, const cv::Size& to) {
  if (from != to && from.width > 0 && from.height > 0) {
    const float sx = static_cast<float>(to.width) / static_cast<float>(from.width);
    const float sy = static_cast<float>(to.height) / static_cast<float>(from.height);
    for (auto& k : out.keypoints) {
      k.x = (k.x + 0.5F) * sx - 0.5F;
      k.y = (k.y + 0.5F) * sy - 0.5F;
    }
  }
  out.image_size = to;
}

FeatureFrontend::FeatureFrontend(std::unique_ptr<features::Extractor> extractor,
                                 std::unique_ptr<features::Matcher> matcher, const HybridConfig& config)
    : extractor_(std::move(extractor)),
      matcher_(std::move(matcher)),
      input_width_(config.input_width),
      input_height_(config.input_height) {
  if (!extractor_ || !matcher_) {
    fail(ErrorCode::kConfig, "hybrid: the front-end needs both an extractor and a matcher");
  }
  if (input_width_ < 0 || input_height_ < 0 || (input_width_ == 0) != (input_height_ == 0)) {
    fail(ErrorCode::kConfig,
         "hybrid: input size {}x{} is invalid; set hybrid.input_width/input_height both > 0 (or both 0 for the "
         "camera size)",
         input_width_, input_height_);
  }
}

double FeatureFrontend::extract(const cv::Mat& image, features::Features& out) {
  if (image.empty() || (image.type() != CV_8UC1 && image.type() != CV_8UC3)) {
    fail(ErrorCode::kBadData, "hybrid: feature extraction needs an 8-bit mono or BGR image (got type {}, {}x{})",
         image.type(), image.cols, image.rows);
  }
  Stopwatch watch;
  const cv::Size camera_size = image.size();
  const cv::Size input_size = input_width_ > 0 ? cv::Size(input_width_, input_height_) : camera_size;
  if (input_size == camera_size) {
    extractor_->extract(image, out);
  } else {
    const bool shrink = input_size.width < camera_size.width;
    cv::resize(image, resized_, input_size, 0.0, 0.0, shrink ? cv::INTER_AREA : cv::INTER_LINEAR);
    extractor_->extract(resized_, out);
  }
  const cv::Size found_in = out.image_size.width > 0 ? out.image_size : input_size;
  rescale_keypoints(out, found_in, camera_size);
  return watch.elapsed_ms();
}

double FeatureFrontend::match(const features::Features& previous, const features::Features& current,
                              std::vector<features::Match>& out) {
  Stopwatch watch;
  out.clear();
  if (!previous.keypoints.empty() && !current.keypoints.empty()) matcher_->match(previous, current, out);
  return watch.elapsed_ms();
}

double FeatureFrontend::match_rows(const features::Features& previous, std::span<const int> rows,
                                   const features::Features& current, std::vector<features::Match>& out) {
  Stopwatch watch;
  out.clear();
  if (!rows.empty() && !current.keypoints.empty()) matcher_->match_rows(previous, rows, current, out);
  return watch.elapsed_ms();
}

std::string FeatureFrontend::name() const { return extractor_->name() + "+" + matcher_->name(); }

}  // namespace hylivo::hybrid
