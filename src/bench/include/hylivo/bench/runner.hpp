#pragma once
// Runs a plan: every (sequence, configuration) pair as a subprocess of the
// hylivo binary (`hylivo sim ...`, `hylivo run ...`) into its own run folder
//   OUT/sequences/<sequence>/            simulated bag, ground truth, config
//   OUT/runs/<sequence>/<configuration>/ run folder (docs/run_folder.md) + bench.json
//   OUT/logs/<sequence>.<configuration>.log
// Finished runs (summary.json status ok) are kept on re-invocation; failures
// are recorded with their reason; exit code 9 (models missing) means skipped.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <hylivo/bench/plan.hpp>

namespace hylivo::bench {

struct RunnerOptions {
  std::filesystem::path executable;  ///< the hylivo binary (empty: this process's executable)
  bool force = false;                ///< rerun finished runs too
  std::function<void(const std::string&)> progress;  ///< one line per event (null: silent)
};

/// A RunnerOptions::progress that prints each line on stdout at once (flushed,
/// so that a long run shows where it is): the CLI's bench and demo.
void print_progress(const std::string& line);

struct RunOutcome {
  std::string sequence;
  std::string configuration;
  std::string status;  ///< ok | failed | skipped
  std::string reason;  ///< why it failed or was skipped
  std::filesystem::path folder;
  bool reused = false;  ///< finished earlier, not rerun
  double wall_time_s = 0.0;
};

struct BenchResult {
  std::filesystem::path runs_dir;
  std::vector<RunOutcome> runs;
};

/// Throws hylivo::Error(kIo) only when OUT cannot be written; everything else
/// is recorded per run.
BenchResult run_plan(const Plan& plan, const std::filesystem::path& out, const RunnerOptions& options = {});

}  // namespace hylivo::bench
