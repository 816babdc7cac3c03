#pragma once
// Reading state dicts from .safetensors files (official parameter names), and
// the LighterGlue ONNX export whose initializers carry ONNX names.
#include <filesystem>

#include <hylivo/glue/tensor_map.hpp>

namespace hylivo::features {
class SafeTensors;
}

namespace hylivo::glue {

/// Every tensor of the file (I64/I32 values converted to float).
TensorMap to_tensor_map(const features::SafeTensors& file);
TensorMap load_tensor_map(const std::filesystem::path& path);

/// Renames the initializers of a LightGlue ONNX export (the LighterGlue file:
/// `net.<name>` biases and norms, `onnx::MatMul_<k>` weights stored [in, out])
/// to the official state-dict names in the PyTorch layout. The MatMul weights
/// are taken in increasing k, which is the module order of the exported graph:
/// input_proj, posenc.Wr, per layer Wqkv, out_proj, ffn.0, ffn.3, to_qk, to_v,
/// to_out, ffn.0, ffn.3, then final_proj and matchability of each head present.
/// Shapes are checked against the biases; kModelMissing when they disagree.
TensorMap from_lightglue_onnx(const TensorMap& onnx);

/// Renames the layer keys of early cvg/LightGlue checkpoints (`self_attn.<i>.*`,
/// `cross_attn.<i>.*`) to `transformers.<i>.self_attn.*` / `.cross_attn.*`, as the
/// official loader does; other names are kept.
TensorMap rename_legacy_lightglue(TensorMap tensors);

/// True when the map holds ONNX initializer names (`onnx::MatMul_*`).
bool is_onnx_export(const TensorMap& tensors);

}  // namespace hylivo::glue
