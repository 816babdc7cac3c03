#include <hylivo/glue/weights_file.hpp>

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include <hylivo/common/error.hpp>
#include <hylivo/features/safetensors.hpp>

namespace hylivo::glue {

namespace {

constexpr std::string_view kMatMul = "onnx::MatMul_";

template <class T>
std::vector<float> to_float(std::span<const T> values) {
  return {values.begin(), values.end()};
}

// The official names of the Linear weights, in graph order.
std::vector<std::string> matmul_targets(const TensorMap& t) {
  std::vector<std::string> names;
  if (t.contains("input_proj.bias")) names.emplace_back("input_proj.weight");
  names.emplace_back("posenc.Wr.weight");
  const int layers = t.count_indexed("transformers.");
  for (int l = 0; l < layers; ++l) {
    const std::string p = "transformers." + std::to_string(l) + ".";
    for (const char* s : {"self_attn.Wqkv", "self_attn.out_proj", "self_attn.ffn.0", "self_attn.ffn.3",
                          "cross_attn.to_qk", "cross_attn.to_v", "cross_attn.to_out", "cross_attn.ffn.0",
                          "cross_attn.ffn.3"}) {
      names.push_back(p + s + ".weight");
    }
  }
  for (int k = 0; k < layers; ++k) {
    const std::string p = "log_assignment." + std::to_string(k) + ".";
    if (!t.contains(p + "final_proj.bias")) continue;
    names.push_back(p + "final_proj.weight");
    names.push_back(p + "matchability.weight");
  }
  return names;
}

Tensor transposed(const Tensor& t) {
  const auto rows = t.shape[0];
  const auto cols = t.shape[1];
  Tensor out{{cols, rows}, std::vector<float>(t.values.size())};
  for (int64_t r = 0; r < rows; ++r) {
    for (int64_t c = 0; c < cols; ++c) out.values[c * rows + r] = t.values[r * cols + c];
  }
  return out;
}

}  // namespace

TensorMap to_tensor_map(const features::SafeTensors& file) {
  TensorMap map;
  map.source = file.source();
  for (const std::string& name : file.names()) {
    const features::TensorInfo& info = file.info(name);
    Tensor t{info.shape, {}};
    switch (info.dtype) {
      case features::DType::kF32: t.values = to_float(file.f32(name)); break;
      case features::DType::kI64: t.values = to_float(file.i64(name)); break;
      case features::DType::kI32: t.values = to_float(file.i32(name)); break;
    }
    map.tensors.emplace(name, std::move(t));
  }
  return map;
}

TensorMap load_tensor_map(const std::filesystem::path& path) {
  return to_tensor_map(features::SafeTensors::load(path));
}

TensorMap rename_legacy_lightglue(TensorMap tensors) {
  TensorMap out;
  out.source = tensors.source;
  for (auto& [name, tensor] : tensors.tensors) {
    std::string renamed = name;
    for (const std::string block : {"self_attn.", "cross_attn."}) {
      if (!name.starts_with(block)) continue;
      const std::size_t dot = name.find('.', block.size());
      const std::string index = name.substr(block.size(), dot - block.size());
      if (dot == std::string::npos || index.empty() ||
          !std::all_of(index.begin(), index.end(), [](char c) { return c >= '0' && c <= '9'; })) {
        continue;
      }
      renamed = "transformers." + index + "." + block + name.substr(dot + 1);
    }
    out.tensors.emplace(std::move(renamed), std::move(tensor));
  }
  return out;
}

bool is_onnx_export(const TensorMap& tensors) {
  return std::any_of(tensors.tensors.begin(), tensors.tensors.end(),
                     [](const auto& kv) { return kv.first.starts_with(kMatMul); });
}

TensorMap from_lightglue_onnx(const TensorMap& onnx) {
  TensorMap out;
  out.source = onnx.source;
  std::vector<std::pair<long, const Tensor*>> matmuls;
  for (const auto& [name, tensor] : onnx.tensors) {
    if (name.starts_with("net.")) out.tensors.emplace(name.substr(4), tensor);
    if (name.starts_with(kMatMul)) matmuls.emplace_back(std::stol(name.substr(kMatMul.size())), &tensor);
  }
  std::sort(matmuls.begin(), matmuls.end());
  const std::vector<std::string> targets = matmul_targets(out);
  if (targets.size() != matmuls.size()) {
    fail(ErrorCode::kModelMissing, "weights '{}': {} ONNX MatMul weights for {} expected Linear layers; only exports "
         "without early-stopping heads are supported", onnx.source, matmuls.size(), targets.size());
  }
  for (std::size_t i = 0; i < targets.size(); ++i) {
    const Tensor& w = *matmuls[i].second;
    if (w.shape.size() != 2) {
      fail(ErrorCode::kModelMissing, "weights '{}': ONNX MatMul weight {} is not a matrix", onnx.source, matmuls[i].first);
    }
    const std::string bias = targets[i].substr(0, targets[i].size() - 6) + "bias";
    if (out.contains(bias) && static_cast<int64_t>(out.at(bias).values.size()) != w.shape[1]) {
      fail(ErrorCode::kModelMissing, "weights '{}': onnx::MatMul_{} has {} outputs but {} has {} values; the export "
           "order differs from the one expected", onnx.source, matmuls[i].first, w.shape[1], bias,
           out.at(bias).values.size());
    }
    out.tensors.emplace(targets[i], transposed(w));
  }
  return out;
}

}  // namespace hylivo::glue
