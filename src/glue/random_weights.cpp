#include <hylivo/glue/random_weights.hpp>

#include <cmath>
#include <random>
#include <string>

namespace hylivo::glue {

namespace {

class Generator {
 public:
  explicit Generator(std::uint32_t seed) : rng_(seed) {}

  void linear(TensorMap& map, const std::string& prefix, int in, int out, bool bias = true) {
    const float bound = 1.F / std::sqrt(static_cast<float>(in));
    map.tensors[prefix + ".weight"] = uniform({out, in}, bound);
    if (bias) map.tensors[prefix + ".bias"] = uniform({out}, bound);
  }
  void norm(TensorMap& map, const std::string& prefix, int channels, bool running_stats) {
    map.tensors[prefix + ".weight"] = uniform({channels}, 0.2F, 1.F);
    map.tensors[prefix + ".bias"] = uniform({channels}, 0.1F);
    if (running_stats) {
      map.tensors[prefix + ".running_mean"] = uniform({channels}, 0.1F);
      map.tensors[prefix + ".running_var"] = uniform({channels}, 0.5F, 1.F);
    }
  }
  Tensor uniform(std::vector<int64_t> shape, float bound, float centre = 0.F) {
    std::int64_t n = 1;
    for (const auto d : shape) n *= d;
    std::uniform_real_distribution<float> u(centre - bound, centre + bound);
    Tensor t{std::move(shape), std::vector<float>(static_cast<std::size_t>(n))};
    for (float& v : t.values) v = u(rng_);
    return t;
  }

 private:
  std::mt19937 rng_;
};

}  // namespace

TensorMap random_lightglue_tensors(const LightGlueShape& s, std::uint32_t seed) {
  Generator g(seed);
  TensorMap map;
  map.source = "random LightGlue weights";
  const int d = s.dim;
  if (s.input_dim != d) g.linear(map, "input_proj", s.input_dim, d);
  map.tensors["posenc.Wr.weight"] = g.uniform({d / s.heads / 2, 2}, 1.F);
  for (int l = 0; l < s.layers; ++l) {
    const std::string p = "transformers." + std::to_string(l) + ".";
    g.linear(map, p + "self_attn.Wqkv", d, 3 * d);
    g.linear(map, p + "self_attn.out_proj", d, d);
    g.linear(map, p + "cross_attn.to_qk", d, d);
    g.linear(map, p + "cross_attn.to_v", d, d);
    g.linear(map, p + "cross_attn.to_out", d, d);
    for (const char* block : {"self_attn.ffn", "cross_attn.ffn"}) {
      g.linear(map, p + block + ".0", 2 * d, 2 * d);
      g.norm(map, p + block + ".1", 2 * d, false);
      g.linear(map, p + block + ".3", 2 * d, d);
    }
    const std::string head = "log_assignment." + std::to_string(l);
    g.linear(map, head + ".final_proj", d, d);
    g.linear(map, head + ".matchability", d, 1);
    if (l + 1 < s.layers) g.linear(map, "token_confidence." + std::to_string(l) + ".token.0", d, 1);
  }
  return map;
}

TensorMap random_superglue_tensors(const SuperGlueShape& s, std::uint32_t seed) {
  Generator g(seed);
  TensorMap map;
  map.source = "random SuperGlue weights";
  const int d = s.dim;
  const int widths[] = {3, 32, 64, 128, 256, d};
  for (int i = 0; i < 5; ++i) {
    const std::string conv = "kenc.encoder." + std::to_string(3 * i);
    g.linear(map, conv, widths[i], widths[i + 1]);
    if (i < 4) g.norm(map, "kenc.encoder." + std::to_string(3 * i + 1), widths[i + 1], true);
  }
  for (int l = 0; l < 2 * s.layer_pairs; ++l) {
    const std::string p = "gnn.layers." + std::to_string(l) + ".";
    g.linear(map, p + "attn.merge", d, d);
    for (int k = 0; k < 3; ++k) g.linear(map, p + "attn.proj." + std::to_string(k), d, d);
    g.linear(map, p + "mlp.0", 2 * d, 2 * d);
    g.norm(map, p + "mlp.1", 2 * d, true);
    g.linear(map, p + "mlp.3", 2 * d, d);
  }
  g.linear(map, "final_proj", d, d);
  map.tensors["bin_score"] = Tensor{{}, {1.F}};
  return map;
}

}  // namespace hylivo::glue
