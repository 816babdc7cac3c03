// hylivo demo: the main job on the embedded simulated default. Simulates the
// demo sequence, runs every configuration whose models are available,
// evaluates, prints the accuracy table and writes the HTML report.
#include <string>

#include <fmt/format.h>

#include <hylivo/bench/benchmark.hpp>

#include "command.hpp"

namespace hylivo::cli {
namespace {

struct DemoArgs {
  std::string out = "runs/demo";
  double duration_s = 0.0;
  bool force = false;
};

void run_demo(const DemoArgs& a) {
  bench::Plan plan = bench::demo_plan();
  if (a.duration_s > 0) {
    for (auto& s : plan.sequences) s.duration_s = a.duration_s;
  }
  fmt::print("hylivo demo: simulating '{}' and running {} configurations into {} (resumable; --force reruns)\n",
             plan.sequences.front().name, plan.configurations.size(), a.out);
  bench::RunnerOptions options;
  options.force = a.force;
  options.progress = bench::print_progress;
  const bench::BenchReport r = bench::run_and_report(plan, a.out, options);
  fmt::print("\nAPE translation after SE(3) alignment (m):\n{}\n", r.tables.accuracy_markdown);
  for (const auto& run : r.result.runs) {
    if (run.status == "skipped") fmt::print("{}\n", skipped_configuration_line(run.configuration, run.reason));
    if (run.status == "failed") fmt::print("FAILED  {}: {}\n", run.configuration, run.reason);
  }
  fmt::print("report: {}\n", (r.report_dir / "index.html").string());
}

void setup_demo(CLI::App& sub) {
  auto args = std::make_shared<DemoArgs>();
  sub.add_option("--out", args->out, "output folder")->capture_default_str();
  sub.add_option("--duration", args->duration_s, "simulated duration in seconds (0: the demo default, 20 s)");
  sub.add_flag("--force", args->force, "rerun finished runs too");
  sub.callback([args] { run_demo(*args); });
}

const bool registered = register_command(
    {"demo", "simulate the default sequence, run every available configuration, evaluate and report", 5,
     &setup_demo});

}  // namespace
}  // namespace hylivo::cli
