#pragma once
// `hylivo bench --engine snakemake`: the plan run by Snakemake (workflow/Snakefile), locally with
// -j N or on a cluster through a profile (workflow/profiles/slurm). Snakemake is Debian's package
// (deps/optional/snakemake.txt), installed on first use.
#include <filesystem>
#include <string>
#include <vector>

#include <hylivo/bench/plan.hpp>

namespace hylivo::bench {

struct SnakemakeOptions {
  std::string plan;                  ///< as given to --plan: a plan file, default or demo
  std::filesystem::path out;         ///< the benchmark folder
  std::filesystem::path executable;  ///< the hylivo binary the jobs run
  std::filesystem::path snakefile;   ///< empty: workflow/Snakefile of the source tree
  int jobs = 0;                      ///< local cores (0: all; with a profile, the profile's jobs)
  std::string profile;               ///< Snakemake profile folder (e.g. workflow/profiles/slurm)
  bool dry_run = false;
  bool force = false;                ///< rerun every run
  std::vector<std::string> extra;    ///< passed on to snakemake as they are
};

/// The snakemake command line (without the program). Runs whose bench.json says failed or skipped are
/// forced (--forcerun), so that, as with the built-in runner, only runs finished ok are kept.
std::vector<std::string> snakemake_arguments(const Plan& plan, const SnakemakeOptions& options);

/// The snakemake program on PATH; when missing, installs deps/optional/snakemake.txt with
/// scripts/install-deps.sh (as root) or throws hylivo::Error saying the apt-get command to run.
std::filesystem::path ensure_snakemake();

}  // namespace hylivo::bench
