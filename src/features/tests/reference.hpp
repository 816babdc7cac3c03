#pragma once
// Paths of the shared reference data and models for the fidelity tests.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <hylivo/features/config.hpp>
#include <hylivo/features/models.hpp>

namespace hylivo::features::testing {

inline std::filesystem::path testdata(const std::string& relative) {
  return std::filesystem::path(HYLIVO_SHARED_DIR) / "testdata" / relative;
}

inline cv::Mat gray_image(int index) {
  return cv::imread(testdata("superpoint/image" + std::to_string(index) + ".png").string(), cv::IMREAD_UNCHANGED);
}

}  // namespace hylivo::features::testing

/// Skips the test when the reference folder or the model is absent.
#define HYLIVO_REQUIRE_REFERENCE(folder, model)                                                       \
  do {                                                                                                \
    if (!std::filesystem::exists(::hylivo::features::testing::testdata(folder))) {                    \
      GTEST_SKIP() << "reference data " << ::hylivo::features::testing::testdata(folder)              \
                   << " not found (see ../shared/testdata/README.md)";                               \
    }                                                                                                 \
    if (std::string(model).size() > 0 &&                                                              \
        !::hylivo::features::find_model(model, ::hylivo::features::FeaturesConfig{})) {              \
      GTEST_SKIP() << "model '" << (model) << "' not found (see ../shared/models/README.md)";         \
    }                                                                                                 \
  } while (false)
