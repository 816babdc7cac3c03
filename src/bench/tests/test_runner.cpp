#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <hylivo/bench/report.hpp>
#include <hylivo/bench/runner.hpp>
#include <hylivo/bench/subprocess.hpp>

namespace hylivo::bench {
namespace {
namespace fs = std::filesystem;

int count_lines(const fs::path& p) {
  std::ifstream in(p);
  int n = 0;
  for (std::string l; std::getline(in, l);) ++n;
  return n;
}

class BenchRunner : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("hylivo_bench_runner_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "bin");
    fs::copy_file(fs::path(HYLIVO_SOURCE_DIR) / "src/bench/tests/fake_hylivo.sh", dir_ / "bin/hylivo");
    fs::permissions(dir_ / "bin/hylivo", fs::perms::owner_all);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(BenchRunner, RecordsEveryOutcomeAndResumes) {
  Plan plan;
  plan.configurations = {"lio", "sd", "orb_hd", "sp_sg", "xfeat_lg", "xfeat_mnn"};
  plan.timeout_s = 1.0;
  SequenceSpec steady;
  steady.name = "steady";
  steady.scenario = "steady";
  plan.sequences.push_back(steady);
  RunnerOptions options;
  options.executable = dir_ / "bin/hylivo";
  const BenchResult first = run_plan(plan, dir_ / "out", options);
  ASSERT_EQ(first.runs.size(), 6U);
  std::map<std::string, RunOutcome> by;
  for (const auto& r : first.runs) by[r.configuration] = r;
  EXPECT_EQ(by["lio"].status, "ok");
  EXPECT_EQ(by["sd"].status, "ok");
  EXPECT_EQ(by["orb_hd"].status, "failed");
  EXPECT_NE(by["orb_hd"].reason.find("diverged"), std::string::npos);
  EXPECT_EQ(by["sp_sg"].status, "skipped");
  EXPECT_NE(by["sp_sg"].reason.find("superglue"), std::string::npos);
  EXPECT_NE(by["xfeat_lg"].reason.find("signal 11"), std::string::npos);
  EXPECT_NE(by["xfeat_mnn"].reason.find("timed out"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir_ / "out/sequences/steady/sequence.json"));
  EXPECT_TRUE(fs::exists(dir_ / "out/plan.yaml"));
  const auto bench = nlohmann::json::parse(std::ifstream(dir_ / "out/runs/steady/sp_sg/bench.json"));
  EXPECT_EQ(bench["status"], "skipped");
  EXPECT_EQ(bench["exit_code"], 9);
  EXPECT_EQ(count_lines(dir_ / "bin/invocations.txt"), 6);

  const BenchResult second = run_plan(plan, dir_ / "out", options);  // resumes: only unfinished runs again
  EXPECT_EQ(count_lines(dir_ / "bin/invocations.txt"), 10);
  EXPECT_TRUE(second.runs[0].reused);
  EXPECT_FALSE(second.runs[2].reused);

  const auto runs = collect_runs({dir_ / "out/runs"});
  ASSERT_EQ(runs.size(), 6U);
  EXPECT_EQ(runs[0].configuration, "lio");  // benchmark order, not alphabetical
  const ReportTables t = make_tables(runs);
  EXPECT_EQ(t.sequences, std::vector<std::string>{"steady"});
  ASSERT_TRUE(runs[1].ape.has_value());
  EXPECT_LT(runs[1].ape->stats.rmse, runs[0].ape->stats.rmse);
  EXPECT_NE(t.accuracy_markdown.find(fmt::format("**{}**", format_metres(runs[1].ape->stats.rmse))), std::string::npos);
  EXPECT_NE(t.accuracy_markdown.find("skipped"), std::string::npos);
  EXPECT_NE(t.accuracy_csv.find("steady,orb_hd,failed"), std::string::npos);
}

TEST_F(BenchRunner, RunSetReachesEveryConfigurationOfItsSequence) {
  Plan plan;
  plan.configurations = {"lio", "sd"};
  SequenceSpec raw;
  raw.name = "steady_raw";
  raw.scenario = "steady";
  raw.run_set = {"vio.illumination_window_px=0", "vio.patch_variance_scale=1000"};
  SequenceSpec plain = raw;
  plain.name = "steady";
  plain.run_set.clear();
  plan.sequences = {raw, plain};
  RunnerOptions options;
  options.executable = dir_ / "bin/hylivo";
  const BenchResult r = run_plan(plan, dir_ / "out", options);
  ASSERT_EQ(r.runs.size(), 4U);
  std::ifstream in(dir_ / "bin/invocations.txt");
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  EXPECT_EQ(lines, (std::vector<std::string>{"lio vio.illumination_window_px=0 vio.patch_variance_scale=1000",
                                             "sd vio.illumination_window_px=0 vio.patch_variance_scale=1000", "lio",
                                             "sd"}));
}

TEST(Subprocess, ExitCodeLogAndQuoting) {
  const fs::path log = fs::temp_directory_path() / "hylivo_subprocess_test.log";
  fs::remove(log);
  const ProcessResult r = run_process({"/bin/sh", "-c", "echo hello; echo last words >&2; exit 3"}, log);
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_EQ(last_line(log), "last words");
  EXPECT_EQ(join_command({"a", "b c"}), "a 'b c'");
  EXPECT_EQ(run_process({"/no/such/binary"}, log).exit_code, 127);
  fs::remove(log);
}

}  // namespace
}  // namespace hylivo::bench
