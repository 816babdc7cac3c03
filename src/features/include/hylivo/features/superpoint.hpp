#pragma once
// SuperPoint (DeTone et al. 2018): CNN through OpenCV DNN, post-processing as
// the MagicLeap reference (SuperPointFrontend.run), see
// ../shared/testdata/superpoint/README.md for the exact steps.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include <hylivo/features/config.hpp>
#include <hylivo/features/dnn_model.hpp>
#include <hylivo/features/features.hpp>

namespace hylivo::features {

/// Dense network outputs at 1/8: semi [65][hc][wc] logits, desc [256][hc][wc] (channel-major).
struct SuperPointDense {
  const float* semi = nullptr;
  const float* desc = nullptr;
  int hc = 0;
  int wc = 0;
  int channels = 256;
};

/// Reusable buffers of the post-processing (no allocation in the steady state).
struct SuperPointScratch {
  std::vector<float> heat;          ///< H x W
  std::vector<std::int32_t> order;  ///< candidate pixel indices
  std::vector<std::int8_t> grid;    ///< NMS grid (H + 2r) x (W + 2r)
};

/// Steps 1-7 of the reference on dense outputs for an H x W = 8hc x 8wc input;
/// keypoints in input pixels, descriptors CV_32F [N, channels], sorted by score.
void superpoint_postprocess(const SuperPointDense& dense, const SuperPointConfig& config, SuperPointScratch& scratch,
                            Features& out);

class SuperPointExtractor final : public Extractor {
 public:
  SuperPointExtractor(const std::filesystem::path& onnx, const FeaturesConfig& config);
  void extract(const cv::Mat& image, Features& out) override;
  [[nodiscard]] std::string name() const override { return "superpoint"; }

  /// The dense outputs of the last extract() (valid until the next call).
  [[nodiscard]] SuperPointDense dense() const;

 private:
  SuperPointConfig config_;
  DnnModel model_;
  cv::Mat gray_, resized_, plane_, blob_;
  std::vector<cv::Mat> outputs_;
  SuperPointScratch scratch_;
};

}  // namespace hylivo::features
