// The matchers behind features::Matcher: registry, lookup errors, input checks,
// thread-count independence and no allocation in the steady state.
#include <atomic>
#include <cstdlib>
#include <new>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <hylivo/common/error.hpp>
#include <hylivo/features/registry.hpp>
#include <hylivo/glue/matchers.hpp>
#include <hylivo/glue/register.hpp>

#include "reference.hpp"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

// Counts every allocation through operator new in this test binary.
void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t /*size*/) noexcept { std::free(p); }

namespace hylivo::glue {
namespace {

using testing::matrix;
using testing::testdata;

features::Features to_features(const MatrixRM& keypoints, const MatrixRM& descriptors, const float* scores) {
  features::Features f;
  for (Eigen::Index i = 0; i < keypoints.rows(); ++i) {
    f.keypoints.push_back({keypoints(i, 0), keypoints(i, 1), scores != nullptr ? scores[i] : 1.F});
  }
  f.descriptors = cv::Mat(static_cast<int>(descriptors.rows()), static_cast<int>(descriptors.cols()), CV_32F);
  Eigen::Map<MatrixRM>(f.descriptors.ptr<float>(), descriptors.rows(), descriptors.cols()) = descriptors;
  f.image_size = {640, 480};
  return f;
}

struct LighterGlueInputs {
  features::Features a, b;
  LighterGlueInputs() {
    const testing::LighterGlueReferenceInputs in;
    a = to_features(in.keypoints0, in.desc0, nullptr);
    b = to_features(in.keypoints1, in.desc1, nullptr);
  }
};

TEST(GlueMatchers, LighterGlueFromTheRegistryKeepsScoresAboveThreshold) {
  register_glue();
  const auto matcher = features::make_matcher("lighterglue", {});
  ASSERT_EQ(matcher->name(), "lighterglue");
  const LighterGlueInputs in;
  std::vector<features::Match> out;
  matcher->match(in.a, in.b, out);
  // 273 mutual pairs in the reference, 221 of them score above 0.1.
  EXPECT_EQ(out.size(), 221U);
  const auto ref = features::SafeTensors::load(testdata("lighterglue/outputs.safetensors"));
  const auto pairs = ref.i64("matches");
  std::size_t k = 0;
  for (std::size_t p = 0; p < ref.f32("scores").size(); ++p) {
    if (ref.f32("scores")[p] <= 0.1F) continue;
    ASSERT_LT(k, out.size());
    EXPECT_EQ(out[k].index_a, pairs[2 * p]);
    EXPECT_EQ(out[k].index_b, pairs[2 * p + 1]);
    EXPECT_NEAR(out[k].confidence, ref.f32("scores")[p], 1e-4F);
    ++k;
  }
}

TEST(GlueMatchers, ConfigReachesTheMatchers) {
  GlueConfig config;
  config.lighterglue.filter_threshold = 0.5;  // stricter than the default 0.1
  register_glue(config);
  const auto strict = features::make_matcher("lighterglue", {});
  register_glue();
  const LighterGlueInputs in;
  std::vector<features::Match> out;
  strict->match(in.a, in.b, out);
  ASSERT_FALSE(out.empty());
  EXPECT_LT(out.size(), 221U);
  for (const auto& m : out) EXPECT_GT(m.confidence, 0.5F);
  config.superglue.sinkhorn_iterations = 0;
  EXPECT_THROW(register_glue(config), Error);
  register_glue();
}

TEST(GlueMatchers, MissingWeightsFailWithTheModelName) {
  register_glue();
  features::FeaturesConfig config;
  config.model_dir = std::string(HYLIVO_BINARY_DIR) + "/no_models_here";
  for (const char* name : {"lightglue", "superglue"}) {
    try {
      (void)features::make_matcher(name, config);
      ADD_FAILURE() << name << " was created without weights";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::kModelMissing);
      EXPECT_NE(std::string(e.what()).find(".safetensors"), std::string::npos) << e.what();
    }
  }
}

TEST(GlueMatchers, WrongDescriptorSizeIsBadData) {
  register_glue();
  const auto matcher = features::make_matcher("lighterglue", {});
  LighterGlueInputs in;
  in.b.descriptors = cv::Mat::zeros(in.b.descriptors.rows, 256, CV_32F);
  std::vector<features::Match> out;
  try {
    matcher->match(in.a, in.b, out);
    ADD_FAILURE() << "256-d descriptors were accepted by a 64-d matcher";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kBadData);
  }
  in.b = {};
  matcher->match(in.a, in.b, out);
  EXPECT_TRUE(out.empty());
}

TEST(GlueMatchers, ResultDoesNotDependOnThreadCount) {
  const LighterGlueInputs in;
  LightGlueMatcher matcher("lighterglue", load_lightglue(testing::lighterglue_weights_file()), {});
  std::vector<features::Match> parallel, serial;
  matcher.match(in.a, in.b, parallel);
  {
    const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    matcher.match(in.a, in.b, serial);
  }
  ASSERT_EQ(parallel.size(), serial.size());
  for (std::size_t i = 0; i < serial.size(); ++i) {
    EXPECT_EQ(parallel[i].index_a, serial[i].index_a);
    EXPECT_EQ(parallel[i].index_b, serial[i].index_b);
    EXPECT_EQ(parallel[i].confidence, serial[i].confidence);  // bit-identical
  }
}

