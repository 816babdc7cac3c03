#pragma once
// JSON forms of evaluation results (used by `hylivo eval --json`, the bench
// report and summary.json's "resources" object, docs/run_folder.md).
#include <nlohmann/json.hpp>

#include <hylivo/eval/metrics.hpp>
#include <hylivo/eval/resource_sampler.hpp>

namespace hylivo::eval {

nlohmann::json to_json(const ErrorStats& s);
nlohmann::json to_json(const Sim3& T);
/// {"peak_rss_mb", "mean_rss_mb", "mean_cpu_percent", "peak_cpu_percent", "peak_gpu_mem_mb",
///  "mean_gpu_util_percent", "gpu_available", "samples"}; GPU values null when unavailable.
nlohmann::json to_json(const ResourceSummary& s);

}  // namespace hylivo::eval
