#pragma once
// Model weights: the table of known models and their lookup. Search order for
// a file (first hit wins):
//   1. FeaturesConfig::model_dir (YAML features.model_dir), when set;
//   2. $HYLIVO_MODELS_DIR, when set;
//   3. <repository>/../shared/models (the default search path).
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <hylivo/features/config.hpp>

namespace hylivo::features {

struct ModelSpec {
  std::string_view key;          ///< "superpoint", "xfeat", "lighterglue", "superglue_outdoor", "superpoint_lightglue"
  std::string_view file;         ///< path relative to a models directory
  std::string_view description;  ///< what it is
  std::string_view source;       ///< where it comes from
  std::string_view convert;      ///< how to obtain / convert it (empty: ready to use)
};

/// Every model hylivo knows about.
std::span<const ModelSpec> model_specs();
/// kConfig for an unknown key.
const ModelSpec& model_spec(std::string_view key);

/// The directories searched, in order (only those configured; existence not checked).
std::vector<std::filesystem::path> model_search_path(const FeaturesConfig& config);

/// First existing file for the model, if any.
std::optional<std::filesystem::path> find_model(std::string_view key, const FeaturesConfig& config);

/// The model's file; throws hylivo::Error(kModelMissing) naming the file, the
/// directories searched, where it comes from and how to convert it.
std::filesystem::path require_model(std::string_view key, const FeaturesConfig& config);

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
