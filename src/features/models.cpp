#include <hylivo/features/models.hpp>

#include <array>
#include <cstdlib>
#include <system_error>

#include <hylivo/common/error.hpp>

namespace hylivo::features {

namespace {

constexpr std::array kModels{
    ModelSpec{"superpoint", "superpoint/superpoint_v1.onnx",
              "SuperPoint v1 CNN (ONNX opset 11; image [1,1,H,W] gray/255 -> semi [1,65,H/8,W/8], desc [1,256,H/8,W/8])",
              "MagicLeap superpoint_v1 weights (academic / non-commercial licence) as stored at fp16 in "
              "BayRanger/superpoint.cpp, upcast to fp32; see ../shared/models/README.md",
              ""},
    ModelSpec{"xfeat", "xfeat/xfeat_480x640.onnx",
              "XFeat backbone (ONNX opset 17; image [1,3,480,640] RGB/255 -> feats, keypoints, heatmap at 1/8)",
              "verlab/accelerated_features xfeat.pt (Apache-2.0) exported to ONNX, published in "
              "PranavNedunghat/XFeatTensorRT weights/xfeat.onnx",
              ""},
    ModelSpec{"lighterglue", "lighterglue/lighterglue_L3.safetensors",
              "LighterGlue (LightGlue for XFeat), first 3 of 6 trained layers, ONNX initializer names",
              "initializers of noahzhy/xfeat_lightglue_onnx lighterglue_L3.onnx (Apache-2.0)", ""},
    ModelSpec{"superglue_outdoor", "superglue/superglue_outdoor.safetensors",
              "SuperGlue outdoor weights (official parameter names), user supplied",
              "magicleap/SuperGluePretrainedNetwork models/weights/superglue_outdoor.pth (non-commercial licence)",
              "convert the PyTorch checkpoint with: python3 -c \"import torch; from safetensors.torch import save_file; "
              "sd = torch.load('superglue_outdoor.pth', map_location='cpu'); sd = sd.get('model', sd); "
              "save_file({k: v.float().contiguous() for k, v in sd.items()}, 'superglue_outdoor.safetensors')\""},
    ModelSpec{"superpoint_lightglue", "lightglue/superpoint_lightglue.safetensors",
              "LightGlue for SuperPoint (9 layers x 256-d x 4 heads; official parameter names), user supplied",
              "cvg/LightGlue release v0.1_arxiv superpoint_lightglue.pth (Apache-2.0)",
              "convert the PyTorch checkpoint with: python3 -c \"import torch; from safetensors.torch import save_file; "
              "sd = torch.load('superpoint_lightglue.pth', map_location='cpu'); sd = sd.get('model', sd); "
              "save_file({k: v.float().contiguous() for k, v in sd.items()}, 'superpoint_lightglue.safetensors')\""},
};

}  // namespace

std::span<const ModelSpec> model_specs() { return kModels; }

const ModelSpec& model_spec(std::string_view key) {
  for (const ModelSpec& spec : kModels) {
    if (spec.key == key) return spec;
  }
  std::string known;
  for (const ModelSpec& spec : kModels) known += (known.empty() ? "" : ", ") + std::string(spec.key);
  fail(ErrorCode::kConfig, "unknown model '{}'; known models: {}", key, known);
}

std::vector<std::filesystem::path> model_search_path(const FeaturesConfig& config) {
  std::vector<std::filesystem::path> dirs;
  if (!config.model_dir.empty()) dirs.emplace_back(config.model_dir);
  if (const char* env = std::getenv("HYLIVO_MODELS_DIR"); env != nullptr && *env != '\0') dirs.emplace_back(env);
  dirs.push_back((std::filesystem::path(HYLIVO_SOURCE_DIR) / ".." / "shared" / "models").lexically_normal());
  return dirs;
}

std::optional<std::filesystem::path> find_model(std::string_view key, const FeaturesConfig& config) {
  const ModelSpec& spec = model_spec(key);
  for (const std::filesystem::path& dir : model_search_path(config)) {
    std::error_code ec;
    const std::filesystem::path candidate = dir / spec.file;
    if (std::filesystem::is_regular_file(candidate, ec)) return candidate;
  }
  return std::nullopt;
}

std::filesystem::path require_model(std::string_view key, const FeaturesConfig& config) {
  if (auto path = find_model(key, config)) return *path;
  const ModelSpec& spec = model_spec(key);
  std::string searched;
  for (const auto& dir : model_search_path(config)) searched += (searched.empty() ? "" : ", ") + dir.string();
  fail(ErrorCode::kModelMissing,
       "model '{}' missing: {} not found in {} (set features.model_dir or HYLIVO_MODELS_DIR); it comes from {}{}{}",
       spec.key, spec.file, searched, spec.source, spec.convert.empty() ? "" : "; ", spec.convert);
}

ModelStatus model_status(const ModelSpec& spec, const FeaturesConfig& config, bool with_checksum) {
  ModelStatus status;
  status.spec = &spec;
  status.path = find_model(spec.key, config);
  if (status.path) {
    status.size = std::filesystem::file_size(*status.path);
    if (with_checksum) status.sha256 = sha256_file(*status.path);
  }
  return status;
}

}  // namespace hylivo::features
