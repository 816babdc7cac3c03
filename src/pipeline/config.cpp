#include <hylivo/config/fields.hpp>
#include <hylivo/pipeline/config.hpp>

namespace hylivo::pipeline {

Config load_config(const std::string& path, const std::vector<std::string>& overrides) {
  YAML::Node root = config::load_file(path);
  if (root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  for (const auto& assignment : overrides) config::apply_override(root, assignment);
  try {
    return config::read_yaml<Config>(root);
  } catch (const Error& e) {
    throw Error(e.code(), fmt::format("{} (in {})", e.what(), path));
  }
}

std::string config_to_yaml(const Config& config) { return config::to_yaml(config); }

}  // namespace hylivo::pipeline
