// LightGlue (SuperPoint configuration, 2 random layers) against the official
// cvg/LightGlue outputs: full, adaptive (pruning) and early-stop passes.
#include <gtest/gtest.h>

#include <hylivo/glue/lightglue.hpp>
#include <hylivo/glue/weights_file.hpp>

#include "reference.hpp"

namespace hylivo::glue {
namespace {

using testing::floats;
using testing::ints;
using testing::matrix;
using testing::max_abs_diff;
using testing::testdata;

struct Captured {
  std::vector<MatrixRM> desc0, desc1;
  std::vector<float> token0, token1;
};

class LightGlueRandom : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!std::filesystem::exists(testdata("lightglue_superpoint_random/weights.safetensors"))) return;
    weights_ = new LightGlueWeights(
        LightGlueWeights::from_tensors(load_tensor_map(testdata("lightglue_superpoint_random/weights.safetensors"))));
    inputs_ = new features::SafeTensors(
        features::SafeTensors::load(testdata("lightglue_superpoint_random/inputs.safetensors")));
  }
  void SetUp() override { HYLIVO_REQUIRE_TESTDATA("lightglue_superpoint_random/weights.safetensors"); }
  static void TearDownTestSuite() {
    delete weights_;
    delete inputs_;
  }

  // Runs the matcher and compares everything the reference file holds.
  static void check_run(const std::string& file, LightGlueOptions options, bool adaptive) {
    const auto ref = features::SafeTensors::load(testdata("lightglue_superpoint_random/" + file));
    LightGlue glue(*weights_, options);
    Captured captured;
    glue.set_layer_observer([&](const LightGlueLayerView& view) {
      captured.desc0.emplace_back(view.desc0);
      captured.desc1.emplace_back(view.desc1);
      if (view.layer == 0 && view.token0 != nullptr) {
        captured.token0.assign(view.token0, view.token0 + view.desc0.rows());
        captured.token1.assign(view.token1, view.token1 + view.desc1.rows());
      }
    });
    const MatrixRM k0 = matrix(*inputs_, "keypoints0");
    const MatrixRM k1 = matrix(*inputs_, "keypoints1");
    const MatrixRM d0 = matrix(*inputs_, "descriptors0");
    const MatrixRM d1 = matrix(*inputs_, "descriptors1");
    const GlueImage a{{k0.data(), k0.rows(), 2}, {d0.data(), d0.rows(), d0.cols()}, 640.F, 480.F};
    const GlueImage b{{k1.data(), k1.rows(), 2}, {d1.data(), d1.rows(), d1.cols()}, 640.F, 480.F};
    MatchResult result;
    glue.match(a, b, result);

    EXPECT_EQ(result.layers_run, ref.i64("stop")[0]);
    EXPECT_EQ(result.matches0, ints(ref, "matches0"));
    EXPECT_EQ(result.matches1, ints(ref, "matches1"));
    EXPECT_EQ(result.prune0, ints(ref, "prune0"));
    EXPECT_EQ(result.prune1, ints(ref, "prune1"));
    EXPECT_LT(max_abs_diff(result.scores0, floats(ref, "matching_scores0")), 1e-4F);
    EXPECT_LT(max_abs_diff(result.scores1, floats(ref, "matching_scores1")), 1e-4F);
    EXPECT_LT(max_abs_diff(glue.log_assignment(), matrix(ref, "log_assignment")), 5e-3F);
    ASSERT_GE(captured.desc0.size(), 1U);
    EXPECT_LT(max_abs_diff(captured.desc0[0], matrix(ref, "desc0_layer0")), 1e-4F);
    EXPECT_LT(max_abs_diff(captured.desc1[0], matrix(ref, "desc1_layer0")), 1e-4F);
    if (ref.contains("desc0_layer1")) {
      ASSERT_EQ(captured.desc0.size(), 2U);
      EXPECT_LT(max_abs_diff(captured.desc0[1], matrix(ref, "desc0_layer1")), 1e-4F);
      EXPECT_LT(max_abs_diff(captured.desc1[1], matrix(ref, "desc1_layer1")), 1e-4F);
    }
    if (adaptive) {
      EXPECT_EQ(result.kept0, ints(ref, "kept0_final"));
      EXPECT_EQ(result.kept1, ints(ref, "kept1_final"));
      EXPECT_LT(max_abs_diff(captured.token0, floats(ref, "token_confidence0_layer0")), 1e-5F);
      EXPECT_LT(max_abs_diff(captured.token1, floats(ref, "token_confidence1_layer0")), 1e-5F);
    }
  }

  static LightGlueWeights* weights_;
  static features::SafeTensors* inputs_;
};

LightGlueWeights* LightGlueRandom::weights_ = nullptr;
features::SafeTensors* LightGlueRandom::inputs_ = nullptr;

TEST_F(LightGlueRandom, ShapesComeFromTheWeights) {
  EXPECT_EQ(weights_->layers.size(), 2U);
  EXPECT_EQ(weights_->dim, 256);
  EXPECT_EQ(weights_->heads, 4);
  EXPECT_EQ(weights_->input_dim, 256);
  EXPECT_FALSE(weights_->input_proj.has_value());
  EXPECT_NEAR(weights_->confidence_thresholds[1], 0.81353F, 1e-5F);
}

TEST_F(LightGlueRandom, FullPassMatchesReference) { check_run("outputs_full.safetensors", {-1.F, -1.F, 0.1F, -1}, false); }

TEST_F(LightGlueRandom, AdaptivePassPrunesAsReference) {
  check_run("outputs_adaptive.safetensors", {0.95F, 0.99F, 0.1F, -1}, true);
}

TEST_F(LightGlueRandom, EarlyStopUsesTheFirstHead) {
  check_run("outputs_earlystop.safetensors", {0.5F, 0.99F, 0.1F, -1}, true);
}

}  // namespace
}  // namespace hylivo::glue
