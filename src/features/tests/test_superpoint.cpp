#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/imgproc.hpp>

#include <hylivo/features/mnn.hpp>
#include <hylivo/features/safetensors.hpp>
#include <hylivo/features/superpoint.hpp>

#include "reference.hpp"

namespace hylivo::features {
namespace {

using testing::gray_image;
using testing::testdata;

float max_abs_diff(const float* a, std::span<const float> b) {
  float m = 0.F;
  for (std::size_t i = 0; i < b.size(); ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

/// Keypoints exact, scores and descriptors within `tol` of the reference rows.
void expect_sparse_equal(const Features& f, const SafeTensors& ref, const std::string& suffix, float tol) {
  const auto kp = ref.f32("keypoints" + suffix);
  const auto desc = ref.f32("descriptors" + suffix);
  const std::size_t n = kp.size() / 3;
  ASSERT_EQ(f.keypoints.size(), n);
  ASSERT_EQ(f.descriptors.cols, 256);
  float score_diff = 0.F;
  float desc_diff = 0.F;
  for (std::size_t k = 0; k < n; ++k) {
    ASSERT_EQ(f.keypoints[k].x, kp[3 * k]) << "row " << k;
    ASSERT_EQ(f.keypoints[k].y, kp[3 * k + 1]) << "row " << k;
    score_diff = std::max(score_diff, std::abs(f.keypoints[k].score - kp[3 * k + 2]));
    desc_diff = std::max(desc_diff, max_abs_diff(f.descriptors.ptr<float>(static_cast<int>(k)), desc.subspan(k * 256, 256)));
  }
  EXPECT_LE(score_diff, tol);
  EXPECT_LE(desc_diff, tol);
}

class SuperPointReference : public ::testing::Test {
 protected:
  static SuperPointExtractor& extractor() {
    static SuperPointExtractor instance(require_model("superpoint", FeaturesConfig{}), FeaturesConfig{});
    return instance;
  }
  void SetUp() override {
    HYLIVO_REQUIRE_TESTDATA("superpoint/dense_image1_ort.safetensors");
    HYLIVO_REQUIRE_TESTDATA("superpoint/sparse.safetensors");
    HYLIVO_REQUIRE_MODEL("superpoint");
    // The reference tensors come from the fp16-stored superpoint_v1 weights of ../shared/models.
    const auto path = *find_model("superpoint", FeaturesConfig{});
    if (sha256_file(path) != kReferenceWeights) {
      GTEST_SKIP() << "superpoint model " << path << " is not the one the reference was computed with (sha256 "
                   << kReferenceWeights << ", ../shared/models/superpoint/superpoint_v1.onnx)";
    }
  }
  static constexpr const char* kReferenceWeights = "a3fe76905c330d5d581fb460341c995611c4bd638f76af01d4636b87044bba74";
};

TEST_F(SuperPointReference, DenseOutputsMatchOnnxRuntime) {
  Features f;
  extractor().extract(gray_image(1), f);
  const SuperPointDense d = extractor().dense();
  const SafeTensors ref = SafeTensors::load(testdata("superpoint/dense_image1_ort.safetensors"));
  EXPECT_LE(max_abs_diff(d.semi, ref.f32("semi", {1, 65, 60, 80})), 1e-4F);
  EXPECT_LE(max_abs_diff(d.desc, ref.f32("desc", {1, 256, 60, 80})), 1e-5F);
  const SafeTensors sparse = SafeTensors::load(testdata("superpoint/sparse.safetensors"));
  expect_sparse_equal(f, sparse, "1", 1e-5F);
}

TEST_F(SuperPointReference, PostProcessingOfReferenceDenseReproducesTheDemo) {
  const SafeTensors ref = SafeTensors::load(testdata("superpoint/dense_image1_ort.safetensors"));
  const SuperPointDense d{ref.f32("semi").data(), ref.f32("desc").data(), 60, 80, 256};
  SuperPointScratch scratch;
  Features f;
  superpoint_postprocess(d, SuperPointConfig{}, scratch, f);
  const SafeTensors sparse = SafeTensors::load(testdata("superpoint/sparse.safetensors"));
  expect_sparse_equal(f, sparse, "1", 1e-5F);
  EXPECT_EQ(f.image_size, cv::Size(640, 480));

  SuperPointConfig top;
  top.top_k = 100;
  Features best;
  superpoint_postprocess(d, top, scratch, best);
  ASSERT_EQ(best.keypoints.size(), 100U);
  EXPECT_EQ(best.keypoints[99].x, f.keypoints[99].x);
  EXPECT_EQ(best.keypoints[99].y, f.keypoints[99].y);
}

TEST_F(SuperPointReference, SecondImageEndToEnd) {
  Features f;
  extractor().extract(gray_image(2), f);
  expect_sparse_equal(f, SafeTensors::load(testdata("superpoint/sparse.safetensors")), "2", 1e-5F);
}

TEST_F(SuperPointReference, MutualNearestNeighboursReproduceTheDemoMatches) {
  const SafeTensors sparse = SafeTensors::load(testdata("superpoint/sparse.safetensors"));
  Features a;
  Features b;
  a.descriptors = cv::Mat(1073, 256, CV_32F, const_cast<float*>(sparse.f32("descriptors1").data()));
  b.descriptors = cv::Mat(779, 256, CV_32F, const_cast<float*>(sparse.f32("descriptors2").data()));
  MnnConfig config;
  config.min_cossim = 1.0 - 0.7 * 0.7 / 2.0;  // L2 distance of unit vectors < 0.7 (nn_thresh)
  MnnMatcher matcher(config);
  std::vector<Match> matches;
  matcher.match(a, b, matches);
  const auto ref = sparse.i64("matches");
  const auto dist = sparse.f32("match_distances");
  ASSERT_EQ(matches.size(), ref.size() / 2);
  for (std::size_t m = 0; m < matches.size(); ++m) {
    EXPECT_EQ(matches[m].index_a, ref[2 * m]);
    EXPECT_EQ(matches[m].index_b, ref[2 * m + 1]);
    EXPECT_NEAR(std::sqrt(2.F - 2.F * std::min(matches[m].confidence, 1.F)), dist[m], 1e-5F);
  }
}

TEST_F(SuperPointReference, OtherImageSizesAreResizedAndScaledBack) {
  cv::Mat big;
  cv::resize(gray_image(1), big, cv::Size(1280, 960), 0, 0, cv::INTER_NEAREST);
  Features f;
  extractor().extract(big, f);
  EXPECT_EQ(f.image_size, cv::Size(1280, 960));
  // INTER_AREA 2:1 restores image 1 exactly, so the keypoints are the reference ones, doubled.
  const auto ref = SafeTensors::load(testdata("superpoint/sparse.safetensors")).f32("keypoints1");
  ASSERT_EQ(f.keypoints.size(), ref.size() / 3);
  for (std::size_t k = 0; k < f.keypoints.size(); k += 97) {
    EXPECT_FLOAT_EQ(f.keypoints[k].x, 2.F * ref[3 * k]);
    EXPECT_FLOAT_EQ(f.keypoints[k].y, 2.F * ref[3 * k + 1]);
  }
}

}  // namespace
}  // namespace hylivo::features
