// Reads SuperGlue weights by the official MagicLeap parameter names.
#include <cmath>
#include <string>

#include <hylivo/common/error.hpp>
#include <hylivo/glue/superglue.hpp>

namespace hylivo::glue {

namespace {

constexpr float kBatchNormEps = 1e-5F;

// nn.Sequential of Conv1d(k=1) [BatchNorm1d ReLU] ... Conv1d under `prefix`.
std::vector<MlpLayer> read_mlp(const TensorMap& t, const std::string& prefix) {
  std::vector<MlpLayer> layers;
  int i = 0;
  while (t.contains(prefix + std::to_string(i) + ".weight")) {
    MlpLayer layer{t.linear(prefix + std::to_string(i)), false};
    const std::string bn = prefix + std::to_string(i + 1);
    if (t.contains(bn + ".running_mean")) {
      const auto c = static_cast<int>(layer.conv.out());
      const Eigen::RowVectorXf scale =
          t.vector(bn + ".weight", c).array() / (t.vector(bn + ".running_var", c).array() + kBatchNormEps).sqrt();
      const Eigen::RowVectorXf shift = t.vector(bn + ".bias", c).array() - t.vector(bn + ".running_mean", c).array() * scale.array();
      layer.conv.weight = scale.transpose().asDiagonal() * layer.conv.weight;
      layer.conv.bias = (layer.conv.bias.array() * scale.array() + shift.array()).matrix();
      layer.relu = true;
      i += 3;  // conv, BatchNorm, ReLU
    } else {
      i += 1;
    }
    if (!layers.empty() && layers.back().conv.out() != layer.conv.in()) {
      fail(ErrorCode::kModelMissing, "weights '{}': {}{} takes {} channels but the previous layer gives {}", t.source,
           prefix, i, layer.conv.in(), layers.back().conv.out());
    }
    layers.push_back(std::move(layer));
  }
  if (layers.empty()) fail(ErrorCode::kModelMissing, "weights '{}' have no '{}0.weight': not a SuperGlue model", t.source, prefix);
  return layers;
}

// Reference heads: channel c = e * heads + h; ours: h * head_dim + e.
int head_major(int c, int heads, int head_dim) { return (c % heads) * head_dim + c / heads; }

Linear reorder_outputs(const Linear& l, int heads) {
  Linear out = l;
  const int head_dim = static_cast<int>(l.out()) / heads;
  for (int c = 0; c < l.out(); ++c) {
    const int to = head_major(c, heads, head_dim);
    out.weight.row(to) = l.weight.row(c);
    out.bias(to) = l.bias(c);
  }
  return out;
}

Linear reorder_inputs(const Linear& l, int heads) {
  Linear out = l;
  const int head_dim = static_cast<int>(l.in()) / heads;
  for (int c = 0; c < l.in(); ++c) out.weight.col(head_major(c, heads, head_dim)) = l.weight.col(c);
  return out;
}

}  // namespace

SuperGlueWeights SuperGlueWeights::from_tensors(const TensorMap& t, int heads) {
  SuperGlueWeights w;
  w.keypoint_encoder = read_mlp(t, "kenc.encoder.");
  w.dim = static_cast<int>(w.keypoint_encoder.back().conv.out());
  if (w.keypoint_encoder.front().conv.in() != 3) {
    fail(ErrorCode::kModelMissing, "weights '{}': the keypoint encoder takes {} inputs, expected 3 (x, y, score)",
         t.source, w.keypoint_encoder.front().conv.in());
  }
  if (heads <= 0 || w.dim % heads != 0) {
    fail(ErrorCode::kConfig, "SuperGlue: {} heads do not divide the width {}", heads, w.dim);
  }
  w.heads = heads;
  const int n_layers = t.count_indexed("gnn.layers.");
  for (int l = 0; l < n_layers; ++l) {
    const std::string p = "gnn.layers." + std::to_string(l) + ".";
    SuperGlueGnnLayer layer;
    layer.cross = (l % 2) == 1;
    layer.q = reorder_outputs(t.linear(p + "attn.proj.0", w.dim), heads);
    layer.k = reorder_outputs(t.linear(p + "attn.proj.1", w.dim), heads);
    layer.v = reorder_outputs(t.linear(p + "attn.proj.2", w.dim), heads);
    layer.merge = reorder_inputs(t.linear(p + "attn.merge", w.dim), heads);
    layer.mlp = read_mlp(t, p + "mlp.");
    if (layer.mlp.front().conv.in() != 2 * w.dim || layer.mlp.back().conv.out() != w.dim) {
      fail(ErrorCode::kModelMissing, "weights '{}': {}mlp maps {} -> {} channels, expected {} -> {}", t.source, p,
           layer.mlp.front().conv.in(), layer.mlp.back().conv.out(), 2 * w.dim, w.dim);
    }
    w.layers.push_back(std::move(layer));
  }
  w.final_proj = t.linear("final_proj", w.dim);
  w.bin_score = t.scalar("bin_score");
  return w;
}

}  // namespace hylivo::glue
