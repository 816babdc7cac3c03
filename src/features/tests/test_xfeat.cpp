#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>
#include <utility>
#include <vector>

#include <array>
#include <fstream>

#include <opencv2/imgproc.hpp>
#include <tbb/global_control.h>

#include <hylivo/common/error.hpp>
#include <hylivo/features/mnn.hpp>
#include <hylivo/features/safetensors.hpp>
#include <hylivo/features/xfeat.hpp>

#include "reference.hpp"

namespace hylivo::features {
namespace {

using testing::gray_image;
using testing::testdata;

using Pixel = std::pair<int, int>;

float max_abs_diff(const float* a, std::span<const float> b) {
  float m = 0.F;
  for (std::size_t i = 0; i < b.size(); ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

XFeatConfig reference_config() {
  XFeatConfig c;
  c.threshold = 0.05;  // detectAndCompute's default, as used for the vectors
  c.top_k = 4096;
  return c;
}

struct Comparison {
  std::size_t missing = 0;    ///< reference keypoints we do not have
  std::size_t reordered = 0;  ///< ranks whose keypoint differs
  float score = 0.F;
  float descriptor = 0.F;
};

/// Compares keypoints as a set keyed by (x, y); scores and descriptors by coordinate.
Comparison compare(const Features& f, const SafeTensors& ref, const std::string& s) {
  const auto kp = ref.f32("keypoints" + s);
  const auto scores = ref.f32("scores" + s);
  const auto desc = ref.f32("descriptors" + s);
  std::map<Pixel, std::size_t> ours;
  for (std::size_t k = 0; k < f.keypoints.size(); ++k) {
    ours[{static_cast<int>(f.keypoints[k].x), static_cast<int>(f.keypoints[k].y)}] = k;
  }
  Comparison c;
  for (std::size_t r = 0; r < scores.size(); ++r) {
    const Pixel p{static_cast<int>(kp[2 * r]), static_cast<int>(kp[2 * r + 1])};
    const auto it = ours.find(p);
    if (it == ours.end()) {
      ++c.missing;
      continue;
    }
    if (it->second != r) ++c.reordered;
    c.score = std::max(c.score, std::abs(f.keypoints[it->second].score - scores[r]));
    c.descriptor = std::max(
        c.descriptor, max_abs_diff(f.descriptors.ptr<float>(static_cast<int>(it->second)), desc.subspan(r * 64, 64)));
  }
  return c;
}

class XFeatReference : public ::testing::Test {
 protected:
  static XFeatExtractor& extractor() {
    FeaturesConfig config;
    config.xfeat = reference_config();
    static XFeatExtractor instance(require_model("xfeat", config), config);
    return instance;
  }
  void SetUp() override { HYLIVO_REQUIRE_MODEL("xfeat"); }
};

TEST_F(XFeatReference, DenseOutputsMatchOnnxRuntime) {
  // Tolerances: a few times the OpenCV-vs-ORT differences stated in the README.
  const float tol[2][3] = {{2e-4F, 2e-4F, 1e-5F}, {4e-3F, 4e-3F, 4e-4F}};
  for (int image = 1; image <= 2; ++image) {
    Features f;
    extractor().extract(gray_image(image), f);
    const XFeatDense d = extractor().dense();
    const SafeTensors ref =
        SafeTensors::load(testdata("xfeat/dense_image" + std::to_string(image) + "_ort.safetensors"));
    const float* t = tol[image - 1];
    EXPECT_LE(max_abs_diff(d.feats, ref.f32("feats", {1, 64, 60, 80})), t[0]) << "image " << image;
    EXPECT_LE(max_abs_diff(d.keypoints, ref.f32("keypoints", {1, 65, 60, 80})), t[1]) << "image " << image;
    EXPECT_LE(max_abs_diff(d.heatmap, ref.f32("heatmap", {1, 1, 60, 80})), t[2]) << "image " << image;
  }
}

TEST_F(XFeatReference, PostProcessingOfReferenceDenseReproducesDetectAndCompute) {
  const SafeTensors sparse = SafeTensors::load(testdata("xfeat/sparse.safetensors"));
  for (int image = 1; image <= 2; ++image) {
    const SafeTensors ref =
        SafeTensors::load(testdata("xfeat/dense_image" + std::to_string(image) + "_ort.safetensors"));
    const XFeatDense d{ref.f32("feats").data(), ref.f32("keypoints").data(), ref.f32("heatmap").data(), 60, 80, 64};
    XFeatScratch scratch;
    Features f;
    xfeat_postprocess(d, reference_config(), scratch, f);
    ASSERT_EQ(f.keypoints.size(), 4096U);
    const Comparison c = compare(f, sparse, std::to_string(image));
    EXPECT_EQ(c.missing, 0U) << "image " << image;
    EXPECT_EQ(c.reordered, 0U) << "image " << image;
    EXPECT_LE(c.score, 1e-5F) << "image " << image;
    EXPECT_LE(c.descriptor, 1e-5F) << "image " << image;
  }
}

TEST_F(XFeatReference, EndToEndKeypointsAndDescriptors) {
  const SafeTensors sparse = SafeTensors::load(testdata("xfeat/sparse.safetensors"));
  for (int image = 1; image <= 2; ++image) {
    Features f;
    extractor().extract(gray_image(image), f);
    const Comparison c = compare(f, sparse, std::to_string(image));
    EXPECT_EQ(c.missing, 0U) << "image " << image;
    EXPECT_LE(c.score, 1e-4F) << "image " << image;
    EXPECT_LE(c.descriptor, 1e-4F) << "image " << image;
  }
}

std::set<std::pair<Pixel, Pixel>> coordinate_pairs(std::span<const std::int64_t> idx, std::span<const float> k1,
                                                   std::span<const float> k2) {
  std::set<std::pair<Pixel, Pixel>> out;
  for (std::size_t m = 0; m < idx.size() / 2; ++m) {
    const auto i = static_cast<std::size_t>(idx[2 * m]);
    const auto j = static_cast<std::size_t>(idx[2 * m + 1]);
    out.insert({{static_cast<int>(k1[2 * i]), static_cast<int>(k1[2 * i + 1])},
                {static_cast<int>(k2[2 * j]), static_cast<int>(k2[2 * j + 1])}});
  }
  return out;
}

TEST_F(XFeatReference, MatchesFromReferenceDescriptors) {
  const SafeTensors sparse = SafeTensors::load(testdata("xfeat/sparse.safetensors"));
  Features a;
  Features b;
  a.descriptors = cv::Mat(4096, 64, CV_32F, const_cast<float*>(sparse.f32("descriptors1").data()));
  b.descriptors = cv::Mat(4096, 64, CV_32F, const_cast<float*>(sparse.f32("descriptors2").data()));
  for (const auto& [name, min_cossim] : {std::pair{"matches_mnn", -1.0}, std::pair{"matches_mnn_cossim082", 0.82}}) {
    MnnConfig config;
    config.min_cossim = min_cossim;
    MnnMatcher matcher(config, 2);
    std::vector<Match> matches;
    matcher.match(a, b, matches);
    const auto ref = sparse.i64(name);
    std::set<std::pair<int, int>> expected;
    for (std::size_t m = 0; m < ref.size() / 2; ++m) {
      expected.insert({static_cast<int>(ref[2 * m]), static_cast<int>(ref[2 * m + 1])});
    }
    std::size_t common = 0;
    for (const Match& m : matches) common += expected.count({m.index_a, m.index_b});
    // Top-1/top-2 gaps go down to 4e-7: a float summation order other than PyTorch's may flip one.
    EXPECT_GE(common + 1, expected.size()) << name;
    EXPECT_LE(matches.size(), expected.size() + 1) << name;
  }
}

TEST_F(XFeatReference, EndToEndMatchesAsCoordinatePairs) {
  const SafeTensors sparse = SafeTensors::load(testdata("xfeat/sparse.safetensors"));
  Features f1;
  Features f2;
  extractor().extract(gray_image(1), f1);
  extractor().extract(gray_image(2), f2);
  MnnMatcher matcher(MnnConfig{}, 2);
  std::vector<Match> matches;
  matcher.match(f1, f2, matches);
  const auto expected = coordinate_pairs(sparse.i64("matches_mnn"), sparse.f32("keypoints1"), sparse.f32("keypoints2"));
  std::size_t common = 0;
  for (const Match& m : matches) {
    const Keypoint& p = f1.keypoints[static_cast<std::size_t>(m.index_a)];
    const Keypoint& q = f2.keypoints[static_cast<std::size_t>(m.index_b)];
    common += expected.count({{static_cast<int>(p.x), static_cast<int>(p.y)}, {static_cast<int>(q.x), static_cast<int>(q.y)}});
  }
  // The network runs in another runtime (image 2 dense differences up to 1e-3): a handful may differ.
  EXPECT_GE(common + 3, expected.size());
  EXPECT_LE(matches.size(), expected.size() + 3);
}

TEST_F(XFeatReference, ColourAndOtherSizes) {
  cv::Mat bgr;
  cv::cvtColor(gray_image(1), bgr, cv::COLOR_GRAY2BGR);
  Features gray_f;
  Features bgr_f;
  extractor().extract(gray_image(1), gray_f);
  extractor().extract(bgr, bgr_f);
  ASSERT_EQ(gray_f.keypoints.size(), bgr_f.keypoints.size());
  EXPECT_EQ(cv::norm(gray_f.descriptors, bgr_f.descriptors, cv::NORM_INF), 0.0);
  cv::Mat big;
  cv::resize(gray_image(1), big, cv::Size(1280, 960), 0, 0, cv::INTER_NEAREST);
  Features big_f;
  extractor().extract(big, big_f);
  EXPECT_EQ(big_f.image_size, cv::Size(1280, 960));
  ASSERT_EQ(big_f.keypoints.size(), gray_f.keypoints.size());
  EXPECT_FLOAT_EQ(big_f.keypoints[0].x, 2.F * gray_f.keypoints[0].x);
}

/// The dense outputs of one backend on both test images, copied out.
struct Dense {
  std::vector<float> feats, keypoints, heatmap;
};
std::array<Dense, 2> dense_outputs(const std::string& backend, std::size_t threads) {
  const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
  FeaturesConfig config;
  config.xfeat = reference_config();
  config.xfeat.backend = backend;
  config.threads = static_cast<int>(threads);
  XFeatExtractor extractor(require_model("xfeat", config), config);
  std::array<Dense, 2> out;
  for (int image = 1; image <= 2; ++image) {
    Features f;
    extractor.extract(gray_image(image), f);
    const XFeatDense d = extractor.dense();
    const std::size_t cells = static_cast<std::size_t>(d.hc) * static_cast<std::size_t>(d.wc);
    Dense& o = out[static_cast<std::size_t>(image - 1)];
    o.feats.assign(d.feats, d.feats + 64 * cells);
    o.keypoints.assign(d.keypoints, d.keypoints + 65 * cells);
    o.heatmap.assign(d.heatmap, d.heatmap + cells);
  }
  return out;
}

TEST_F(XFeatReference, NativeBackendAgreesWithOpenCvDnn) {
  const auto native = dense_outputs("native", 2);
  const auto opencv = dense_outputs("opencv", 2);
  for (std::size_t i = 0; i < 2; ++i) {
    // Both are within 2e-4 (image 1) / 4e-3 (image 2) of ONNX Runtime; to each other closer still.
    EXPECT_LE(max_abs_diff(native[i].feats.data(), opencv[i].feats), 4e-4F) << "image " << i + 1;
    EXPECT_LE(max_abs_diff(native[i].keypoints.data(), opencv[i].keypoints), 4e-4F) << "image " << i + 1;
    EXPECT_LE(max_abs_diff(native[i].heatmap.data(), opencv[i].heatmap), 4e-5F) << "image " << i + 1;
    EXPECT_GT(max_abs_diff(native[i].feats.data(), std::vector<float>(native[i].feats.size(), 0.F)), 0.1F);
  }
}

TEST_F(XFeatReference, NativeBackendIsIndependentOfTheThreadCount) {
  const auto one = dense_outputs("native", 1);
  const auto two = dense_outputs("native", 2);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(one[i].feats, two[i].feats) << "image " << i + 1;
    EXPECT_EQ(one[i].keypoints, two[i].keypoints) << "image " << i + 1;
    EXPECT_EQ(one[i].heatmap, two[i].heatmap) << "image " << i + 1;
  }
}

TEST(XFeatBackend, UnknownBackendAndCorruptModelAreOneClearError) {
  FeaturesConfig config;
  config.xfeat.backend = "cuda";
  try {
    XFeatExtractor extractor("/nonexistent.onnx", config);
    ADD_FAILURE() << "an unknown backend was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kConfig);
    EXPECT_NE(std::string(e.what()).find("features.xfeat.backend"), std::string::npos) << e.what();
  }
  const auto corrupt = std::filesystem::temp_directory_path() / "hylivo_corrupt_xfeat.onnx";
  std::ofstream(corrupt) << "not an onnx file";
  config.xfeat.backend = "native";
  try {
    XFeatExtractor extractor(corrupt, config);
    ADD_FAILURE() << "a corrupt model file was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kModelMissing);
    EXPECT_NE(std::string(e.what()).find(corrupt.string()), std::string::npos) << e.what();
  }
  std::filesystem::remove(corrupt);
}

}  // namespace
}  // namespace hylivo::features
