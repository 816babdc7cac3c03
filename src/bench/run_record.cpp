#include <hylivo/bench/run_record.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <set>

#include <hylivo/bench/plan.hpp>
#include <hylivo/common/error.hpp>
#include <hylivo/io/trajectory_io.hpp>

namespace hylivo::bench {
namespace fs = std::filesystem;
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  if (!in) return nullptr;
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    fail(ErrorCode::kBadData, "{} is not valid JSON ({}); rerun that run or delete the folder", p.string(), e.what());
  }
}

std::string text(const nlohmann::json& j, const char* key) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_string()) return "";
  return j[key].get<std::string>();
}

double number(const nlohmann::json& j, const char* key) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_number()) return kNaN;
  return j[key].get<double>();
}

void identify(RunRecord& r, const nlohmann::json& bench) {
  r.sequence = text(bench, "sequence");
  if (r.sequence.empty()) r.sequence = text(r.summary, "config_name");
  if (r.sequence.empty()) r.sequence = r.folder.parent_path().filename().string();
  r.configuration = text(bench, "configuration");
  if (r.configuration.empty()) r.configuration = text(r.summary, "frontend");
  if (r.configuration.empty()) r.configuration = r.folder.filename().string();
  r.sweep = text(bench, "sweep");
  r.group = text(bench, "group");
  r.severity_key = text(bench, "severity_key");
  if (const double s = number(bench, "severity"); !std::isnan(s)) r.severity = s;
}

void classify(RunRecord& r, const nlohmann::json& bench) {
  const std::string run_status = text(r.summary, "status");
  r.status = text(bench, "status");
  r.reason = text(bench, "reason");
  if (!r.status.empty()) return;
  if (run_status == "ok") {
    r.status = "ok";
  } else if (number(r.summary, "exit_code") == static_cast<double>(ErrorCode::kModelMissing)) {
    r.status = "skipped";
    r.reason = text(r.summary, "error");
  } else {
    r.status = "failed";
    r.reason = run_status == "running" ? "did not finish (status running)" : text(r.summary, "error");
  }
}

fs::path groundtruth_of(const RunRecord& r, const nlohmann::json& bench) {
  if (fs::exists(r.folder / "groundtruth.tum")) return r.folder / "groundtruth.tum";
  for (const std::string& p : {text(bench, "groundtruth"), text(r.summary, "groundtruth")}) {
    if (!p.empty() && fs::exists(p)) return p;
  }
  return {};
}

// A simulated sequence keeps exposure.csv beside its ground truth (the run folder has a copy of the
// ground truth only).
void check_exposure_of(RunRecord& r, const nlohmann::json& bench) {
  if (!r.frames.has("inv_exposure")) return;
  fs::path csv;
  for (const std::string& gt : {text(bench, "groundtruth"), text(r.summary, "groundtruth")}) {
    if (!gt.empty() && fs::is_regular_file(fs::path(gt).parent_path() / "exposure.csv")) {
      csv = fs::path(gt).parent_path() / "exposure.csv";
      break;
    }
  }
  if (csv.empty()) return;
  try {
    r.exposure = check_exposure(CsvTable::read(csv), r.frames);
  } catch (const Error&) {
    // A LiDAR-only run, or an exposure.csv of another sequence: nothing to compare.
  }
}

void evaluate(RunRecord& r, const nlohmann::json& bench, const eval::ApeOptions& options) {
  const fs::path gt = groundtruth_of(r, bench);
  if (gt.empty()) {
    r.ape_error = "no ground truth";
    return;
  }
  try {
    const auto ref = io::read_trajectory(gt, io::TrajectoryFormat::kTum);
    const auto est = io::read_trajectory(r.folder / "trajectory.tum", io::TrajectoryFormat::kTum);
    r.ape = eval::compute_ape(ref, est, options);
  } catch (const Error& e) {
    r.ape_error = e.what();
  }
}

std::size_t config_rank(const std::string& name) {
  const auto& all = all_configurations();
  return static_cast<std::size_t>(std::find(all.begin(), all.end(), name) - all.begin());
}

}  // namespace

RunRecord load_run(const fs::path& folder, const eval::ApeOptions& ape_options) {
  RunRecord r;
  r.folder = folder;
  r.summary = read_json(folder / "summary.json");
  const nlohmann::json bench = read_json(folder / "bench.json");
  identify(r, bench);
  classify(r, bench);
  r.realtime_factor = number(r.summary, "realtime_factor");
  r.wall_time_s = number(r.summary, "wall_time_s");
  if (r.status != "ok") return r;
  evaluate(r, bench, ape_options);
  r.frames = CsvTable::read(folder / "frames.csv");
  r.resources = CsvTable::read(folder / "resources.csv");
  check_exposure_of(r, bench);
  return r;
}

std::vector<RunRecord> collect_runs(const std::vector<fs::path>& dirs, const eval::ApeOptions& ape_options) {
  std::set<fs::path> folders;
  for (const auto& dir : dirs) {
    if (!fs::is_directory(dir)) fail(ErrorCode::kFileNotFound, "report: '{}' is not a folder", dir.string());
    if (fs::exists(dir / "summary.json") || fs::exists(dir / "bench.json")) folders.insert(fs::canonical(dir));
    for (const auto& e : fs::recursive_directory_iterator(dir)) {
      if (e.is_regular_file() && (e.path().filename() == "summary.json" || e.path().filename() == "bench.json")) {
        folders.insert(fs::canonical(e.path().parent_path()));
      }
    }
  }
  std::vector<RunRecord> runs;
  for (const auto& f : folders) runs.push_back(load_run(f, ape_options));
  if (runs.empty()) {
    fail(ErrorCode::kFileNotFound, "report: no run folders (with summary.json) under the given folders; "
         "make them with 'hylivo run' or 'hylivo bench'");
  }
  std::stable_sort(runs.begin(), runs.end(), [](const RunRecord& a, const RunRecord& b) {
    if (a.sweep != b.sweep) return a.sweep < b.sweep;
    if (a.severity != b.severity) return a.severity < b.severity;
    if (a.sequence != b.sequence) return a.sequence < b.sequence;
    return config_rank(a.configuration) < config_rank(b.configuration);
  });
  return runs;
}

}  // namespace hylivo::bench
