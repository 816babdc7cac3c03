#pragma once
// Model weights: the table of known models and their lookup. Search order for
// a file (first hit wins):
//   1. FeaturesConfig::model_dir (YAML features.model_dir), when set;
//   2. $HYLIVO_MODELS_DIR, when set;
//   3. the user cache, where `hylivo models fetch|import` installs:
//      $XDG_CACHE_HOME/hylivo/models (default ~/.cache/hylivo/models);
//   4. <repository>/models: the weights that ship with hylivo (XFeat, LighterGlue);
//   5. <repository>/../shared/models, only where that folder exists (the
//      development team's data; a user's clone has none).
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <hylivo/features/config.hpp>

namespace hylivo::features {

/// How an official download becomes the file hylivo reads.
enum class ModelConversion {
  kNone,            ///< the download is the model file
  kCheckpoint,      ///< PyTorch state dict -> .safetensors (scripts/convert_checkpoint.py)
  kSuperPointOnnx,  ///< PyTorch SuperPointNet state dict -> ONNX (scripts/export_superpoint_onnx.py)
};

struct ModelSpec {
  std::string_view key;          ///< "superpoint", "xfeat", "lighterglue", "superglue_outdoor", ...
  std::string_view file;         ///< path relative to a models directory
  std::string_view description;  ///< what it is
  std::string_view source;       ///< where it comes from, licence
  std::string_view url;          ///< official download (empty: ships in <repository>/models)
  std::string_view sha256;       ///< expected sha256 of the download (empty: none published)
  ModelConversion conversion = ModelConversion::kNone;

  [[nodiscard]] bool ships_with_hylivo() const { return url.empty(); }
  /// File name of the download (the last part of the URL).
  [[nodiscard]] std::string_view download_name() const { return url.substr(url.rfind('/') + 1); }
};

/// Every model hylivo knows about.
std::span<const ModelSpec> model_specs();
/// kConfig for an unknown key.
const ModelSpec& model_spec(std::string_view key);

/// $XDG_CACHE_HOME/hylivo/models, else $HOME/.cache/hylivo/models (empty when neither is set).
std::filesystem::path user_model_cache();
/// <repository>/models: the weights that ship with hylivo.
std::filesystem::path repository_models();

/// The directories searched, in order (see the top of this file).
std::vector<std::filesystem::path> model_search_path(const FeaturesConfig& config);

/// First existing file for the model, if any.
std::optional<std::filesystem::path> find_model(std::string_view key, const FeaturesConfig& config);

/// The model's file; throws hylivo::Error(kModelMissing) naming the file, the
/// directories searched, where it comes from and the command that gets it.
std::filesystem::path require_model(std::string_view key, const FeaturesConfig& config);

/// The one command that installs a missing model, e.g. "hylivo models fetch superglue_outdoor".
std::string model_fetch_command(const ModelSpec& spec);

struct ModelStatus {
  const ModelSpec* spec = nullptr;
  std::optional<std::filesystem::path> path;  ///< empty: missing
  std::uintmax_t size = 0;
  std::string sha256;  ///< hex, when found and requested
};
ModelStatus model_status(const ModelSpec& spec, const FeaturesConfig& config, bool with_checksum);

/// Lower-case hex SHA-256 of a file (kFileNotFound when unreadable).
std::string sha256_file(const std::filesystem::path& path);
/// Lower-case hex SHA-256 of bytes.
std::string sha256_hex(std::span<const std::uint8_t> bytes);

}  // namespace hylivo::features
