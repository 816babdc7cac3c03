// GlueConfig through the YAML field visitor: defaults, overrides, unknown keys.
#include <gtest/gtest.h>

#include <hylivo/config/fields.hpp>
#include <hylivo/glue/config.hpp>

namespace hylivo::glue {
namespace {

TEST(GlueConfig, ReadsOverridesAndRejectsUnknownKeys) {
  const auto c = config::read_yaml<GlueConfig>(YAML::Load("lightglue: {depth_confidence: -1}\nsuperglue: {match_threshold: 0.3}"));
  EXPECT_EQ(c.lightglue.depth_confidence, -1.0);
  EXPECT_EQ(c.lightglue.width_confidence, 0.99);
  EXPECT_EQ(c.lighterglue.filter_threshold, 0.1);
  EXPECT_EQ(c.superglue.match_threshold, 0.3);
  EXPECT_EQ(c.superglue.sinkhorn_iterations, 100);
  try {
    (void)config::read_yaml<GlueConfig>(YAML::Load("superglue: {match_treshold: 0.3}"));
    ADD_FAILURE() << "a misspelt key was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kConfig);
    EXPECT_NE(std::string(e.what()).find("match_threshold"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace hylivo::glue
