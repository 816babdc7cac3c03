// Full-size model shapes (random weights with the official names): depth,
// width and heads come from the weights; every code path runs at that size.
#include <gtest/gtest.h>

#include <hylivo/common/error.hpp>

#include <random>

#include <hylivo/glue/lightglue.hpp>
#include <hylivo/glue/random_weights.hpp>
#include <hylivo/glue/superglue.hpp>
#include <hylivo/glue/weights_file.hpp>

namespace hylivo::glue {
namespace {

MatrixRM random_points(Eigen::Index n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> x(0.F, 640.F), y(0.F, 480.F);
  MatrixRM k(n, 2);
  for (Eigen::Index i = 0; i < n; ++i) k.row(i) << x(rng), y(rng);
  return k;
}

MatrixRM random_unit_rows(Eigen::Index n, Eigen::Index dim, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g;
  MatrixRM d(n, dim);
  for (float& v : d.reshaped()) v = g(rng);
  d.rowwise().normalize();
  return d;
}

TEST(FullSize, SuperPointLightGlueShapesAndThresholds) {
  const LightGlueWeights w = LightGlueWeights::from_tensors(random_lightglue_tensors({}, 3));
  EXPECT_EQ(w.layers.size(), 9U);
  EXPECT_EQ(w.dim, 256);
  EXPECT_EQ(w.heads, 4);
  EXPECT_EQ(w.head_dim, 64);
  // 0.8 + 0.1 exp(-4 i / 9), the reference's confidence_thresholds buffer.
  EXPECT_NEAR(w.confidence_thresholds[0], 0.9F, 1e-6F);
  EXPECT_NEAR(w.confidence_thresholds[8], 0.8F + 0.1F * std::exp(-32.F / 9.F), 1e-6F);
}

TEST(FullSize, LightGlueStopsEarlyOnceConfident) {
  TensorMap t = random_lightglue_tensors({}, 3);
  // A token-confidence bias of +20 makes every point confident after layer 0.
  t.tensors["token_confidence.0.token.0.bias"].values[0] = 20.F;
  LightGlue glue(LightGlueWeights::from_tensors(t), {0.95F, 0.99F, 0.1F, -1});
  const MatrixRM k0 = random_points(100, 1), k1 = random_points(120, 2);
  const MatrixRM d0 = random_unit_rows(100, 256, 3), d1 = random_unit_rows(120, 256, 4);
  MatchResult r;
  glue.match({{k0.data(), 100, 2}, {d0.data(), 100, 256}, 640.F, 480.F},
             {{k1.data(), 120, 2}, {d1.data(), 120, 256}, 640.F, 480.F}, r);
  EXPECT_EQ(r.layers_run, 1);
  EXPECT_EQ(glue.log_assignment().rows(), 101);
  EXPECT_EQ(glue.log_assignment().cols(), 121);
  EXPECT_EQ(r.matches0.size(), 100U);
  EXPECT_EQ(r.matches1.size(), 120U);
}

TEST(FullSize, LegacyCheckpointNamesAreRenamed) {
  TensorMap legacy;
  for (auto& [name, tensor] : random_lightglue_tensors({64, 64, 1, 2}, 5).tensors) {
    std::string n = name;
    if (n.starts_with("transformers.")) {
      const std::size_t dot = n.find('.', 13);
      const std::string index = n.substr(13, dot - 13);
      const std::size_t block_end = n.find('.', dot + 1);
      n = n.substr(dot + 1, block_end - dot - 1) + "." + index + n.substr(block_end);
    }
    legacy.tensors.emplace(n, tensor);
  }
  ASSERT_TRUE(legacy.contains("self_attn.1.Wqkv.weight"));
  const LightGlueWeights w = LightGlueWeights::from_tensors(rename_legacy_lightglue(legacy));
  EXPECT_EQ(w.layers.size(), 2U);
  EXPECT_EQ(w.heads, 1);
}

TEST(FullSize, SuperGlueOutdoorShapesAndRun) {
  SuperGlue glue(SuperGlueWeights::from_tensors(random_superglue_tensors({}, 3), 4), {});
  EXPECT_EQ(glue.weights().layers.size(), 18U);
  EXPECT_TRUE(glue.weights().layers[17].cross);
  const MatrixRM k0 = random_points(50, 1), k1 = random_points(60, 2);
  const MatrixRM d0 = random_unit_rows(50, 256, 3), d1 = random_unit_rows(60, 256, 4);
  const Eigen::VectorXf s0 = Eigen::VectorXf::Constant(50, 0.5F), s1 = Eigen::VectorXf::Constant(60, 0.5F);
  MatchResult r;
  glue.match({{{k0.data(), 50, 2}, {d0.data(), 50, 256}, 640.F, 480.F}, {s0.data(), 50}},
             {{{k1.data(), 60, 2}, {d1.data(), 60, 256}, 640.F, 480.F}, {s1.data(), 60}}, r);
  // Sinkhorn marginals: every row of exp(P) (P = log-coupling x (M+N)) sums to 1 / (M+N) x (M+N).
  const auto p = glue.transport();
  const float norm = std::log(110.F);
  for (Eigen::Index i = 0; i < 50; ++i) EXPECT_NEAR((p.row(i).array() - norm).exp().sum(), 1.F / 110.F, 1e-4F);
  EXPECT_EQ(r.matches0.size(), 50U);
}

TEST(Robustness, EmptyImagesGiveNoMatchesAndNonFiniteInputIsBadData) {
  LightGlue light(LightGlueWeights::from_tensors(random_lightglue_tensors({64, 64, 1, 2}, 5)), {});
  SuperGlue super(SuperGlueWeights::from_tensors(random_superglue_tensors({64, 1}, 5), 4), {});
  MatrixRM k = random_points(10, 1);
  MatrixRM d = random_unit_rows(10, 64, 2);
  const Eigen::VectorXf s = Eigen::VectorXf::Constant(10, 0.5F);
  const GlueImage full{{k.data(), 10, 2}, {d.data(), 10, 64}, 640.F, 480.F};
  const GlueImage none{{k.data(), 0, 2}, {d.data(), 0, 64}, 640.F, 480.F};
  MatchResult r;
  light.match(full, none, r);
  EXPECT_EQ(r.matches0, std::vector<int>(10, -1));
  EXPECT_TRUE(r.matches1.empty());
  super.match({full, {s.data(), 10}}, {none, {s.data(), 0}}, r);
  EXPECT_EQ(r.matches0, std::vector<int>(10, -1));
  d(3, 5) = std::numeric_limits<float>::quiet_NaN();
  try {
    light.match(full, full, r);
    ADD_FAILURE() << "NaN descriptors were accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kBadData);
  }
  EXPECT_THROW(super.match({full, {s.data(), 10}}, {full, {s.data(), 10}}, r), Error);
}

}  // namespace
}  // namespace hylivo::glue
