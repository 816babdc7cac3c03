#pragma once
// The XFeat backbone and heads (verlab's XFeatModel.forward) on hylivo's own
// kernels: channel-last activations, 3 x 3 convolutions as row-wise im2col +
// GEMM (kernels.hpp), 1 x 1 convolutions as GEMM, batch norms already folded
// into the convolutions of the ONNX export. The weights are read from the same
// ONNX file OpenCV DNN runs (through OpenCV's importer), and every layer is
// checked against the architecture below, so a different graph is an error,
// never a silent mismatch. Results do not depend on the thread count.
#include <array>
#include <cstddef>
#include <filesystem>
#include <memory>
#include <vector>

#include <tbb/task_arena.h>

namespace hylivo::features {

class XFeatNet {
 public:
  static constexpr int kWidth = 640;
  static constexpr int kHeight = 480;
  static constexpr int kCellsX = kWidth / 8;
  static constexpr int kCellsY = kHeight / 8;

  /// Reads the weights of `onnx` (xfeat_480x640.onnx); fails with one clear error otherwise.
  /// `threads` > 0 runs the layers on at most that many threads (0: TBB's default).
  explicit XFeatNet(const std::filesystem::path& onnx, int threads = 0);

  /// Runs the network on the 480 x 640 grey input (the mean of R, G, B in [0, 1],
  /// row-major). The outputs stay valid until the next call, channel-major as the
  /// ONNX outputs: feats [64][60][80], keypoints [65][60][80] logits, heatmap [60][80].
  void forward(const float* grey);

  [[nodiscard]] const float* feats() const { return feats_.data(); }
  [[nodiscard]] const float* keypoints() const { return keypoints_.data(); }
  [[nodiscard]] const float* heatmap() const { return heatmap_.data(); }

  /// A convolution with its batch norm folded in: weights as a GEMM operand
  /// [k * k * in][out_ld] (zero columns up to out_ld, a multiple of the GEMM tile).
  struct Conv {
    int in = 0;
    int out = 0;
    int out_ld = 0;
    int kernel = 1;
    int stride = 1;
    bool relu = true;
    std::vector<float> weight;
    std::vector<float> bias;  ///< [out_ld]
  };

  /// Channel-last activation with a zero border of `pad` pixels.
  struct Tensor {
    int h = 0;
    int w = 0;
    int c = 0;
    int pad = 0;
    std::vector<float> data;
    void shape(int height, int width, int channels, int border);
    [[nodiscard]] float* at(int y, int x) {
      return data.data() + ((static_cast<std::ptrdiff_t>(y) + pad) * (w + 2 * pad) + x + pad) * c;
    }
    [[nodiscard]] const float* at(int y, int x) const {
      return data.data() + ((static_cast<std::ptrdiff_t>(y) + pad) * (w + 2 * pad) + x + pad) * c;
    }
  };

 private:
  enum Layer : int {
    kB1_0, kB1_1, kB1_2, kB1_3, kSkip, kB2_0, kB2_1, kB3_0, kB3_1, kB3_2, kB4_0, kB4_1, kB4_2,
    kB5_0, kB5_1, kB5_2, kB5_3, kF0, kF1, kF2, kH0, kH1, kH2, kK0, kK1, kK2, kK3, kLayers
  };

  void load(const std::filesystem::path& onnx);
  void layers(const float* grey);
  void run(Layer layer, const Tensor& in, Tensor& out, int out_pad);

  std::array<Conv, kLayers> conv_{};
  std::unique_ptr<tbb::task_arena> arena_;  ///< features.threads > 0
  float norm_eps_ = 1e-5F;
  float norm_scale_ = 1.F;
  float norm_bias_ = 0.F;
  std::vector<Tensor> t_;  ///< activations, reused from frame to frame
  std::vector<float> feats_, keypoints_, heatmap_;
};

}  // namespace hylivo::features
