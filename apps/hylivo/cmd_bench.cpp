// hylivo bench: every (sequence, configuration) of a plan as its own `hylivo run`, then the report.
// The built-in runner runs them one after the other; --engine snakemake hands the plan to Snakemake
// (workflow/Snakefile: -j N locally, or a cluster profile), whose jobs call `hylivo bench --job ID`.
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include <fmt/format.h>

#include <hylivo/bench/benchmark.hpp>
#include <hylivo/bench/jobs.hpp>
#include <hylivo/bench/snakemake.hpp>
#include <hylivo/bench/subprocess.hpp>
#include <hylivo/common/error.hpp>

#include "command.hpp"

namespace hylivo::cli {
namespace {

struct BenchArgs {
  std::string plan = "default";
  std::string out;
  bool force = false;
  std::string engine = "builtin";
  bool list_jobs = false;
  std::string job;
  int jobs = 0;
  std::string profile;
  bool dry_run = false;
  std::vector<std::string> snakemake_args;
};

void run_builtin(const bench::Plan& plan, const BenchArgs& a) {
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

void run_snakemake(const bench::Plan& plan, const BenchArgs& a) {
  bench::SnakemakeOptions options;
  options.plan = a.plan;
  options.out = a.out;
  options.executable = bench::self_executable();
  options.jobs = a.jobs;
  options.profile = a.profile;
  options.dry_run = a.dry_run;
  options.force = a.force;
  options.extra = a.snakemake_args;
  std::vector<std::string> argv{bench::ensure_snakemake().string()};
  const auto args = bench::snakemake_arguments(plan, options);
  argv.insert(argv.end(), args.begin(), args.end());
  fmt::print("{}\n", bench::join_command(argv));
  const int rc = bench::run_attached(argv);
  if (rc != 0) {
    fmt::print(stderr, "hylivo bench: error: snakemake exited with code {} (its messages are above); the same command "
               "resumes where it stopped\n", rc);
    exit_code() = rc;
    return;
  }
  if (a.dry_run) return;
  const std::filesystem::path report = std::filesystem::path(a.out) / "report";
  std::stringstream accuracy;
  accuracy << std::ifstream(report / "accuracy.md").rdbuf();
  fmt::print("\n{}\nreport: {}\n", accuracy.str(), (report / "index.html").string());
}

void run_bench(const BenchArgs& a) {
  const bench::Plan plan = bench::plan_from_argument(a.plan);
  if (a.engine != "snakemake" && (a.jobs != 0 || !a.profile.empty() || a.dry_run || !a.snakemake_args.empty())) {
    fail(ErrorCode::kUsage, "--jobs, --profile, --dry-run and arguments after -- are for --engine snakemake");
  }
  if (a.list_jobs) {
    fmt::print("{}\n", bench::list_jobs(plan, a.out).dump(2));
  } else if (!a.job.empty()) {
    bench::RunnerOptions options;
    options.progress = bench::print_progress;
    bench::run_job(plan, a.out, a.job, options);
  } else if (a.engine == "snakemake") {
    run_snakemake(plan, a);
  } else {
    run_builtin(plan, a);
  }
}

void setup_bench(CLI::App& sub) {
  auto args = std::make_shared<BenchArgs>();
  sub.add_option("--plan", args->plan, "plan YAML file, or 'default' (4 simulated scenarios x all configurations) "
                 "or 'demo'")->capture_default_str();
  sub.add_option("--out", args->out, "benchmark folder (runs, logs, report); re-use it to resume")->required();
  sub.add_flag("--force", args->force, "rerun finished runs too");
  sub.add_option("--engine", args->engine, "builtin (one run after the other) or snakemake (Snakemake: -j N, "
                 "--profile for a cluster; installs Debian's snakemake on first use)")
      ->check(CLI::IsMember({"builtin", "snakemake"}))->capture_default_str();
  sub.add_option("-j,--jobs", args->jobs, "snakemake: cores to use locally (default: all)");
  sub.add_option("--profile", args->profile, "snakemake: profile folder, e.g. workflow/profiles/slurm");
  sub.add_flag("--dry-run", args->dry_run, "snakemake: list the jobs it would run, with their resources");
  sub.add_option("snakemake_args", args->snakemake_args, "after --: further snakemake arguments");
  auto* list = sub.add_flag("--list-jobs", args->list_jobs, "print the plan's jobs as JSON (sequences, runs, "
                            "report: files, threads, memory) for a workflow engine, and exit");
  sub.add_option("--job", args->job, "run one job of --list-jobs (sequence:SEQ, run:SEQ:CONFIGURATION or report)")
      ->excludes(list);
  sub.callback([args] { run_bench(*args); });
}

const bool registered = register_command(
    {"bench", "run a benchmark plan (sequences x configurations, resumable) and write its report", 80, &setup_bench});

}  // namespace
}  // namespace hylivo::cli
