#pragma once
// SuperGlue (Sarlin et al., CVPR 2020) as in magicleap/SuperGluePretrainedNetwork:
// keypoint encoder MLP on (normalised x, y, score), attentional GNN with
// alternating self/cross layers, final projection, log-space Sinkhorn optimal
// transport with a learnable dustbin score, mutual selection with a threshold.
// The number of GNN layers and the widths are read from the weights.
#include <vector>

#include <hylivo/glue/lightglue.hpp>
#include <hylivo/glue/match_result.hpp>
#include <hylivo/glue/mutual_filter.hpp>
#include <hylivo/glue/nn.hpp>
#include <hylivo/glue/tensor_map.hpp>

namespace hylivo::glue {

struct SuperGlueOptions {
  int sinkhorn_iterations = 100;
  float match_threshold = 0.2F;
  int heads = 4;  ///< fixed in the reference model (not stored in the weights)
};

/// 1x1 convolution with an optional inference-mode BatchNorm folded in, then ReLU.
struct MlpLayer {
  Linear conv;
  bool relu = false;
};

struct SuperGlueGnnLayer {
  bool cross = false;  ///< names alternate self, cross, self, ...
  Linear q, k, v;      ///< output channels reordered head-major (h * head_dim + e)
  Linear merge;        ///< input channels reordered likewise
  std::vector<MlpLayer> mlp;
};

struct SuperGlueWeights {
  int dim = 0;
  int heads = 0;
  std::vector<MlpLayer> keypoint_encoder;
  std::vector<SuperGlueGnnLayer> layers;
  Linear final_proj;
  float bin_score = 0.F;

  /// From a state dict with the official names (kenc.encoder.*, gnn.layers.*, final_proj, bin_score).
  static SuperGlueWeights from_tensors(const TensorMap& tensors, int heads);
};

/// One image for SuperGlue: keypoints [N, 2] pixels, their detector scores, descriptors [N, D].
struct SuperGlueImage {
  GlueImage image;
  Eigen::Map<const Eigen::VectorXf> scores;
};

class SuperGlue {
 public:
  SuperGlue(SuperGlueWeights weights, SuperGlueOptions options);

  void match(const SuperGlueImage& a, const SuperGlueImage& b, MatchResult& result);

  /// Of the last match(): descriptors after the keypoint encoder / after the GNN, [N, D].
  [[nodiscard]] Eigen::Map<const MatrixRM> encoded(int image) const;
  [[nodiscard]] Eigen::Map<const MatrixRM> final_descriptors(int image) const;
  /// Similarity before optimal transport (M x N) and the Sinkhorn result (M+1) x (N+1).
  [[nodiscard]] Eigen::Map<const MatrixRM> scores_before_transport() const;
  [[nodiscard]] Eigen::Map<const MatrixRM> transport() const;
  [[nodiscard]] const SuperGlueWeights& weights() const { return weights_; }
  [[nodiscard]] std::size_t workspace_bytes() const;

 private:
  struct Image {
    Eigen::Index count = 0;
    Buffer input, hidden_a, hidden_b, x, encoded, delta, q, k, v, context, cat, projected;
  };
  void prepare(const SuperGlueImage& image, int index);
  void mlp(const std::vector<MlpLayer>& layers, const CRef& input, MRef output, Image& img);
  void gnn_layer(const SuperGlueGnnLayer& layer, int index, int source);
  void optimal_transport(Eigen::Index m, Eigen::Index n);

  SuperGlueWeights weights_;
  SuperGlueOptions options_;
  Image images_[2];
  Attention attention_;
  Buffer similarity_, z_, zt_, u_, v_;
  MutualFilter filter_;
};

}  // namespace hylivo::glue
