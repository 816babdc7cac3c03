// hylivo models: list the model weights hylivo knows, found (path, size,
// sha256) or missing (file name, where it comes from, the command that gets
// it); `models fetch` downloads the official weights into the user cache,
// `models import` installs a file the user already has.
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>

#include <hylivo/common/error.hpp>
#include <hylivo/features/models.hpp>
#include <hylivo/models/install.hpp>

#include "command.hpp"

namespace hylivo::cli {
namespace {

struct ModelsArgs {
  std::string model_dir;
  bool no_checksum = false;
};

struct InstallArgs {
  std::vector<std::string> names;  ///< fetch: model keys or "all"; import: the file
  std::string name;                ///< import --name
  std::string url;
  std::string sha256;
  bool force = false;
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
    if (!s.path) fmt::print("  get it {}\n", features::model_fetch_command(spec));
  }
  fmt::print("\n{} of {} models found; configurations that need a missing one fail at start-up.\n",
             features::model_specs().size() - static_cast<std::size_t>(missing), features::model_specs().size());
}

models::InstallOptions install_options(const InstallArgs& a) {
  models::InstallOptions o;
  o.url = a.url;
  o.sha256 = a.sha256;
  o.log = [](const std::string& line) { fmt::print("{}\n", line); };
  return o;
}

void print_installed(const features::ModelSpec& spec, const models::InstallResult& r) {
  fmt::print("{}: installed {} ({}, sha256 {})\n", spec.key, r.path.string(), human_size(r.size),
             features::sha256_file(r.path));
}

void run_fetch(const InstallArgs& a) {
  std::vector<const features::ModelSpec*> specs;
  const bool all = a.names.size() == 1 && a.names.front() == "all";
  for (const features::ModelSpec& spec : features::model_specs()) {
    if (all && !spec.ships_with_hylivo()) specs.push_back(&spec);
  }
  if (!all) {
    for (const std::string& name : a.names) specs.push_back(&features::model_spec(name));
  }
  if (!a.url.empty() && specs.size() != 1) fail(ErrorCode::kUsage, "--url needs exactly one model name");
  const models::InstallOptions options = install_options(a);
  for (const features::ModelSpec* spec : specs) {
    if (spec->ships_with_hylivo() && a.url.empty()) {
      fmt::print("{}: ships with hylivo ({}), nothing to fetch\n", spec->key,
                 (features::repository_models() / spec->file).string());
      continue;
    }
    if (!a.force && a.url.empty()) {
      if (const auto found = features::find_model(spec->key, {})) {
        fmt::print("{}: already installed at {} (--force fetches it again)\n", spec->key, found->string());
        continue;
      }
    }
    print_installed(*spec, models::fetch_model(*spec, options));
  }
}

void run_import(const InstallArgs& a) {
  const std::string& file = a.names.front();
  const features::ModelSpec* spec = a.name.empty() ? models::model_for_file(file) : &features::model_spec(a.name);
  if (spec == nullptr) {
    fail(ErrorCode::kUsage, "cannot tell which model '{}' is from its name; say it with --name (one of: {})", file,
         [] {
           std::string keys;
           for (const auto& s : features::model_specs()) keys += (keys.empty() ? "" : ", ") + std::string(s.key);
           return keys;
         }());
  }
  print_installed(*spec, models::import_model(*spec, file, install_options(a)));
}

void setup_models(CLI::App& sub) {
  auto args = std::make_shared<ModelsArgs>();
  sub.add_option("--model-dir", args->model_dir, "models directory searched first (as features.model_dir)");
  sub.add_flag("--no-checksum", args->no_checksum, "skip the sha256 of found files");
  sub.footer("Search order: --model-dir / features.model_dir, $HYLIVO_MODELS_DIR, the user cache "
             "($XDG_CACHE_HOME/hylivo/models, default ~/.cache/hylivo/models), the repository's models/.");
  sub.require_subcommand(0, 1);

  auto install = std::make_shared<InstallArgs>();
  CLI::App* fetch = sub.add_subcommand("fetch", "download official weights, check, convert, install into the user cache");
  fetch->add_option("names", install->names, "model names, or 'all' (every model that does not ship with hylivo)")
      ->required();
  fetch->add_option("--url", install->url, "download from this URL instead of the official one (a mirror)");
  fetch->add_option("--sha256", install->sha256, "expected sha256 of the download (default: the published one)");
  fetch->add_flag("--force", install->force, "fetch even if the model is already installed");
  fetch->callback([install] { run_fetch(*install); });

  CLI::App* import = sub.add_subcommand("import", "install a weights file you already have into the user cache");
  import->add_option("file", install->names, "the official download (e.g. superglue_outdoor.pth) or a converted file")
      ->required()
      ->expected(1);
  import->add_option("--name", install->name, "which model it is (default: from the file name)");
  import->add_option("--sha256", install->sha256, "expected sha256 of the file (default: the published one)");
  import->callback([install] { run_import(*install); });

  sub.callback([args, &sub] {
    if (sub.get_subcommands().empty()) run_models(*args);
  });
}

const bool registered = register_command(
    {"models", "model weights: list them (found or missing); 'models fetch NAME|all', 'models import FILE'", 70,
     &setup_models});

}  // namespace
}  // namespace hylivo::cli
