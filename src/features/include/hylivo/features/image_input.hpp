#pragma once
// Image preparation shared by the extractors: gray conversion and the
// float input planes of the learned models.
#include <opencv2/core/mat.hpp>

namespace hylivo::features {

/// CV_8UC1 copy-free view or BGR(A) -> gray conversion into `gray`. Throws
/// kBadData for an empty image or another type.
void to_gray(const cv::Mat& image, cv::Mat& gray);

/// Gray image resized to `size` (INTER_AREA when shrinking, INTER_LINEAR when
/// growing; identity when equal) as CV_32F pixel/255 into `plane`.
void to_unit_plane(const cv::Mat& gray, cv::Size size, cv::Mat& resized, cv::Mat& plane);

}  // namespace hylivo::features
