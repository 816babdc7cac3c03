#include <gtest/gtest.h>

#include <algorithm>

#include <hylivo/common/error.hpp>
#include <hylivo/features/models.hpp>
#include <hylivo/features/pairs.hpp>
#include <hylivo/features/registry.hpp>

namespace hylivo::features {
namespace {

bool contains(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

TEST(Registry, BuiltinsAreRegistered) {
  register_builtin();
  register_builtin();  // idempotent
  EXPECT_TRUE(contains(extractor_names(), "orb"));
  EXPECT_TRUE(contains(matcher_names(), "hamming"));
  EXPECT_TRUE(contains(extractor_names(), "superpoint"));
  EXPECT_TRUE(contains(extractor_names(), "xfeat"));
  EXPECT_TRUE(contains(matcher_names(), "mnn"));
  EXPECT_EQ(make_matcher("mnn", FeaturesConfig{})->name(), "mnn");
  const auto orb = make_extractor("orb", FeaturesConfig{});
  EXPECT_EQ(orb->name(), "orb");
  const auto hamming = make_matcher("hamming", FeaturesConfig{});
  EXPECT_EQ(hamming->name(), "hamming");
}

TEST(Registry, UnknownNameListsTheKnownOnes) {
  try {
    (void)make_extractor("sift", FeaturesConfig{});
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kConfig);
    EXPECT_NE(std::string(e.what()).find("orb"), std::string::npos);
  }
  EXPECT_THROW((void)make_matcher("flann", FeaturesConfig{}), Error);
}

class EchoMatcher final : public Matcher {
 public:
  void match(const Features&, const Features&, std::vector<Match>& out) override { out.assign(1, Match{0, 0, 1.F}); }
  [[nodiscard]] std::string name() const override { return "echo"; }
};

TEST(Registry, OtherModulesCanRegister) {
  register_matcher("echo_test", [](const FeaturesConfig&) { return std::make_unique<EchoMatcher>(); });
  EXPECT_EQ(make_matcher("echo_test", FeaturesConfig{})->name(), "echo");
}

TEST(Pairs, TableNamesTheFrontends) {
  const std::vector<std::string> expected{"orb_hd", "sp_sg", "sp_lg", "xfeat_mnn", "xfeat_lg"};
  ASSERT_EQ(pair_specs().size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(pair_specs()[i].name, expected[i]);
  EXPECT_EQ(find_pair("orb_hd").extractor, "orb");
  EXPECT_EQ(find_pair("xfeat_mnn").matcher, "mnn");
  EXPECT_EQ(find_pair("sp_lg").matcher, "lightglue");
  EXPECT_THROW((void)find_pair("sift_flann"), Error);
}

// What each pair needs is what its extractor and matcher look up (src/glue/register.cpp).
TEST(Pairs, ModelsAreKnownKeys) {
  for (const PairSpec& pair : pair_specs()) {
    for (const std::string_view key : pair.models) {
      if (!key.empty()) {
        EXPECT_EQ(model_spec(key).key, key) << pair.name;
      }
    }
  }
  EXPECT_EQ(find_pair("sp_sg").models[1], "superglue_outdoor");
  EXPECT_EQ(find_pair("sp_lg").models[1], "superpoint_lightglue");
  EXPECT_TRUE(find_pair("orb_hd").models[0].empty());
}

}  // namespace
}  // namespace hylivo::features
