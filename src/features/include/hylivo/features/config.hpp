#pragma once
// Parameters of the feature extractors and matchers (YAML section `features:`),
// the paper's Table III values.
#include <string>

namespace hylivo::features {

struct FeaturesConfig {
  std::string model_dir;  ///< empty: $HYLIVO_MODELS_DIR, then the default search path
};

template <class V>
void fields(V& v, FeaturesConfig& c) {
  v("model_dir", c.model_dir, "directory with the model weights (empty: $HYLIVO_MODELS_DIR, then ../shared/models)");
}

}  // namespace hylivo::features
