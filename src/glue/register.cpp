#include <hylivo/glue/register.hpp>

#include <hylivo/common/error.hpp>
#include <hylivo/features/models.hpp>
#include <hylivo/features/registry.hpp>
#include <hylivo/glue/matchers.hpp>

namespace hylivo::glue {

namespace {

LightGlueOptions options_of(const LightGlueConfig& c) {
  return {static_cast<float>(c.depth_confidence), static_cast<float>(c.width_confidence),
          static_cast<float>(c.filter_threshold), -1};
}

}  // namespace

void register_glue(const GlueConfig& glue) {
  const int sg_cap = glue.superglue.max_keypoints;
  const int lg_cap = glue.lightglue.max_keypoints;
  const int lighter_cap = glue.lighterglue.max_keypoints;
  const SuperGlueOptions sg{glue.superglue.sinkhorn_iterations, static_cast<float>(glue.superglue.match_threshold), 4};
  if (sg.sinkhorn_iterations < 1) {
    fail(ErrorCode::kConfig, "glue.superglue.sinkhorn_iterations is {}; it must be at least 1", sg.sinkhorn_iterations);
  }
  features::register_matcher("lightglue", [options = options_of(glue.lightglue), lg_cap](const features::FeaturesConfig& c) {
    return std::make_unique<LightGlueMatcher>(
        "lightglue", load_lightglue(features::require_model("superpoint_lightglue", c).string()), options, lg_cap);
  });
  features::register_matcher("lighterglue",
                             [options = options_of(glue.lighterglue), lighter_cap](const features::FeaturesConfig& c) {
    return std::make_unique<LightGlueMatcher>(
        "lighterglue", load_lightglue(features::require_model("lighterglue", c).string()), options, lighter_cap);
  });
  features::register_matcher("superglue", [sg, sg_cap](const features::FeaturesConfig& c) {
    return std::make_unique<SuperGlueMatcher>(load_superglue(features::require_model("superglue_outdoor", c).string()),
                                              sg, sg_cap);
  });
}

}  // namespace hylivo::glue
