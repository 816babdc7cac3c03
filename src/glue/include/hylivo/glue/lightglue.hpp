#pragma once
// LightGlue (Lindenberger et al., ICCV 2023) as in cvg/LightGlue: input
// projection, learnable Fourier positional encoding applied as rotary
// embedding, self/cross attention layers, the log-assignment head with
// matchability, mutual filtering, adaptive depth (early stop on token
// confidence) and width (pruning of unmatchable points). One implementation
// for every variant: depth, width and heads are read from the weights
// (SuperPoint-LightGlue: 9 x 256 x 4; LighterGlue for XFeat: 96-d, 1 head).
#include <functional>
#include <optional>
#include <vector>

#include <hylivo/glue/match_result.hpp>
#include <hylivo/glue/mutual_filter.hpp>
#include <hylivo/glue/nn.hpp>
#include <hylivo/glue/tensor_map.hpp>

namespace hylivo::glue {

struct LightGlueOptions {
  float depth_confidence = 0.95F;  ///< early stop when this fraction of points is confident; <= 0: off
  float width_confidence = 0.99F;  ///< prune points with matchability <= 1 - this; <= 0: off
  float filter_threshold = 0.1F;   ///< minimum score of a mutual match
  int pruning_min_points = -1;     ///< prune an image only when it has more points (reference on CPU: -1)
};

struct FfnWeights {
  Linear in;  ///< 2D -> 2D
  ChannelAffine norm;
  Linear out;  ///< 2D -> D
};

struct LightGlueLayerWeights {
  Linear self_qkv;  ///< rows reordered to [q | k | v], each head-major (h * head_dim + d)
  Linear self_out;
  FfnWeights self_ffn;
  Linear cross_qk, cross_v, cross_out;
  FfnWeights cross_ffn;
};

struct AssignmentWeights {
  Linear final_proj;
  Linear matchability;  ///< D -> 1
};

struct LightGlueWeights {
  int input_dim = 0;
  int dim = 0;
  int heads = 0;
  int head_dim = 0;
  std::optional<Linear> input_proj;  ///< absent when input_dim == dim
  MatrixRM posenc;                   ///< Wr [head_dim / 2, 2]
  std::vector<LightGlueLayerWeights> layers;
  std::vector<std::optional<AssignmentWeights>> assignment;  ///< per layer; may be absent
  std::vector<std::optional<Linear>> token_confidence;       ///< per layer but the last; may be absent
  std::vector<float> confidence_thresholds;                  ///< per layer

  /// From a state dict with the official cvg/LightGlue names.
  static LightGlueWeights from_tensors(const TensorMap& tensors);
};

/// One image's input: keypoints [N, 2] in pixels (x, y), descriptors [N, input_dim].
struct GlueImage {
  Eigen::Map<const MatrixRM> keypoints;
  Eigen::Map<const MatrixRM> descriptors;
  float width = 0.F;
  float height = 0.F;
};

/// State after one transformer layer (before any pruning of that layer).
struct LightGlueLayerView {
  int layer = 0;
  CRef desc0, desc1;                             ///< over the points still present
  const float* token0 = nullptr;  ///< token confidence per present point, when computed
  const float* token1 = nullptr;
};

class LightGlue {
 public:
  LightGlue(LightGlueWeights weights, LightGlueOptions options);

  /// Matches a against b; result vectors are over the original points.
  void match(const GlueImage& a, const GlueImage& b, MatchResult& result);

  /// Log-assignment (M'+1) x (N'+1) of the last match() over the points still present.
  [[nodiscard]] Eigen::Map<const MatrixRM> log_assignment() const { return {la_data_, la_rows_, la_cols_}; }
  [[nodiscard]] const LightGlueWeights& weights() const { return weights_; }
  [[nodiscard]] const LightGlueOptions& options() const { return options_; }
  /// Called after every layer (testing and inspection only; allocates nothing itself).
  void set_layer_observer(std::function<void(const LightGlueLayerView&)> observer) {
    observer_ = std::move(observer);
  }
  [[nodiscard]] std::size_t workspace_bytes() const;

 private:
  void prepare(const GlueImage& image, int index);
  void self_block(const LightGlueLayerWeights& layer, int index);
  void cross_block(const LightGlueLayerWeights& layer);
  void ffn_residual(const FfnWeights& ffn, int index);
  void token_confidence(const Linear& token, int index);
  [[nodiscard]] bool should_stop(int layer, Eigen::Index total_points);
  void prune(int layer, int index);
  void assign(const AssignmentWeights& head);
  void finish(const AssignmentWeights& head, bool pruning, int executed, Eigen::Index m, Eigen::Index n,
              MatchResult& result);

  LightGlueWeights weights_;
  LightGlueOptions options_;
  std::function<void(const LightGlueLayerView&)> observer_;

  struct Image {
    Eigen::Index count = 0;  ///< points still present
    Buffer x, cos, sin, a, v, context, cat, hidden, projected;
    std::vector<int> index;  ///< original index of each present point
    std::vector<int> prune;
    Buffer token;
    bool has_token = false;
  };
  Image images_[2];
  Buffer qkv_, similarity_, la_, keys_t_;
  const float* la_data_ = nullptr;
  Eigen::Index la_rows_ = 0;
  Eigen::Index la_cols_ = 0;
  Attention attention_;
  MutualFilter filter_;
  std::vector<int> scratch_rows_;
  Buffer lse_rows_, lse_cols_, row_max_, col_max_, z0_, z1_;
};

}  // namespace hylivo::glue
