// SuperGlue (outdoor configuration, 1 random self/cross pair) against the
// official MagicLeap outputs: encoder, GNN, scores before/after Sinkhorn, matches.
#include <gtest/gtest.h>

#include <hylivo/glue/superglue.hpp>
#include <hylivo/glue/weights_file.hpp>

#include "reference.hpp"

namespace hylivo::glue {
namespace {

using testing::floats;
using testing::ints;
using testing::matrix;
using testing::max_abs_diff;
using testing::testdata;

// Channel-first [1, D, N] reference tensor as [N, D].
MatrixRM points_by_channels(const features::SafeTensors& f, const std::string& name) {
  return matrix(f, name).transpose();
}

TEST(SuperGlue, ReproducesReference) {
  HYLIVO_REQUIRE_TESTDATA("superglue_random/outputs.safetensors");
  const auto inputs = features::SafeTensors::load(testdata("superglue_random/inputs.safetensors"));
  const auto ref = features::SafeTensors::load(testdata("superglue_random/outputs.safetensors"));
  SuperGlue glue(SuperGlueWeights::from_tensors(load_tensor_map(testdata("superglue_random/weights.safetensors")), 4),
                 {});
  EXPECT_EQ(glue.weights().layers.size(), 2U);
  EXPECT_EQ(glue.weights().dim, 256);

  const MatrixRM k0 = matrix(inputs, "keypoints0");
  const MatrixRM k1 = matrix(inputs, "keypoints1");
  const MatrixRM d0 = points_by_channels(inputs, "descriptors0");
  const MatrixRM d1 = points_by_channels(inputs, "descriptors1");
  const auto s0 = inputs.f32("scores0");
  const auto s1 = inputs.f32("scores1");
  const auto shape = inputs.i64("image_shape0");
  const auto h = static_cast<float>(shape[2]);
  const auto w = static_cast<float>(shape[3]);
  const SuperGlueImage a{{{k0.data(), k0.rows(), 2}, {d0.data(), d0.rows(), d0.cols()}, w, h}, {s0.data(), 256}};
  const SuperGlueImage b{{{k1.data(), k1.rows(), 2}, {d1.data(), d1.rows(), d1.cols()}, w, h}, {s1.data(), 256}};
  MatchResult result;
  glue.match(a, b, result);

  EXPECT_LT(max_abs_diff(glue.encoded(0), points_by_channels(ref, "desc0_after_kenc")), 1e-4F);
  EXPECT_LT(max_abs_diff(glue.final_descriptors(0), points_by_channels(ref, "desc0_after_gnn")), 1e-4F);
  EXPECT_LT(max_abs_diff(glue.final_descriptors(1), points_by_channels(ref, "desc1_after_gnn")), 1e-4F);
  EXPECT_LT(max_abs_diff(glue.scores_before_transport(), matrix(ref, "scores_before_ot")), 1e-3F);
  EXPECT_LT(max_abs_diff(glue.transport(), matrix(ref, "scores")), 1e-3F);
  EXPECT_EQ(result.matches0, ints(ref, "matches0"));
  EXPECT_EQ(result.matches1, ints(ref, "matches1"));
  EXPECT_LT(max_abs_diff(result.scores0, floats(ref, "matching_scores0")), 1e-4F);
  EXPECT_LT(max_abs_diff(result.scores1, floats(ref, "matching_scores1")), 1e-4F);
  EXPECT_EQ(std::count_if(result.matches0.begin(), result.matches0.end(), [](int j) { return j >= 0; }), 46);
}

}  // namespace
}  // namespace hylivo::glue
