#pragma once
// Reference data and models of the fidelity tests. A reference file is taken
// from the repository's testdata/ (what the always-run tests need) and
// otherwise from the team's ../shared/testdata (the full set, present in CI);
// a test whose data or model is absent skips with one line saying where it
// comes from.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <hylivo/features/config.hpp>
#include <hylivo/features/models.hpp>

namespace hylivo::features::testing {

inline std::filesystem::path testdata(const std::string& relative) {
  const auto in_repository = std::filesystem::path(HYLIVO_SOURCE_DIR) / "testdata" / relative;
  if (std::filesystem::exists(in_repository)) return in_repository;
  return std::filesystem::path(HYLIVO_SHARED_DIR) / "testdata" / relative;
}

inline cv::Mat gray_image(int index) {
  return cv::imread(testdata("images/image" + std::to_string(index) + ".png").string(), cv::IMREAD_UNCHANGED);
}

}  // namespace hylivo::features::testing

/// Skips the test when a reference file is absent (neither in testdata/ nor in ../shared/testdata).
#define HYLIVO_REQUIRE_TESTDATA(relative)                                                                  \
  do {                                                                                                     \
    if (!std::filesystem::exists(::hylivo::features::testing::testdata(relative))) {                       \
      GTEST_SKIP() << "reference file " << (relative) << " not found: it is in the team's "                \
                   << "../shared/testdata only (not redistributable or too large; see testdata/README.md)"; \
    }                                                                                                      \
  } while (false)

/// Skips the test when a model is not installed.
#define HYLIVO_REQUIRE_MODEL(key)                                                                       \
  do {                                                                                                  \
    if (!::hylivo::features::find_model(key, ::hylivo::features::FeaturesConfig{})) {                   \
      const auto& spec_ = ::hylivo::features::model_spec(key);                                          \
      GTEST_SKIP() << "model '" << (key) << "' (" << spec_.file << ") not installed; get it with: "     \
                   << ::hylivo::features::model_fetch_command(spec_);                                   \
    }                                                                                                   \
  } while (false)
