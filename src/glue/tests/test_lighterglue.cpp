// LighterGlue-L3 (trained weights, ONNX initializer names) against ONNX Runtime
// and the official PyTorch code: intermediates, log-assignment, matches, scores.
#include <gtest/gtest.h>

#include <hylivo/glue/lightglue.hpp>
#include <hylivo/glue/weights_file.hpp>

#include "reference.hpp"

namespace hylivo::glue {
namespace {

using testing::matrix;
using testing::max_abs_diff;
using testing::testdata;

LightGlueWeights lighterglue_weights() {
  return LightGlueWeights::from_tensors(from_lightglue_onnx(load_tensor_map(testing::lighterglue_weights_file())));
}

// The reference inputs are the first 1024 rows of the XFeat reference (the
// repository keeps only those); the full set's own inputs file says so.
TEST(LighterGlue, InputsAreTheTopXFeatRows) {
  HYLIVO_REQUIRE_TESTDATA("lighterglue/inputs.safetensors");
  const auto inputs = features::SafeTensors::load(testdata("lighterglue/inputs.safetensors"));
  const testing::LighterGlueReferenceInputs derived;
  EXPECT_EQ(matrix(inputs, "keypoints0_pixels"), derived.keypoints0);
  EXPECT_EQ(matrix(inputs, "keypoints1_pixels"), derived.keypoints1);
  EXPECT_EQ(matrix(inputs, "desc0"), derived.desc0);
  EXPECT_EQ(matrix(inputs, "desc1"), derived.desc1);
  EXPECT_EQ(inputs.i64("image_size")[0], 640);
  EXPECT_EQ(inputs.i64("image_size")[1], 480);
}

TEST(LighterGlue, OnnxNamesMapToTheOfficialModule) {
  const LightGlueWeights w = lighterglue_weights();
  EXPECT_EQ(w.layers.size(), 3U);
  EXPECT_EQ(w.input_dim, 64);
  EXPECT_EQ(w.dim, 96);
  EXPECT_EQ(w.heads, 1);
  ASSERT_TRUE(w.input_proj.has_value());
  EXPECT_FALSE(w.assignment[0].has_value());
  EXPECT_TRUE(w.assignment[2].has_value());
}

TEST(LighterGlue, ReproducesOnnxRuntime) {
  const testing::LighterGlueReferenceInputs in;
  const auto outputs = features::SafeTensors::load(testdata("lighterglue/outputs.safetensors"));
  const auto inter = features::SafeTensors::load(testdata("lighterglue/intermediates.safetensors"));
  // The ONNX graph applies no threshold and has no adaptive depth/width.
  LightGlue glue(lighterglue_weights(), {-1.F, -1.F, -1.F, -1});
  std::vector<MatrixRM> desc0, desc1;
  glue.set_layer_observer([&](const LightGlueLayerView& view) {
    desc0.emplace_back(view.desc0);
    desc1.emplace_back(view.desc1);
  });
  const MatrixRM& k0 = in.keypoints0;
  const MatrixRM& k1 = in.keypoints1;
  const MatrixRM& d0 = in.desc0;
  const MatrixRM& d1 = in.desc1;
  MatchResult result;
  glue.match({{k0.data(), k0.rows(), 2}, {d0.data(), d0.rows(), d0.cols()}, in.width, in.height},
             {{k1.data(), k1.rows(), 2}, {d1.data(), d1.rows(), d1.cols()}, in.width, in.height}, result);

  ASSERT_EQ(desc0.size(), 3U);
  EXPECT_LT(max_abs_diff(desc0[0], matrix(inter, "desc0_after_layer0")), 1e-4F);
  EXPECT_LT(max_abs_diff(desc1[0], matrix(inter, "desc1_after_layer0")), 1e-4F);
  EXPECT_LT(max_abs_diff(desc0[2], matrix(inter, "desc0_after_layer2")), 1e-3F);
  EXPECT_LT(max_abs_diff(desc1[2], matrix(inter, "desc1_after_layer2")), 1e-3F);
  // Exact log-sigmoid: compare with the PyTorch rows (ORT's Sigmoid underflows);
  // testdata/ keeps rows 0-127 of the reference's 0-255.
  const MatrixRM la_ref = matrix(inter, "log_assignment_rows0to127_torch");
  ASSERT_EQ(la_ref.rows(), 128);
  const auto la = glue.log_assignment().topLeftCorner(la_ref.rows(), 1024);
  const Eigen::ArrayXXf tolerance = 2e-3F + 1e-4F * la_ref.array().abs();
  EXPECT_TRUE(((la - la_ref).array().abs() <= tolerance).all()) << "max |diff| " << max_abs_diff(la, la_ref);

  const auto pairs = outputs.i64("matches");
  const auto scores = outputs.f32("scores");
  std::vector<int> expected0(1024, -1);
  std::vector<float> expected_scores(1024, 0.F);
  for (std::size_t p = 0; p < scores.size(); ++p) {
    expected0[static_cast<std::size_t>(pairs[2 * p])] = static_cast<int>(pairs[2 * p + 1]);
    expected_scores[static_cast<std::size_t>(pairs[2 * p])] = scores[p];
  }
  EXPECT_EQ(result.matches0, expected0);
  EXPECT_LT(max_abs_diff(result.scores0, expected_scores), 1e-4F);
  EXPECT_EQ(std::count_if(result.matches0.begin(), result.matches0.end(), [](int j) { return j >= 0; }), 273);
}

}  // namespace
}  // namespace hylivo::glue
