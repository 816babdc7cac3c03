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
              "MagicLeap superpoint_v1.pth (academic / non-commercial licence, not redistributed), exported to ONNX",
              "https://github.com/magicleap/SuperGluePretrainedNetwork/raw/master/models/weights/superpoint_v1.pth",
              "52b6708629640ca883673b5d5c097c4ddad37d8048b33f09c8ca0d69db12c40e", ModelConversion::kSuperPointOnnx},
    ModelSpec{"xfeat", "xfeat/xfeat_480x640.onnx",
              "XFeat backbone (ONNX opset 17; image [1,3,480,640] RGB/255 -> feats, keypoints, heatmap at 1/8)",
              "verlab/accelerated_features xfeat.pt (Apache-2.0) exported to ONNX, published in "
              "PranavNedunghat/XFeatTensorRT weights/xfeat.onnx; ships in models/ (models/README.md)",
              "", "", ModelConversion::kNone},
    ModelSpec{"lighterglue", "lighterglue/lighterglue_L3.safetensors",
              "LighterGlue (LightGlue for XFeat), first 3 of 6 trained layers, ONNX initializer names",
              "initializers of noahzhy/xfeat_lightglue_onnx lighterglue_L3.onnx (Apache-2.0); ships in models/ "
              "(models/README.md)",
              "", "", ModelConversion::kNone},
    ModelSpec{"superglue_outdoor", "superglue/superglue_outdoor.safetensors",
              "SuperGlue outdoor weights (official parameter names)",
              "magicleap/SuperGluePretrainedNetwork models/weights/superglue_outdoor.pth (non-commercial licence, "
              "not redistributed)",
              "https://github.com/magicleap/SuperGluePretrainedNetwork/raw/master/models/weights/superglue_outdoor.pth",
              "", ModelConversion::kCheckpoint},
    ModelSpec{"superglue_indoor", "superglue/superglue_indoor.safetensors",
              "SuperGlue indoor weights (official parameter names)",
              "magicleap/SuperGluePretrainedNetwork models/weights/superglue_indoor.pth (non-commercial licence, "
              "not redistributed)",
              "https://github.com/magicleap/SuperGluePretrainedNetwork/raw/master/models/weights/superglue_indoor.pth",
              "", ModelConversion::kCheckpoint},
    ModelSpec{"superpoint_lightglue", "lightglue/superpoint_lightglue.safetensors",
              "LightGlue for SuperPoint (9 layers x 256-d x 4 heads; official parameter names)",
              "cvg/LightGlue release v0.1_arxiv superpoint_lightglue.pth (Apache-2.0)",
              "https://github.com/cvg/LightGlue/releases/download/v0.1_arxiv/superpoint_lightglue.pth",
              "6ff7040d0a497fc6639337946d7538dae07428c18f77a067a0b5a960e7cc551a", ModelConversion::kCheckpoint},
};

std::string env(const char* name) {
  const char* value = std::getenv(name);
  return value != nullptr ? std::string(value) : std::string();
}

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

std::filesystem::path user_model_cache() {
  // XDG Base Directory: a relative $XDG_CACHE_HOME is invalid and ignored.
  if (const std::string xdg = env("XDG_CACHE_HOME"); !xdg.empty() && xdg.front() == '/') {
    return std::filesystem::path(xdg) / "hylivo" / "models";
  }
  if (const std::string home = env("HOME"); !home.empty()) {
    return std::filesystem::path(home) / ".cache" / "hylivo" / "models";
  }
  return {};
}

std::filesystem::path repository_models() { return std::filesystem::path(HYLIVO_SOURCE_DIR) / "models"; }

std::vector<std::filesystem::path> model_search_path(const FeaturesConfig& config) {
  std::vector<std::filesystem::path> dirs;
  if (!config.model_dir.empty()) dirs.emplace_back(config.model_dir);
  if (const std::string dir = env("HYLIVO_MODELS_DIR"); !dir.empty()) dirs.emplace_back(dir);
  if (auto cache = user_model_cache(); !cache.empty()) dirs.push_back(std::move(cache));
  dirs.push_back(repository_models());
  // The team's data beside the checkout: searched only where it exists, so a
  // user's clone neither sees nor depends on it.
  const auto shared = (std::filesystem::path(HYLIVO_SOURCE_DIR) / ".." / "shared" / "models").lexically_normal();
  std::error_code ec;
  if (std::filesystem::is_directory(shared, ec)) dirs.push_back(shared);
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

std::string model_fetch_command(const ModelSpec& spec) {
  if (spec.ships_with_hylivo()) return "git checkout -- models (it ships with hylivo)";
  return "hylivo models fetch " + std::string(spec.key);
}

std::filesystem::path require_model(std::string_view key, const FeaturesConfig& config) {
  if (auto path = find_model(key, config)) return *path;
  const ModelSpec& spec = model_spec(key);
  std::string searched;
  for (const auto& dir : model_search_path(config)) searched += (searched.empty() ? "" : ", ") + dir.string();
  fail(ErrorCode::kModelMissing,
       "model '{}' missing: {} not found in {} (set features.model_dir or HYLIVO_MODELS_DIR); get it with: {} "
       "(from {})",
       spec.key, spec.file, searched, model_fetch_command(spec), spec.url.empty() ? spec.source : spec.url);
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
