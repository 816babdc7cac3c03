#pragma once
// Installing model weights into the user cache (`hylivo models fetch|import`):
// the official file is checked against its sha256, converted where hylivo
// reads another format (PyTorch checkpoint -> safetensors / ONNX, with Debian's
// python3-torch), loaded once by the code that will use it, and only then moved
// into place with one rename. Whatever fails, nothing partial is left behind.
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

#include <hylivo/features/models.hpp>

namespace hylivo::models {

struct InstallOptions {
  std::filesystem::path cache;  ///< destination models folder (empty: features::user_model_cache())
  std::string sha256;           ///< expected sha256 of the source file (empty: the spec's, where it applies)
  std::string url;              ///< fetch from here instead of the spec's official URL (a mirror)
  bool progress = true;         ///< progress bar on a terminal
  std::function<void(const std::string&)> log;  ///< one line per step (nullptr: silent)
};

struct InstallResult {
  std::filesystem::path path;  ///< the installed file
  std::string source_sha256;   ///< sha256 of what was downloaded / imported
  bool verified = false;       ///< source_sha256 was checked against an expected value
  std::uintmax_t size = 0;     ///< bytes of the installed file
};

/// Downloads the model from its official URL (or options.url) and installs it.
/// kModelMissing with one line naming the URL and the way to import by hand
/// when it cannot be reached; kConfig for a model that ships with hylivo and
/// has no URL (unless options.url is given).
InstallResult fetch_model(const features::ModelSpec& spec, const InstallOptions& options);

/// Installs a file the user already has (the official download, or a file in
/// hylivo's format, e.g. a converted .safetensors).
InstallResult import_model(const features::ModelSpec& spec, const std::filesystem::path& file,
                           const InstallOptions& options);

/// The model a file name stands for: the official download name
/// (superglue_outdoor.pth) or hylivo's file name (superglue_outdoor.safetensors);
/// nullptr when none matches.
const features::ModelSpec* model_for_file(const std::filesystem::path& file);

/// True for a PyTorch checkpoint (.pth, .pt, .ckpt, .tar), which needs converting.
bool is_checkpoint(const std::filesystem::path& file);

}  // namespace hylivo::models
