#include <hylivo/bench/snakemake.hpp>

#include <fmt/format.h>

#include <hylivo/bench/jobs.hpp>
#include <hylivo/bench/subprocess.hpp>
#include <hylivo/common/error.hpp>

namespace hylivo::bench {
namespace fs = std::filesystem;

std::vector<std::string> snakemake_arguments(const Plan& plan, const SnakemakeOptions& options) {
  const fs::path snakefile =
      options.snakefile.empty() ? fs::path(HYLIVO_SOURCE_DIR) / "workflow" / "Snakefile" : options.snakefile;
  if (!fs::is_regular_file(snakefile)) {
    fail(ErrorCode::kFileNotFound, "bench: the workflow '{}' is missing; it comes with hylivo's source tree",
         snakefile.string());
  }
  // Normalised as the Snakefile normalises it, so that --forcerun names its outputs exactly.
  const fs::path out = options.out.lexically_normal();
  std::vector<std::string> args{"--snakefile", snakefile.string(), "--config", "plan=" + options.plan,
                                "out=" + out.string(), "hylivo=" + options.executable.string()};
  if (!options.profile.empty()) args.insert(args.end(), {"--profile", options.profile});
  if (options.jobs > 0) {
    args.insert(args.end(), {"--cores", std::to_string(options.jobs)});
  } else if (options.profile.empty()) {
    args.insert(args.end(), {"--cores", "all"});
  }
  if (options.dry_run) args.emplace_back("--dry-run");
  if (options.force) {
    args.insert(args.end(), {"--forcerun", "run"});
  } else if (const auto redo = unfinished_runs(plan, out); !redo.empty()) {
    args.emplace_back("--forcerun");
    for (const auto& folder : redo) args.push_back((folder / "bench.json").string());
  }
  args.insert(args.end(), options.extra.begin(), options.extra.end());
  return args;
}

fs::path ensure_snakemake() {
  if (const fs::path p = find_in_path("snakemake"); !p.empty()) return p;
  const fs::path script = fs::path(HYLIVO_SOURCE_DIR) / "scripts" / "install-deps.sh";
  const fs::path list = fs::path(HYLIVO_SOURCE_DIR) / "deps" / "optional" / "snakemake.txt";
  if (fs::is_regular_file(script) && fs::is_regular_file(list)) {
    fmt::print(stderr, "hylivo bench: --engine snakemake needs Debian's snakemake package (first use)\n");
    run_attached({script.string(), list.string()});
    if (const fs::path p = find_in_path("snakemake"); !p.empty()) return p;
  }
  fail(ErrorCode::kFileNotFound, "bench: snakemake is not installed (needed by --engine snakemake); install it with: "
       "sudo apt-get update && sudo apt-get install -y --no-install-recommends snakemake");
}

}  // namespace hylivo::bench
