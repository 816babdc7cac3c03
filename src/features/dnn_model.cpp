#include <hylivo/features/dnn_model.hpp>

#include <opencv2/core.hpp>

#include <hylivo/common/error.hpp>

namespace hylivo::features {

DnnModel::DnnModel(const std::filesystem::path& onnx, int threads, std::vector<std::string> outputs)
    : output_names_(std::move(outputs)), path_(onnx) {
  if (threads > 0) cv::setNumThreads(threads);
  register_fast_permute();
  try {
    net_ = cv::dnn::readNetFromONNX(onnx.string());
  } catch (const cv::Exception& e) {
    fail(ErrorCode::kModelMissing, "OpenCV DNN cannot load {}: {} (re-download the model file)", onnx.string(),
         e.what());
  }
  if (net_.empty()) fail(ErrorCode::kModelMissing, "OpenCV DNN loaded an empty network from {}", onnx.string());
  net_.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  net_.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
}

void DnnModel::forward(const cv::Mat& input, std::vector<cv::Mat>& outputs) {
  try {
    net_.setInput(input);
    net_.forward(outputs, output_names_);
  } catch (const cv::Exception& e) {
    fail(ErrorCode::kBadData, "OpenCV DNN failed on {}: {}", path_.string(), e.what());
  }
}

void check_blob(const cv::Mat& blob, int channels, int rows, int cols, const char* what) {
  if (blob.type() != CV_32F || blob.dims != 4 || blob.size[0] != 1 || blob.size[1] != channels ||
      blob.size[2] != rows || blob.size[3] != cols || !blob.isContinuous()) {
    std::string shape;
    for (int i = 0; i < blob.dims; ++i) shape += fmt::format("{}{}", i == 0 ? "" : "x", blob.size[i]);
    fail(ErrorCode::kBadData, "{}: expected a float blob 1x{}x{}x{}, got {} of type {}", what, channels, rows, cols,
         shape, blob.type());
  }
}

}  // namespace hylivo::features
