#include <hylivo/features/image_input.hpp>

#include <opencv2/imgproc.hpp>

#include <hylivo/common/error.hpp>

namespace hylivo::features {

void to_gray(const cv::Mat& image, cv::Mat& gray) {
  if (image.empty()) fail(ErrorCode::kBadData, "feature extraction got an empty image");
  if (image.depth() != CV_8U) {
    fail(ErrorCode::kBadData, "feature extraction needs an 8-bit image (CV_8UC1 or CV_8UC3 BGR), got depth {}",
         image.depth());
  }
  switch (image.channels()) {
    case 1:
      gray = image;
      return;
    case 3:
      cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
      return;
    case 4:
      cv::cvtColor(image, gray, cv::COLOR_BGRA2GRAY);
      return;
    default:
      fail(ErrorCode::kBadData, "feature extraction needs 1, 3 or 4 channels, got {}", image.channels());
  }
}

void to_unit_plane(const cv::Mat& gray, cv::Size size, cv::Mat& resized, cv::Mat& plane) {
  const cv::Mat* source = &gray;
  if (gray.size() != size) {
    const bool shrink = gray.cols > size.width || gray.rows > size.height;
    cv::resize(gray, resized, size, 0, 0, shrink ? cv::INTER_AREA : cv::INTER_LINEAR);
    source = &resized;
  }
  source->convertTo(plane, CV_32F, 1.0 / 255.0);
}

}  // namespace hylivo::features
