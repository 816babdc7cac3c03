// Reads LightGlue weights by the official cvg/LightGlue parameter names.
#include <cmath>
#include <string>

#include <hylivo/common/error.hpp>
#include <hylivo/glue/lightglue.hpp>

namespace hylivo::glue {

namespace {

FfnWeights read_ffn(const TensorMap& t, const std::string& prefix, int dim) {
  FfnWeights ffn;
  ffn.in = t.linear(prefix + ".0", 2 * dim);
  ffn.norm = {t.vector(prefix + ".1.weight", 2 * dim), t.vector(prefix + ".1.bias", 2 * dim)};
  ffn.out = t.linear(prefix + ".3", 2 * dim);
  return ffn;
}

// The reference views the Wqkv output as [heads, head_dim, 3]; reorder the
// output rows so that q, k and v are contiguous blocks of head-major channels.
Linear reorder_qkv(const Linear& wqkv, int heads, int head_dim) {
  Linear out = wqkv;
  const int dim = heads * head_dim;
  for (int h = 0; h < heads; ++h) {
    for (int d = 0; d < head_dim; ++d) {
      for (int t = 0; t < 3; ++t) {
        const int from = h * 3 * head_dim + d * 3 + t;
        const int to = t * dim + h * head_dim + d;
        out.weight.row(to) = wqkv.weight.row(from);
        out.bias(to) = wqkv.bias(from);
      }
    }
  }
  return out;
}

LightGlueLayerWeights read_layer(const TensorMap& t, int l, int dim, int heads, int head_dim) {
  const std::string self = "transformers." + std::to_string(l) + ".self_attn";
  const std::string cross = "transformers." + std::to_string(l) + ".cross_attn";
  LightGlueLayerWeights layer;
  const Linear wqkv = t.linear(self + ".Wqkv", dim);
  if (wqkv.out() != 3 * dim) {
    fail(ErrorCode::kModelMissing, "weights '{}': {}.Wqkv has {} outputs, expected 3 x {}", t.source, self,
         wqkv.out(), dim);
  }
  layer.self_qkv = reorder_qkv(wqkv, heads, head_dim);
  layer.self_out = t.linear(self + ".out_proj", dim);
  layer.self_ffn = read_ffn(t, self + ".ffn", dim);
  layer.cross_qk = t.linear(cross + ".to_qk", dim);
  layer.cross_v = t.linear(cross + ".to_v", dim);
  layer.cross_out = t.linear(cross + ".to_out", dim);
  layer.cross_ffn = read_ffn(t, cross + ".ffn", dim);
  return layer;
}

}  // namespace

LightGlueWeights LightGlueWeights::from_tensors(const TensorMap& t) {
  LightGlueWeights w;
  const int n_layers = t.count_indexed("transformers.");
  if (n_layers == 0) {
    fail(ErrorCode::kModelMissing, "weights '{}' have no 'transformers.0.*' parameters: not a LightGlue model",
         t.source);
  }
  w.posenc = t.matrix("posenc.Wr.weight");
  if (w.posenc.cols() != 2) {
    fail(ErrorCode::kUnsupported, "weights '{}': posenc.Wr takes {} inputs; only 2 (x, y; add_scale_ori false) "
         "is supported", t.source, w.posenc.cols());
  }
  w.head_dim = static_cast<int>(2 * w.posenc.rows());
  w.dim = static_cast<int>(t.matrix("transformers.0.self_attn.out_proj.weight").rows());
  if (w.head_dim == 0 || w.dim % w.head_dim != 0) {
    fail(ErrorCode::kModelMissing, "weights '{}': width {} is not a multiple of the head size {}", t.source, w.dim,
         w.head_dim);
  }
  w.heads = w.dim / w.head_dim;
  w.input_dim = w.dim;
  if (t.contains("input_proj.weight")) {
    w.input_proj = t.linear("input_proj");
    w.input_dim = static_cast<int>(w.input_proj->in());
  }
  for (int l = 0; l < n_layers; ++l) w.layers.push_back(read_layer(t, l, w.dim, w.heads, w.head_dim));
  w.assignment.resize(n_layers);
  w.token_confidence.resize(n_layers);
  for (int l = 0; l < n_layers; ++l) {
    const std::string head = "log_assignment." + std::to_string(l);
    if (t.contains(head + ".final_proj.weight")) {
      w.assignment[l] = AssignmentWeights{t.linear(head + ".final_proj", w.dim), t.linear(head + ".matchability", w.dim)};
    }
    const std::string token = "token_confidence." + std::to_string(l) + ".token.0";
    if (t.contains(token + ".weight")) w.token_confidence[l] = t.linear(token, w.dim);
    w.confidence_thresholds.push_back(
        static_cast<float>(0.8 + 0.1 * std::exp(-4.0 * l / static_cast<double>(n_layers))));
  }
  if (t.contains("confidence_thresholds")) {
    const Eigen::RowVectorXf stored = t.vector("confidence_thresholds", n_layers);
    for (int l = 0; l < n_layers; ++l) w.confidence_thresholds[l] = stored(l);
  }
  if (!w.assignment.back()) {
    fail(ErrorCode::kModelMissing, "weights '{}' have no 'log_assignment.{}.*': the last layer needs its head",
         t.source, n_layers - 1);
  }
  return w;
}

}  // namespace hylivo::glue
