#pragma once
// Registers the transformer matchers with the features registry :
//   "lightglue"   SuperPoint-LightGlue, model superpoint_lightglue (user-supplied)
//   "lighterglue" LighterGlue for XFeat, model lighterglue (ships in models/)
//   "superglue"   SuperGlue outdoor, model superglue_outdoor (user-supplied)
// The weights are looked up when a matcher is created (features::require_model).
// Calling it again replaces the factories (the latest config wins).
#include <hylivo/glue/config.hpp>

namespace hylivo::glue {

void register_glue(const GlueConfig& config = {});

}  // namespace hylivo::glue
