#pragma once
// One run folder as the report sees it (docs/run_folder.md, plus bench.json
// written by `hylivo bench`): identity, status, APE, per-frame and resource data.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <hylivo/bench/csv_table.hpp>
#include <hylivo/bench/exposure_check.hpp>
#include <hylivo/eval/metrics.hpp>

namespace hylivo::bench {

struct RunRecord {
  std::filesystem::path folder;
  std::string sequence;
  std::string configuration;
  std::string status;  ///< ok | failed | skipped
  std::string reason;
  std::string sweep;
  std::string group;  ///< multi-seed sequence this run belongs to (empty: none)
  std::string severity_key;
  std::optional<double> severity;
  nlohmann::json summary;  ///< summary.json (null when absent)
  std::optional<eval::ApeResult> ape;
  std::string ape_error;  ///< why there is no APE for an ok run
  CsvTable frames;
  CsvTable resources;
  /// τ against a simulated sequence's exposure.csv (beside the ground truth); none for real data.
  std::optional<ExposureCheck> exposure;
  double realtime_factor = 0.0;  ///< NaN when unknown
  double wall_time_s = 0.0;      ///< NaN when unknown
};

/// Reads one run folder (throws hylivo::Error(kBadData) for damaged JSON or CSV).
RunRecord load_run(const std::filesystem::path& folder, const eval::ApeOptions& ape_options);

/// Every run folder (a folder with summary.json or bench.json) under `dirs`,
/// sorted by sequence, then configuration in the benchmark's order. Throws
/// hylivo::Error(kFileNotFound) for a missing dir or when none is found.
std::vector<RunRecord> collect_runs(const std::vector<std::filesystem::path>& dirs,
                                    const eval::ApeOptions& ape_options = {});

}  // namespace hylivo::bench
