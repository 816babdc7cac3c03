#include <gtest/gtest.h>

#include <filesystem>

#include <hylivo/bench/plan.hpp>
#include <hylivo/common/error.hpp>

namespace hylivo::bench {
namespace {

std::string error_of(const std::string& yaml) {
  try {
    parse_plan(yaml);
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kConfig);
    return e.what();
  }
  return "";
}

TEST(Plan, ParsesSequencesAndExpandsSweeps) {
  const Plan p = parse_plan(R"(
name: t
configurations: [sd, xfeat_mnn]
timeout_s: 30
sequences:
  - {name: a, scenario: steady, seed: 3, duration_s: 5, set: [camera.noise=2]}
  - {name: b, bags: [x.bag], config: c.yaml, groundtruth: gt.csv, groundtruth_format: newer_college}
sweeps:
  - {name: dark, scenario: cave, key: camera.low_light, values: [1, 0.5, 0.25]}
)");
  EXPECT_EQ(p.configurations.size(), 2U);
  EXPECT_DOUBLE_EQ(p.timeout_s, 30.0);
  const auto seqs = expand(p);
  ASSERT_EQ(seqs.size(), 5U);
  EXPECT_EQ(seqs[0].spec.seed, 3);
  EXPECT_EQ(seqs[1].spec.groundtruth_format, "newer_college");
  EXPECT_EQ(seqs[3].spec.name, "dark_0.5");
  EXPECT_EQ(seqs[3].spec.set.back(), "camera.low_light=0.5");
  EXPECT_EQ(seqs[3].sweep, "dark");
  EXPECT_DOUBLE_EQ(*seqs[4].severity, 0.25);
  EXPECT_FALSE(seqs[0].severity.has_value());
  const Plan raw = parse_plan(
      "configurations: [sd]\nsequences: [{name: c, scenario: cave, seeds: [1, 2], run_set: [vio.illumination_window_px=0]}]");
  ASSERT_EQ(expand(raw).size(), 2U);
  EXPECT_EQ(expand(raw)[1].spec.run_set, std::vector<std::string>{"vio.illumination_window_px=0"});
  EXPECT_EQ(parse_plan(plan_to_yaml(raw)).sequences[0].run_set, raw.sequences[0].run_set);
}

TEST(Plan, SeedsExpandToOneSequenceEach) {
  const Plan p = parse_plan(R"(
configurations: [lio, sd]
sequences:
  - {name: cave, scenario: cave, seeds: [1, 2, 5], duration_s: 30}
  - {name: steady, scenario: steady, seed: 4}
)");
  const auto seqs = expand(p);
  ASSERT_EQ(seqs.size(), 4U);
  EXPECT_EQ(seqs[0].spec.name, "cave_s1");
  EXPECT_EQ(seqs[2].spec.name, "cave_s5");
  EXPECT_EQ(seqs[2].spec.seed, 5);
  EXPECT_DOUBLE_EQ(seqs[2].spec.duration_s, 30.0);
  EXPECT_EQ(seqs[1].group, "cave");
  EXPECT_TRUE(seqs[3].group.empty());
  EXPECT_EQ(seqs[3].spec.seed, 4);
  EXPECT_NE(error_of("configurations: [sd]\nsequences: [{name: a, scenario: s, seeds: [1, 1]}]").find("twice"),
            std::string::npos);
  EXPECT_NE(error_of("configurations: [sd]\nsequences: [{name: a, bags: [x], config: c, groundtruth: g, seeds: [1]}]")
                .find("'seeds' needs a simulated"), std::string::npos);
  EXPECT_NE(error_of("configurations: [sd]\nsequences: [{name: a_s1, scenario: s}, {name: a, scenario: s, seeds: [1]}]")
                .find("used twice"), std::string::npos);
}

TEST(Plan, ErrorsNameTheProblem) {
  EXPECT_NE(error_of("configurations: [xfeat_mn]\nsequences: [{name: a, scenario: s}]").find("did you mean 'xfeat_mnn'"),
            std::string::npos);
  EXPECT_NE(error_of("configurations: [sd]\nsequence: []").find("sequences"), std::string::npos);
  EXPECT_NE(error_of("configurations: [sd]\nsequences: [{name: a}]").find("either 'scenario'"), std::string::npos);
  EXPECT_NE(error_of("configurations: [sd]\nsequences: [{name: a, scenario: s}, {name: a, scenario: t}]")
                .find("used twice"), std::string::npos);
  EXPECT_NE(error_of("configurations: [sd]\nsequences: [{name: a, bags: [x]}]").find("needs 'config'"),
            std::string::npos);
  EXPECT_NE(error_of("configurations: []\nsequences: [{name: a, scenario: s}]").find("empty"), std::string::npos);
  EXPECT_NE(error_of("configurations: [sd]\nsweeps: [{name: w, scenario: s, key: k}]").find("values"),
            std::string::npos);
  EXPECT_NE(error_of("configurations: [sd]\nsequences: [{name: a, scenario: s, run_set: [vio.x]}]").find("key=value"),
            std::string::npos);
  EXPECT_THROW(load_plan("/no/such/plan.yaml"), Error);
}

TEST(Plan, DefaultPlanIsFiveScenariosTimesEveryConfiguration) {
  const Plan p = default_plan();
  ASSERT_EQ(expand(p).size(), 5U);
  EXPECT_EQ(expand(p)[3].spec.scenario, "valley");
  EXPECT_EQ(expand(p)[4].spec.scenario, "corridor");
  EXPECT_EQ(p.configurations, all_configurations());
  EXPECT_EQ(all_configurations().size(), 7U);
  const Plan round = parse_plan(plan_to_yaml(p));  // the YAML written into a bench folder reads back
  EXPECT_EQ(round.sequences.size(), 5U);
  EXPECT_EQ(round.configurations, p.configurations);
}

TEST(Plan, ShippedPlansAreValid) {
  const std::filesystem::path dir = std::filesystem::path(HYLIVO_SOURCE_DIR) / "config/bench";
  const Plan def = load_plan(dir / "default.yaml");
  const auto a = expand(def);
  const auto b = expand(default_plan());
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].spec.scenario, b[i].spec.scenario);
  EXPECT_EQ(def.configurations, default_plan().configurations);
  const Plan robust = load_plan(dir / "robustness.yaml");
  EXPECT_EQ(expand(robust).size(), 13U);
  EXPECT_EQ(expand(robust)[1].spec.set.back(), "illumination.switches=0.25");
  const Plan raw = load_plan(dir / "raw_images.yaml");
  ASSERT_EQ(expand(raw).size(), 10U);
  EXPECT_EQ(expand(raw)[9].spec.name, "corridor_raw_s5");
  EXPECT_EQ(expand(raw)[9].spec.run_set.front(), "vio.illumination_window_px=0");
  const Plan seeds = load_plan(dir / "seeds.yaml");
  ASSERT_EQ(expand(seeds).size(), 35U);
  EXPECT_EQ(expand(seeds)[0].spec.name, "steady_s1");
  EXPECT_EQ(expand(seeds)[11].spec.name, "valley_s2");
  EXPECT_EQ(expand(seeds)[15].spec.name, "corridor_s1");
  EXPECT_EQ(expand(seeds)[20].spec.name, "corridor_shake_s1");
  EXPECT_EQ(expand(seeds)[34].spec.name, "tunnel_s5");
}

}  // namespace
}  // namespace hylivo::bench
