#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>
#include <unistd.h>

#include <hylivo/bench/jobs.hpp>
#include <hylivo/bench/report.hpp>
#include <hylivo/bench/snakemake.hpp>
#include <hylivo/common/error.hpp>

namespace hylivo::bench {
namespace {
namespace fs = std::filesystem;

nlohmann::json read_json(const fs::path& p) { return nlohmann::json::parse(std::ifstream(p)); }

ErrorCode error_of(const Plan& plan, const fs::path& out, const std::string& id) {
  try {
    run_job(plan, out, id);
  } catch (const Error& e) {
    return e.code();
  }
  return ErrorCode::kInternal;
}

bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

class BenchJobs : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("hylivo_bench_jobs_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "bin");
    fs::copy_file(fs::path(HYLIVO_SOURCE_DIR) / "src/bench/tests/fake_hylivo.sh", dir_ / "bin/hylivo");
    fs::permissions(dir_ / "bin/hylivo", fs::perms::owner_all);
    plan_ = parse_plan(R"(
name: jobs
configurations: [lio, orb_hd, xfeat_mnn]
sequences:
  - {name: cave, scenario: cave, seeds: [1, 2], duration_s: 5}
  - {name: campus, bags: [a.bag], config: c.yaml, groundtruth: gt.csv}
sweeps:
  - {name: dark, scenario: steady, key: camera.low_light, values: [0.5]}
)");
    options_.executable = dir_ / "bin/hylivo";
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
  Plan plan_;
  RunnerOptions options_;
};

TEST_F(BenchJobs, ListsEveryJobWithFilesAndResources) {
  const nlohmann::json jobs = list_jobs(plan_, "out");
  ASSERT_EQ(jobs["sequences"].size(), 4U);  // cave_s1, cave_s2, campus, dark_0.5
  ASSERT_EQ(jobs["runs"].size(), 12U);
  EXPECT_EQ(jobs["sequences"][0]["id"], "sequence:cave_s1");
  EXPECT_EQ(jobs["sequences"][0]["output"], "out/sequences/cave_s1/sequence.json");
  EXPECT_NE(jobs["sequences"][0]["spec"].get<std::string>().find("--seed 1 --duration 5"), std::string::npos);
  EXPECT_EQ(jobs["sequences"][2]["kind"], "recorded");
  EXPECT_EQ(jobs["sequences"][2]["inputs"], nlohmann::json({"a.bag", "c.yaml", "gt.csv"}));
  EXPECT_TRUE(jobs["sequences"][0]["inputs"].empty());
  EXPECT_EQ(jobs["runs"][2]["id"], "run:cave_s1:xfeat_mnn");
  EXPECT_EQ(jobs["runs"][2]["output"], "out/runs/cave_s1/xfeat_mnn/bench.json");
  EXPECT_EQ(jobs["runs"][2]["input"], "out/sequences/cave_s1/sequence.json");
  EXPECT_EQ(jobs["runs"][2]["threads"], 2);
  EXPECT_EQ(jobs["runs"][0]["threads"], 1);
  EXPECT_GT(jobs["runs"][2]["mem_mb"].get<int>(), jobs["runs"][0]["mem_mb"].get<int>());
  EXPECT_NE(jobs["runs"][9]["spec"].get<std::string>().find("\"severity\":0.5"), std::string::npos);
  EXPECT_EQ(jobs["report"]["inputs"].size(), 12U);
  EXPECT_EQ(jobs["report"]["output"], "out/report/report.json");
}

TEST_F(BenchJobs, RunsEachJobIntoTheBuiltInRunnersFiles) {
  const fs::path out = dir_ / "out";
  EXPECT_EQ(error_of(plan_, out, "run:cave_s1:lio"), ErrorCode::kFileNotFound);  // not simulated yet
  EXPECT_EQ(error_of(plan_, out, "sequence:nowhere"), ErrorCode::kUsage);
  EXPECT_EQ(error_of(plan_, out, "run:cave_s1:sd"), ErrorCode::kUsage);  // not in the plan
  EXPECT_EQ(error_of(plan_, out, "simulate"), ErrorCode::kUsage);
  run_job(plan_, out, "sequence:cave_s1", options_);
  EXPECT_TRUE(fs::exists(out / "sequences/cave_s1/sequence.json"));
  EXPECT_TRUE(fs::exists(out / "sequences/cave_s1/sequence.bag"));
  for (const char* c : {"lio", "orb_hd"}) run_job(plan_, out, std::string("run:cave_s1:") + c, options_);
  const auto lio = read_json(out / "runs/cave_s1/lio/bench.json");
  EXPECT_EQ(lio["status"], "ok");
  EXPECT_EQ(lio["group"], "cave");
  EXPECT_EQ(lio["seed"], 1);
  const auto orb = read_json(out / "runs/cave_s1/orb_hd/bench.json");
  EXPECT_EQ(orb["status"], "failed");  // recorded, not an error of the job
  EXPECT_NE(orb["reason"].get<std::string>().find("diverged"), std::string::npos);
  EXPECT_EQ(unfinished_runs(plan_, out), std::vector<fs::path>{out / "runs/cave_s1/orb_hd"});
  run_job(plan_, out, "report", options_);
  EXPECT_TRUE(fs::exists(out / "report/report.json"));
  EXPECT_TRUE(fs::exists(out / "plan.yaml"));
  const auto runs = collect_runs({out / "runs"});
  ASSERT_EQ(runs.size(), 2U);
  EXPECT_EQ(runs[0].group, "cave");

  SnakemakeOptions sm;
  sm.plan = "plan.yaml";
  sm.out = out;
  sm.executable = options_.executable;
  auto args = snakemake_arguments(plan_, sm);
  EXPECT_TRUE(contains(args, "--forcerun"));  // a failed run is run again, as by the built-in runner
  EXPECT_TRUE(contains(args, (out / "runs/cave_s1/orb_hd/bench.json").string()));
  EXPECT_FALSE(contains(args, (out / "runs/cave_s1/lio/bench.json").string()));
  EXPECT_TRUE(contains(args, "all"));  // --cores all
  sm.profile = "workflow/profiles/slurm";
  args = snakemake_arguments(plan_, sm);
  EXPECT_FALSE(contains(args, "--cores"));  // the profile's jobs
  EXPECT_TRUE(contains(args, "workflow/profiles/slurm"));
}

TEST_F(BenchJobs, PreparesARecordedSequenceOnceForItsRuns) {
  const fs::path data = dir_ / "data";
  fs::create_directories(data);
  std::ofstream(data / "a.bag") << "bag";
  std::ofstream(data / "c.yaml") << "name: c\n";
  {
    std::ofstream gt(data / "gt.tum");
    for (int i = 0; i < 50; ++i) gt << 100 + 0.1 * i << " " << 0.1 * i << " 0 0 0 0 0 1\n";
  }
  const Plan plan = parse_plan("configurations: [lio]\nsequences:\n  - {name: campus, bags: [" +
                               (data / "a.bag").string() + "], config: " + (data / "c.yaml").string() +
                               ", groundtruth: " + (data / "gt.tum").string() + "}\n");
  const fs::path out = dir_ / "out";
  run_job(plan, out, "sequence:campus", options_);
  const auto marker = read_json(out / "sequences/campus/sequence.json");
  EXPECT_EQ(marker["config"], (data / "c.yaml").string());
  EXPECT_TRUE(fs::exists(out / "sequences/campus/groundtruth.tum"));
  run_job(plan, out, "run:campus:lio", options_);
  const auto bench = read_json(out / "runs/campus/lio/bench.json");
  EXPECT_EQ(bench["status"], "ok");
  EXPECT_EQ(bench["groundtruth"], (out / "sequences/campus/groundtruth.tum").string());
  EXPECT_NE(bench["command"].get<std::string>().find("--bag " + (data / "a.bag").string()), std::string::npos);
  fs::remove(data / "a.bag");
  EXPECT_EQ(error_of(plan, dir_ / "out2", "sequence:campus"), ErrorCode::kFileNotFound);
}

}  // namespace
}  // namespace hylivo::bench
