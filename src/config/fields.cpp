#include <hylivo/config/fields.hpp>

#include <algorithm>
#include <filesystem>
#include <sstream>

namespace hylivo::config {

namespace {
std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}
}  // namespace

std::string closest_match(std::string_view key, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = std::max<std::size_t>(3, key.size() / 2) + 1;
  for (const auto& c : candidates) {
    const std::size_t d = edit_distance(key, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  return best;
}

namespace detail {
void type_error(const std::string& path, const YAML::Node& node, std::string_view expected) {
  std::string got = "a mapping";
  if (node.IsScalar()) got = "'" + node.Scalar() + "'";
  if (node.IsSequence()) got = "a list";
  fail(ErrorCode::kConfig, "config: '{}' must be {}, got {}{}", path, expected, got,
       node.Mark().line >= 0 ? fmt::format(" (line {})", node.Mark().line + 1) : std::string());
}
}  // namespace detail

void Reader::finish() const {
  if (!node_.IsMap()) return;
  std::vector<std::string> valid(seen_.begin(), seen_.end());
  for (const auto& kv : node_) {
    const std::string key = kv.first.as<std::string>();
    if (seen_.count(key) != 0U) continue;
    const std::string best = closest_match(key, valid);
    const std::string full = path_.empty() ? key : path_ + "." + key;
    fail(ErrorCode::kConfig, "config: unknown key '{}'{}{}", full,
         kv.first.Mark().line >= 0 ? fmt::format(" (line {})", kv.first.Mark().line + 1) : std::string(),
         best.empty() ? std::string("; remove it") : "; did you mean '" + best + "'?");
  }
}

YAML::Node load_file(const std::string& path) {
  if (!std::filesystem::exists(path)) {
    fail(ErrorCode::kFileNotFound, "config file '{}' does not exist; pass an existing YAML file (see config/)", path);
  }
  try {
    return YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    fail(ErrorCode::kConfig, "config file '{}' is not valid YAML: {} (line {}, column {})", path, e.msg,
         e.mark.line + 1, e.mark.column + 1);
  }
}

void apply_override(YAML::Node& root, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    fail(ErrorCode::kUsage, "--set '{}' must look like key.sub=value", assignment);
  }
  const std::string key = assignment.substr(0, eq);
  const std::string value = assignment.substr(eq + 1);
  std::vector<std::string> parts;
  std::stringstream ss(key);
  for (std::string part; std::getline(ss, part, '.');) parts.push_back(part);
  std::vector<YAML::Node> chain{root};
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    YAML::Node next = chain.back()[parts[i]];
    if (!next.IsMap()) {
      chain.back()[parts[i]] = YAML::Node(YAML::NodeType::Map);
      next = chain.back()[parts[i]];
    }
    chain.push_back(next);
  }
  YAML::Node parsed;
  try {
    parsed = YAML::Load(value);
  } catch (const YAML::Exception&) {
    parsed = YAML::Node(value);
  }
  chain.back()[parts.back()] = parsed;
}

}  // namespace hylivo::config