TEST(GlueMatchers, SteadyStateLighterGlueDoesNotAllocate) {
  const LighterGlueInputs in;
  LightGlueMatcher lighter("lighterglue", load_lightglue(testing::lighterglue_weights_file()), {});
  std::vector<features::Match> out;
  lighter.match(in.a, in.b, out);  // warm-up: buffers grow to their size
  const long before = g_allocations.load();
  lighter.match(in.a, in.b, out);
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_EQ(out.size(), 221U);
}

// SuperGlue and adaptive LightGlue, on the random-weight references (../shared/testdata).
TEST(GlueMatchers, SteadyStateSuperPointMatchersDoNotAllocate) {
  HYLIVO_REQUIRE_TESTDATA("superglue_random/weights.safetensors");
  HYLIVO_REQUIRE_TESTDATA("lightglue_superpoint_random/weights.safetensors");
  const LighterGlueInputs in;
  LightGlueMatcher lighter("lighterglue", load_lightglue(testing::lighterglue_weights_file()), {});
  const auto sp = features::SafeTensors::load(testdata("superglue_random/inputs.safetensors"));
  const auto scores0 = sp.f32("scores0");
  const features::Features a = to_features(matrix(sp, "keypoints0"), MatrixRM(matrix(sp, "descriptors0").transpose()),
                                           scores0.data());
  const features::Features b = to_features(matrix(sp, "keypoints1"), MatrixRM(matrix(sp, "descriptors1").transpose()),
                                           sp.f32("scores1").data());
  SuperGlueMatcher super(load_superglue(testdata("superglue_random/weights.safetensors")), {});
  LightGlueMatcher adaptive("lightglue",
                            load_lightglue(testdata("lightglue_superpoint_random/weights.safetensors")), {});
  std::vector<features::Match> out;
  lighter.match(in.a, in.b, out);  // warm-up: buffers grow to their size
  super.match(a, b, out);
  adaptive.match(a, b, out);
  const long before = g_allocations.load();
  lighter.match(in.a, in.b, out);
  super.match(a, b, out);
  adaptive.match(a, b, out);
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_FALSE(out.empty());
}

TEST(GlueMatchers, KeypointCapKeepsTheBestScoresInOrder) {
  features::Features f;
  f.image_size = {640, 480};
  const float scores[] = {0.5F, 0.9F, 0.1F, 0.9F, 0.7F, 0.2F};
  f.descriptors.create(6, 4, CV_32F);
  for (int i = 0; i < 6; ++i) {
    f.keypoints.push_back({static_cast<float>(i), 0.F, scores[i]});
    f.descriptors.row(i).setTo(static_cast<float>(i));
  }
  KeypointCap cap;
  const features::Features& kept = cap.apply(f, 3);
  ASSERT_EQ(kept.keypoints.size(), 3U);
  // 0.9 (index 1), 0.9 (index 3), 0.7 (index 4), in their original order.
  const int expected[] = {1, 3, 4};
  for (int r = 0; r < 3; ++r) {
    EXPECT_EQ(cap.original(r), expected[r]);
    EXPECT_EQ(kept.keypoints[static_cast<std::size_t>(r)].x, static_cast<float>(expected[r]));
    EXPECT_EQ(kept.descriptors.at<float>(r, 2), static_cast<float>(expected[r]));
  }
  EXPECT_EQ(&cap.apply(f, 6), &f);  // not more than the cap: the features themselves
  EXPECT_EQ(cap.original(5), 5);
}

TEST(GlueMatchers, CappedMatchingEqualsMatchingTheBestKeypoints) {
  LighterGlueInputs in;
  for (auto* f : {&in.a, &in.b}) {  // distinct scores, unrelated to the order
    for (std::size_t i = 0; i < f->keypoints.size(); ++i) f->keypoints[i].score = static_cast<float>((i * 37) % 101);
  }
  const int cap = static_cast<int>(std::min(in.a.keypoints.size(), in.b.keypoints.size())) / 2;
  ASSERT_GT(cap, 10);
  LightGlueMatcher capped("lighterglue", load_lightglue(testing::lighterglue_weights_file()), {}, cap);
  LightGlueMatcher full("lighterglue", load_lightglue(testing::lighterglue_weights_file()), {});
  KeypointCap ca, cb;
  const features::Features sub_a = ca.apply(in.a, cap);
  const features::Features sub_b = cb.apply(in.b, cap);
  std::vector<features::Match> got, want;
  capped.match(in.a, in.b, got);
  full.match(sub_a, sub_b, want);
  uncap_matches(ca, cb, want);
  ASSERT_EQ(got.size(), want.size());
  ASSERT_FALSE(got.empty());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].index_a, want[i].index_a);
    EXPECT_EQ(got[i].index_b, want[i].index_b);
    EXPECT_EQ(got[i].confidence, want[i].confidence);
  }
  const long before = g_allocations.load();
  capped.match(in.a, in.b, got);  // steady state: the cap's buffers are reused
  EXPECT_EQ(g_allocations.load() - before, 0);
}

}  // namespace
}  // namespace hylivo::glue
