#pragma once
// Helpers of the fidelity tests: reading reference tensors and comparing. A
// reference file is taken from the repository's testdata/ (what the always-run
// tests need) and otherwise from the team's ../shared/testdata (the full set,
// present in CI); HYLIVO_REQUIRE_TESTDATA skips a test whose file is in neither.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <gtest/gtest.h>

#include <hylivo/features/models.hpp>
#include <hylivo/features/safetensors.hpp>
#include <hylivo/glue/nn.hpp>

namespace hylivo::glue::testing {

inline std::string testdata(const std::string& relative) {
  const auto in_repository = std::filesystem::path(HYLIVO_SOURCE_DIR) / "testdata" / relative;
  if (std::filesystem::exists(in_repository)) return in_repository.string();
  return std::string(HYLIVO_SHARED_DIR) + "/testdata/" + relative;
}

/// The trained LighterGlue-L3 weights that ship with hylivo (models/).
inline std::string lighterglue_weights_file() {
  return (features::repository_models() / features::model_spec("lighterglue").file).string();
}

/// LighterGlue's reference inputs: the first (best) 1024 XFeat keypoints and
/// descriptors of both images, taken from xfeat/sparse.safetensors as the
/// reference's own lighterglue/inputs.safetensors was (LighterGlue.InputsAreTheTopXFeatRows checks it).
struct LighterGlueReferenceInputs {
  static constexpr Eigen::Index kRows = 1024;
  MatrixRM keypoints0, keypoints1, desc0, desc1;
  float width = 640.F, height = 480.F;
  LighterGlueReferenceInputs() {
    const auto sparse = features::SafeTensors::load(testdata("xfeat/sparse.safetensors"));
    const auto rows = [&](const std::string& name, Eigen::Index cols) {
      return MatrixRM(Eigen::Map<const MatrixRM>(sparse.f32(name).data(), kRows, cols));
    };
    keypoints0 = rows("keypoints1", 2);
    keypoints1 = rows("keypoints2", 2);
    desc0 = rows("descriptors1", 64);
    desc1 = rows("descriptors2", 64);
  }
};

/// A float tensor viewed as rows x cols (the product of the leading dimensions x the last).
inline MatrixRM matrix(const features::SafeTensors& f, const std::string& name) {
  const auto& shape = f.info(name).shape;
  const auto data = f.f32(name);
  const Eigen::Index cols = shape.empty() ? 1 : shape.back();
  return Eigen::Map<const MatrixRM>(data.data(), static_cast<Eigen::Index>(data.size()) / cols, cols);
}

inline std::vector<int> ints(const features::SafeTensors& f, const std::string& name) {
  const auto data = f.i64(name);
  return {data.begin(), data.end()};
}

inline std::vector<float> floats(const features::SafeTensors& f, const std::string& name) {
  const auto data = f.f32(name);
  return {data.begin(), data.end()};
}

inline float max_abs_diff(const CRef& a, const CRef& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) return std::numeric_limits<float>::infinity();
  return (a - b).cwiseAbs().maxCoeff();
}

inline float max_abs_diff(const std::vector<float>& a, const std::vector<float>& b) {
  if (a.size() != b.size()) return std::numeric_limits<float>::infinity();
  float worst = 0.F;
  for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, std::abs(a[i] - b[i]));
  return worst;
}

}  // namespace hylivo::glue::testing

/// Skips the test when a reference file is in neither testdata/ nor ../shared/testdata.
#define HYLIVO_REQUIRE_TESTDATA(relative)                                                                  \
  do {                                                                                                     \
    if (!std::filesystem::exists(::hylivo::glue::testing::testdata(relative))) {                           \
      GTEST_SKIP() << "reference file " << (relative) << " not found: it is in the team's "                \
                   << "../shared/testdata only (not redistributable or too large; see testdata/README.md)"; \
    }                                                                                                      \
  } while (false)
