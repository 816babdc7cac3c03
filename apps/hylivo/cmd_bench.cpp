// hylivo bench: every (sequence, configuration) of a plan as its own `hylivo run`, then the report.
#include <set>
#include <string>

#include <fmt/format.h>

#include <hylivo/bench/benchmark.hpp>

#include "command.hpp"

namespace hylivo::cli {
namespace {

struct BenchArgs {
  std::string plan = "default";
  std::string out;
  bool force = false;
};

void run_bench(const BenchArgs& a) {
  const bench::Plan plan = bench::plan_from_argument(a.plan);
  bench::RunnerOptions options;
  options.force = a.force;
  options.progress = bench::print_progress;
  const bench::BenchReport r = bench::run_and_report(plan, a.out, options);
  std::size_t ok = 0, failed = 0, skipped = 0;
  std::set<std::string> skipped_configurations;
  for (const auto& run : r.result.runs) {
    ok += run.status == "ok";
    failed += run.status == "failed";
    skipped += run.status == "skipped";
    if (run.status == "skipped" && skipped_configurations.insert(run.configuration).second) {
      fmt::print("{}\n", skipped_configuration_line(run.configuration, run.reason));
    }
  }
  fmt::print("\n{}\n{} runs: {} ok, {} failed, {} skipped (models missing)\nreport: {}\n",
             r.tables.accuracy_markdown, r.result.runs.size(), ok, failed, skipped,
             (r.report_dir / "index.html").string());
}

void setup_bench(CLI::App& sub) {
  auto args = std::make_shared<BenchArgs>();
  sub.add_option("--plan", args->plan, "plan YAML file, or 'default' (4 simulated scenarios x all configurations) "
                 "or 'demo'")->capture_default_str();
  sub.add_option("--out", args->out, "benchmark folder (runs, logs, report); re-use it to resume")->required();
  sub.add_flag("--force", args->force, "rerun finished runs too");
  sub.callback([args] { run_bench(*args); });
}

const bool registered = register_command(
    {"bench", "run a benchmark plan (sequences x configurations, resumable) and write its report", 80, &setup_bench});

}  // namespace
}  // namespace hylivo::cli
