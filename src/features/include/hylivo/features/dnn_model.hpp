#pragma once
// OpenCV DNN network loaded from an ONNX file (CPU, OpenCV backend).
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/dnn.hpp>

namespace hylivo::features {

class DnnModel {
 public:
  /// `threads` > 0 sets cv::setNumThreads (process-wide, as OpenCV has one pool).
  /// kModelMissing when OpenCV cannot parse the file.
  DnnModel(const std::filesystem::path& onnx, int threads, std::vector<std::string> outputs);

  /// Runs the network on `input` (an NCHW CV_32F blob); `outputs` receives one
  /// blob per output name, in the order given to the constructor.
  void forward(const cv::Mat& input, std::vector<cv::Mat>& outputs);

 private:
  cv::dnn::Net net_;
  std::vector<std::string> output_names_;
  std::filesystem::path path_;
};

/// Replaces OpenCV DNN's Permute layer (ONNX Transpose), for every network
/// loaded afterwards, by one that copies contiguous runs (the same output
/// bits, several times faster). Idempotent; DnnModel calls it.
void register_fast_permute();

/// Checks that `blob` is a CV_32F 4-D blob [1, channels, rows, cols] (kBadData otherwise).
void check_blob(const cv::Mat& blob, int channels, int rows, int cols, const char* what);

}  // namespace hylivo::features
