#pragma once
// Name -> factory registry of extractors and matchers. Modules register their
// implementations explicitly (features::register_builtin(), glue::register_glue())
// so that nothing depends on static-initialisation order in static libraries.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <hylivo/features/config.hpp>
#include <hylivo/features/features.hpp>

namespace hylivo::features {

using ExtractorFactory = std::function<std::unique_ptr<Extractor>(const FeaturesConfig&)>;
using MatcherFactory = std::function<std::unique_ptr<Matcher>(const FeaturesConfig&)>;

void register_extractor(const std::string& name, ExtractorFactory factory);
void register_matcher(const std::string& name, MatcherFactory factory);

/// Throws hylivo::Error(kConfig) for an unknown name (listing the known ones),
/// kModelMissing when the weights are not found.
std::unique_ptr<Extractor> make_extractor(const std::string& name, const FeaturesConfig& config);
std::unique_ptr<Matcher> make_matcher(const std::string& name, const FeaturesConfig& config);

std::vector<std::string> extractor_names();
std::vector<std::string> matcher_names();

/// Registers ORB, SuperPoint, XFeat, Hamming and MNN (idempotent).
void register_builtin();

}  // namespace hylivo::features
