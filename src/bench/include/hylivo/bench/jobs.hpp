#pragma once
// A plan as independent jobs, for an external workflow engine (workflow/Snakefile):
//
//   sequence:<seq>          simulate one sequence (recorded: check it, ground truth to TUM)
//                           -> OUT/sequences/<seq>/sequence.json (written last)
//   run:<seq>:<config>      one `hylivo run` of a prepared sequence, whatever its outcome recorded
//                           -> OUT/runs/<seq>/<config>/bench.json (written last)
//   report                  the report of OUT/runs -> OUT/report/report.json (and the other tables)
//
// The jobs write exactly the files the built-in runner (runner.hpp) writes, with the same code, so
// the engine's own bookkeeping (output files and their times) gives resumption and parallelism, and
// the two engines' reports agree. `hylivo bench --list-jobs` prints list_jobs(); `--job ID` runs one.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <hylivo/bench/plan.hpp>
#include <hylivo/bench/runner.hpp>

namespace hylivo::bench {

/// What one job asks of a machine (a scheduler's reservation: Snakemake's threads and mem_mb).
struct JobResources {
  int threads = 1;
  int mem_mb = 0;  ///< peak resident memory to reserve, MiB
};

/// A `hylivo run` with `configuration`: the learned front-ends and ORB extract on a thread of their own
/// beside the estimator; lio and sd use one core.
JobResources run_resources(const std::string& configuration);
/// `hylivo sim` (the ray casting runs on every core it is given) and a recorded sequence's check.
JobResources sequence_resources(const Sequence& sequence);
/// `hylivo report`.
JobResources report_resources();

/// Every job of `plan` into `out` (paths as `out` is given), as JSON:
///   {"plan", "out", "sequences": [{"id", "name", "kind", "output", "inputs", "spec", "threads", "mem_mb"}],
///    "runs": [{"id", "sequence", "configuration", "input", "output", "log", "spec", "threads", "mem_mb"}],
///    "report": {"id", "inputs", "output", "spec", "threads", "mem_mb"}}
/// `spec` is text that changes whenever what the job would write changes (a rerun trigger); `inputs` of a
/// sequence are the recorded files it reads.
nlohmann::json list_jobs(const Plan& plan, const std::filesystem::path& out);

/// Runs one job of list_jobs() by its id. A run's own failure is recorded in its bench.json (as the built-in
/// runner does) and is not an error; an unknown id, an unprepared sequence or a failed simulation throws
/// hylivo::Error naming it.
void run_job(const Plan& plan, const std::filesystem::path& out, const std::string& id,
             const RunnerOptions& options = {});

/// The run folders of `plan` with a bench.json that the built-in runner would run again (failed or skipped;
/// finished ok is kept), e.g. for Snakemake's --forcerun.
std::vector<std::filesystem::path> unfinished_runs(const Plan& plan, const std::filesystem::path& out);

}  // namespace hylivo::bench
