// hylivo models: list the model weights hylivo knows, found (path, size,
// sha256) or missing (file name, where it comes from, how to convert it).
#include <memory>
#include <string>

#include <fmt/format.h>

#include <hylivo/features/models.hpp>

#include "command.hpp"

namespace hylivo::cli {
namespace {

struct ModelsArgs {
  std::string model_dir;
  bool no_checksum = false;
};

std::string human_size(std::uintmax_t bytes) {
  if (bytes >= 1'000'000) return fmt::format("{:.1f} MB", static_cast<double>(bytes) / 1e6);
  if (bytes >= 1'000) return fmt::format("{:.1f} kB", static_cast<double>(bytes) / 1e3);
  return fmt::format("{} B", bytes);
}

void run_models(const ModelsArgs& a) {
  features::FeaturesConfig config;
  config.model_dir = a.model_dir;
  fmt::print("search path (first hit wins):\n");
  for (const auto& dir : features::model_search_path(config)) fmt::print("  {}\n", dir.string());
  int missing = 0;
  for (const features::ModelSpec& spec : features::model_specs()) {
    const features::ModelStatus s = features::model_status(spec, config, !a.no_checksum);
    fmt::print("\n{:<21} {}\n", spec.key, s.path ? "found" : "MISSING");
    fmt::print("  {}\n", spec.description);
    if (s.path) {
      fmt::print("  path   {}\n  size   {} ({} bytes)\n", s.path->string(), human_size(s.size), s.size);
      if (!s.sha256.empty()) fmt::print("  sha256 {}\n", s.sha256);
    } else {
      ++missing;
      fmt::print("  file   {} (in one of the directories above)\n", spec.file);
    }
    fmt::print("  source {}\n", spec.source);
    if (!s.path && !spec.convert.empty()) fmt::print("  {}\n", spec.convert);
  }
  fmt::print("\n{} of {} models found; configurations that need a missing one fail at start-up.\n",
             features::model_specs().size() - static_cast<std::size_t>(missing), features::model_specs().size());
}

void setup_models(CLI::App& sub) {
  auto args = std::make_shared<ModelsArgs>();
  sub.add_option("--model-dir", args->model_dir, "models directory searched first (as features.model_dir)");
  sub.add_flag("--no-checksum", args->no_checksum, "skip the sha256 of found files");
  sub.footer("Search order: --model-dir / features.model_dir, $HYLIVO_MODELS_DIR, <repo>/../shared/models.");
  sub.callback([args] { run_models(*args); });
}

const bool registered = register_command({"models", "list model weights: found (path, size, sha256) or missing", 70,
                                          &setup_models});

}  // namespace
}  // namespace hylivo::cli
