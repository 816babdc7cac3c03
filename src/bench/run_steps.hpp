#pragma once
// The steps of the built-in runner (runner.cpp), shared with the per-job entry
// points an external workflow engine calls (jobs.cpp), so that both write the
// same files: OUT/sequences/<seq>/, OUT/runs/<seq>/<configuration>/ with
// bench.json, OUT/logs/.
#include <filesystem>
#include <string>
#include <vector>

#include <hylivo/bench/plan.hpp>
#include <hylivo/bench/runner.hpp>

namespace hylivo::bench::detail {

/// What a run of one sequence is given.
struct Prepared {
  std::vector<std::string> bags;
  std::string config;
  std::string groundtruth;  ///< TUM
  std::string error;        ///< non-empty: preparation failed
};

/// `sim --scenario … --out DIR` for a simulated sequence (the arguments after the executable).
std::vector<std::string> sim_arguments(const Sequence& seq, const std::filesystem::path& dir);

/// Simulates into `dir` unless its sequence.json says it was done; failures are in Prepared::error.
Prepared prepare_simulated(const Sequence& seq, const std::filesystem::path& dir, const std::filesystem::path& logs,
                           const std::filesystem::path& exe, const RunnerOptions& options);
/// Checks the bags and config exist and converts the ground truth to TUM in `dir`.
Prepared prepare_recorded(const Sequence& seq, const std::filesystem::path& dir);

/// summary.json and bench.json both say ok.
bool finished_ok(const std::filesystem::path& folder);

/// One `hylivo run` into `folder` (replaced), recorded with bench.json whatever its outcome.
RunOutcome run_one(const Sequence& seq, const std::string& configuration, const Prepared& prepared,
                   const std::filesystem::path& folder, const std::filesystem::path& logs,
                   const std::filesystem::path& exe, double timeout_s);

}  // namespace hylivo::bench::detail
