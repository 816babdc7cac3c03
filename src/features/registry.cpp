#include <hylivo/features/registry.hpp>

#include <map>
#include <mutex>

#include <hylivo/common/error.hpp>
#include <hylivo/features/mnn.hpp>
#include <hylivo/features/models.hpp>
#include <hylivo/features/orb.hpp>
#include <hylivo/features/superpoint.hpp>
#include <hylivo/features/xfeat.hpp>

namespace hylivo::features {

namespace {

struct Registry {
  std::mutex mutex;
  std::map<std::string, ExtractorFactory> extractors;
  std::map<std::string, MatcherFactory> matchers;
};

Registry& registry() {
  static Registry instance;
  return instance;
}

template <class Map>
std::string known_names(const Map& map) {
  std::string out;
  for (const auto& [name, factory] : map) {
    if (!out.empty()) out += ", ";
    out += name;
  }
  return out;
}

template <class Map>
std::vector<std::string> names_of(const Map& map) {
  std::vector<std::string> out;
  for (const auto& [name, factory] : map) out.push_back(name);
  return out;
}

}  // namespace

void register_extractor(const std::string& name, ExtractorFactory factory) {
  Registry& r = registry();
  const std::lock_guard lock(r.mutex);
  r.extractors[name] = std::move(factory);
}

void register_matcher(const std::string& name, MatcherFactory factory) {
  Registry& r = registry();
  const std::lock_guard lock(r.mutex);
  r.matchers[name] = std::move(factory);
}

std::unique_ptr<Extractor> make_extractor(const std::string& name, const FeaturesConfig& config) {
  register_builtin();
  ExtractorFactory factory;
  {
    Registry& r = registry();
    const std::lock_guard lock(r.mutex);
    const auto it = r.extractors.find(name);
    if (it == r.extractors.end()) {
      fail(ErrorCode::kConfig, "unknown feature extractor '{}'; known extractors: {}", name,
           known_names(r.extractors));
    }
    factory = it->second;
  }
  return factory(config);
}

std::unique_ptr<Matcher> make_matcher(const std::string& name, const FeaturesConfig& config) {
  register_builtin();
  MatcherFactory factory;
  {
    Registry& r = registry();
    const std::lock_guard lock(r.mutex);
    const auto it = r.matchers.find(name);
    if (it == r.matchers.end()) {
      fail(ErrorCode::kConfig,
           "unknown feature matcher '{}'; known matchers: {} (superglue/lightglue/lighterglue come "
           "from the glue module: call glue::register_glue() first)",
           name, known_names(r.matchers));
    }
    factory = it->second;
  }
  return factory(config);
}

std::vector<std::string> extractor_names() {
  register_builtin();
  Registry& r = registry();
  const std::lock_guard lock(r.mutex);
  return names_of(r.extractors);
}

std::vector<std::string> matcher_names() {
  register_builtin();
  Registry& r = registry();
  const std::lock_guard lock(r.mutex);
  return names_of(r.matchers);
}

void register_builtin() {
  static std::once_flag once;
  std::call_once(once, [] {
    register_extractor("orb", [](const FeaturesConfig& c) { return std::make_unique<OrbExtractor>(c.orb); });
    register_extractor("superpoint", [](const FeaturesConfig& c) {
      return std::make_unique<SuperPointExtractor>(require_model("superpoint", c), c);
    });
    register_extractor("xfeat", [](const FeaturesConfig& c) {
      return std::make_unique<XFeatExtractor>(require_model("xfeat", c), c);
    });
    register_matcher("hamming",
                     [](const FeaturesConfig& c) { return std::make_unique<HammingMatcher>(c.hamming); });
    register_matcher("mnn", [](const FeaturesConfig& c) { return std::make_unique<MnnMatcher>(c.mnn, c.threads); });
  });
}

}  // namespace hylivo::features
