#pragma once
// XFeat (Potje et al., CVPR 2024): backbone on hylivo's kernels (xfeat_net.hpp)
// or through OpenCV DNN (features.xfeat.backend; fixed 480 x 640 input), sparse
// post-processing as verlab's XFeat.detectAndCompute; see
// ../shared/testdata/xfeat/README.md for the exact steps.
#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include <hylivo/features/config.hpp>
#include <hylivo/features/dnn_model.hpp>
#include <hylivo/features/features.hpp>
#include <hylivo/features/xfeat_net.hpp>

namespace hylivo::features {

/// Dense outputs at 1/8, channel-major: feats [64][hc][wc] (not normalised),
/// keypoints [65][hc][wc] logits, heatmap [hc][wc] reliability.
struct XFeatDense {
  const float* feats = nullptr;
  const float* keypoints = nullptr;
  const float* heatmap = nullptr;
  int hc = 0;
  int wc = 0;
  int channels = 64;
};

/// Reusable buffers of the post-processing.
struct XFeatScratch {
  cv::Mat softmax, repeated, cell_max, cell_sum;  ///< 65 x cells (2), 1 x cells (2)
  cv::Mat heat;                         ///< H x W keypoint heatmap (CV_32F)
  cv::Mat local_max;  ///< 5 x 5 max filter of heat
  cv::Mat above, is_max;                ///< CV_8U masks
  std::vector<cv::Point> points;        ///< NMS survivors, row-major
  std::vector<std::int32_t> candidates;
  std::vector<float> scores;  ///< per candidate
  std::vector<std::int32_t> order;
  std::vector<float> unit_feats;  ///< [hc][wc][channels], L2-normalised
};

/// Steps 1-8 of the reference for an input of H x W = 8hc x 8wc; keypoints
/// (x, y, score) in input pixels sorted by score, descriptors CV_32F [N, 64].
void xfeat_postprocess(const XFeatDense& dense, const XFeatConfig& config, XFeatScratch& scratch, Features& out);

class XFeatExtractor final : public Extractor {
 public:
  static constexpr int kWidth = 640;
  static constexpr int kHeight = 480;

  XFeatExtractor(const std::filesystem::path& onnx, const FeaturesConfig& config);
  void extract(const cv::Mat& image, Features& out) override;
  [[nodiscard]] std::string name() const override { return "xfeat"; }
  /// The dense outputs of the last extract() (valid until the next call).
  [[nodiscard]] XFeatDense dense() const;

 private:
  void fill_input(const cv::Mat& image);

  XFeatConfig config_;
  std::unique_ptr<XFeatNet> net_;    ///< backend native
  std::unique_ptr<DnnModel> model_;  ///< backend opencv
  cv::Mat resized_, blob_;
  cv::Mat grey_;  ///< native input: mean of R, G, B in [0, 1]
  std::array<cv::Mat, 3> planes8_;
  std::vector<cv::Mat> channels_;
  std::vector<cv::Mat> outputs_;
  XFeatScratch scratch_;
};

}  // namespace hylivo::features
