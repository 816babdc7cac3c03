#include <hylivo/glue/register.hpp>

#include <mutex>

#include <hylivo/features/models.hpp>
#include <hylivo/features/registry.hpp>
#include <hylivo/glue/matchers.hpp>

namespace hylivo::glue {

void register_glue() {
  static std::once_flag once;
  std::call_once(once, [] {
    features::register_matcher("lightglue", [](const features::FeaturesConfig& config) {
      return std::make_unique<LightGlueMatcher>(
          "lightglue", load_lightglue(features::require_model("superpoint_lightglue", config).string()),
          LightGlueOptions{});
    });
    features::register_matcher("lighterglue", [](const features::FeaturesConfig& config) {
      return std::make_unique<LightGlueMatcher>(
          "lighterglue", load_lightglue(features::require_model("lighterglue", config).string()), LightGlueOptions{});
    });
    features::register_matcher("superglue", [](const features::FeaturesConfig& config) {
      return std::make_unique<SuperGlueMatcher>(
          load_superglue(features::require_model("superglue_outdoor", config).string()), SuperGlueOptions{});
    });
  });
}

}  // namespace hylivo::glue
