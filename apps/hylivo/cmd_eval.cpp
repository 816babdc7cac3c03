// hylivo eval: APE (and optionally RPE) of an estimated trajectory against ground truth.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <hylivo/bench/drift_windows.hpp>
#include <hylivo/bench/exposure_check.hpp>
#include <hylivo/common/error.hpp>
#include <hylivo/eval/json.hpp>
#include <hylivo/eval/metrics.hpp>
#include <hylivo/io/trajectory_io.hpp>

#include "command.hpp"

namespace hylivo::cli {
namespace {

struct EvalArgs {
  std::string gt, est, gt_format = "tum", align = "se3", json, rpe_unit = "m", errors, exposure, frames;
  double windows_s = 0.0;
  double max_dt = 0.01;
  double rpe_delta = 0.0;
};

io::TrajectoryFormat parse_format(const std::string& name) {
  for (const auto& [value, text] : io::enum_names(io::TrajectoryFormat{})) {
    if (name == text) return value;
  }
  fail(ErrorCode::kUsage, "--gt-format '{}' is unknown (use tum, newer_college or subt_mrs)", name);
}

void print_stats(const char* title, const char* unit, const eval::ErrorStats& s) {
  fmt::print("{:<22} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>6}\n", title, "rmse", "mean", "median", "std",
             "min", "max", "n");
  fmt::print("{:<22} {:>10.4f} {:>10.4f} {:>10.4f} {:>10.4f} {:>10.4f} {:>10.4f} {:>6}\n", unit, s.rmse, s.mean,
             s.median, s.std, s.min, s.max, s.n);
}

// The run's inverse-exposure estimate (frames.csv inv_exposure) against the
// simulator's exposure · gain · light per image (exposure.csv).
nlohmann::json exposure_check(const std::string& exposure_csv, const std::string& frames_csv) {
  for (const auto& f : {exposure_csv, frames_csv}) {
    if (!std::filesystem::is_regular_file(f)) fail(ErrorCode::kFileNotFound, "'{}' not found", f);
  }
  bench::ExposureCheck c;
  try {
    c = bench::check_exposure(bench::CsvTable::read(exposure_csv), bench::CsvTable::read(frames_csv));
  } catch (const Error& e) {
    fail(e.code(), "--exposure '{}' / --frames '{}': {}", exposure_csv, frames_csv, e.what());
  }
  const eval::ExposureTracking& x = c.tracking;
  fmt::print("Inverse exposure vs 1/(exposure*gain{}) over {} images{}\n", c.light_column ? "*light" : "", x.n,
             c.light_column ? "" : " (exposure.csv has no light column: light changes count as errors)");
  fmt::print("{:<22} {:>10} {:>10}\n", "", "corr", "slope");
  fmt::print("{:<22} {:>10.3f} {:>10.3f}\n", "levels (log)", x.corr_levels, x.slope_levels);
  fmt::print("{:<22} {:>10.3f} {:>10.3f}\n", "changes over 1 s", x.corr_changes, x.slope_changes);
  const auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  return {{"images", x.n},
          {"corr_levels", num(x.corr_levels)},
          {"slope_levels", num(x.slope_levels)},
          {"corr_changes_1s", num(x.corr_changes)},
          {"slope_changes_1s", num(x.slope_changes)},
          {"sd_log_brightness", x.sd_log_b},
          {"light_column", c.light_column}};
}

// Where the run gains its error: per window, and what frames.csv shows there.
nlohmann::json print_windows(const eval::ApeResult& ape, const std::string& frames_csv, double window_s) {
  bench::CsvTable frames;
  if (!frames_csv.empty()) {
    try {
      frames = bench::CsvTable::read(frames_csv);
    } catch (const Error& e) {
      fail(e.code(), "--frames '{}': {}", frames_csv, e.what());
    }
  }
  const auto windows = bench::drift_windows(ape, frames, window_s);
  const bench::DriftWindow& worst = bench::worst_window(windows);
  fmt::print("Error gained per {:g} s window (|e(end) - e(start)|, aligned){}\n", window_s,
             frames_csv.empty() ? "" : "; LiDAR weakest/strongest information and what frames.csv shows");
  fmt::print("{:>13} {:>12} {:>12} {:>10}  {}\n", "window_s", "gained_mm", "max_err_mm", "lidar", "");
  nlohmann::json out = nlohmann::json::array();
  for (const auto& w : windows) {
    fmt::print("{:>6.1f}-{:<6.1f} {:>12.1f} {:>12.1f} {:>10} {}{}\n", w.t0_s, w.t1_s, 1e3 * w.drift_m,
               1e3 * w.max_error_m, std::isfinite(w.lidar_eig_ratio) ? fmt::format("{:.0e}", w.lidar_eig_ratio) : "",
               &w == &worst ? "* " : "", bench::describe(w));
    out.push_back(bench::to_json(w));
  }
  return out;
}

void run_eval(const EvalArgs& a) {
  if (!a.exposure.empty() && a.frames.empty()) {
    fail(ErrorCode::kUsage, "--exposure needs --frames (SEQ/exposure.csv and RUN/frames.csv)");
  }
  if (!a.frames.empty() && a.exposure.empty() && !(a.windows_s > 0.0)) {
    fail(ErrorCode::kUsage, "--frames goes with --exposure SEQ/exposure.csv or --windows SECONDS");
  }
  if (a.windows_s < 0.0) fail(ErrorCode::kUsage, "--windows must be > 0 s (got {})", a.windows_s);
  if (!a.frames.empty() && !std::filesystem::is_regular_file(a.frames)) {
    fail(ErrorCode::kFileNotFound, "--frames '{}' not found; give the run folder's frames.csv", a.frames);
  }
  const auto ref = io::read_trajectory(a.gt, parse_format(a.gt_format));
  const auto est = io::read_trajectory(a.est, io::TrajectoryFormat::kTum);
  eval::ApeOptions ape_options;
  ape_options.alignment = eval::parse_alignment(a.align);
  ape_options.max_dt_s = a.max_dt;
  const eval::ApeResult ape = eval::compute_ape(ref, est, ape_options);
  nlohmann::json j = {{"groundtruth", a.gt},      {"estimate", a.est},      {"alignment", a.align},
                      {"max_dt_s", a.max_dt},     {"ref_poses", ref.size()}, {"est_poses", est.size()},
                      {"ape_translation_m", eval::to_json(ape.stats)}, {"transform", eval::to_json(ape.alignment)}};
  fmt::print("APE translation after {} alignment ({} of {} estimated poses associated)\n", a.align, ape.stats.n,
             est.size());
  print_stats("APE translation", "m", ape.stats);
  if (!a.errors.empty()) {
    // Per associated pose: where the estimate is wrong, not only by how much.
    std::ofstream out(a.errors);
    out << "stamp_s,error_m,dx_m,dy_m,dz_m,yaw_error_deg\n";
    for (std::size_t i = 0; i < ape.errors.size(); ++i) {
      const Eigen::Vector3d d = ape.est_aligned[i].p_world_body - ape.ref[i].p_world_body;
      out << fmt::format("{:.9f},{:.6f},{:.6f},{:.6f},{:.6f},{:.4f}\n", to_seconds(ape.ref[i].stamp), ape.errors[i],
                         d.x(), d.y(), d.z(), ape.yaw_errors_deg[i]);
    }
    if (!out) fail(ErrorCode::kIo, "cannot write '{}'; check the folder exists and is writable", a.errors);
  }
  if (a.rpe_delta > 0.0) {
    const eval::RpeOptions rpe_options{a.rpe_delta, eval::parse_delta_unit(a.rpe_unit), a.max_dt};
    const eval::RpeResult rpe = eval::compute_rpe(ref, est, rpe_options);
    fmt::print("RPE over {} {} ({} pairs)\n", a.rpe_delta, a.rpe_unit, rpe.pairs.size());
    print_stats("RPE translation", "m", rpe.translation);
    print_stats("RPE rotation", "deg", rpe.rotation_deg);
    j["rpe"] = {{"delta", a.rpe_delta},
                {"unit", a.rpe_unit},
                {"translation_m", eval::to_json(rpe.translation)},
                {"rotation_deg", eval::to_json(rpe.rotation_deg)}};
  }
  if (!a.exposure.empty()) {
    j["exposure"] = exposure_check(a.exposure, a.frames);
  }
  if (a.windows_s > 0.0) j["windows"] = print_windows(ape, a.frames, a.windows_s);
  if (!a.json.empty()) {
    std::ofstream out(a.json);
    out << j.dump(2) << '\n';
    if (!out) fail(ErrorCode::kIo, "cannot write '{}'; check the folder exists and is writable", a.json);
  }
}

void setup_eval(CLI::App& sub) {
  auto args = std::make_shared<EvalArgs>();
  sub.add_option("--gt", args->gt, "ground-truth trajectory")->required();
  sub.add_option("--est", args->est, "estimated trajectory (TUM)")->required();
  sub.add_option("--gt-format", args->gt_format, "tum, newer_college or subt_mrs")->capture_default_str();
  sub.add_option("--align", args->align, "se3, sim3, origin or none")->capture_default_str();
  sub.add_option("--errors", args->errors,
                 "also write the error of every associated pose as CSV (stamp_s, error_m, dx/dy/dz_m after "
                 "alignment, yaw_error_deg)");
  sub.add_option("--max-dt", args->max_dt, "association window (s)")->capture_default_str();
  sub.add_option("--json", args->json, "also write the results as JSON to FILE");
  sub.add_option("--rpe-delta", args->rpe_delta, "also compute RPE over this delta (0: off)");
  sub.add_option("--rpe-unit", args->rpe_unit, "m or frames")->capture_default_str();
  sub.add_option("--exposure", args->exposure,
                 "a simulated sequence's exposure.csv: also compare the run's inverse exposure (needs --frames) with "
                 "1/(exposure*gain*light): correlation and slope of the logs, and of their changes over 1 s");
  sub.add_option("--frames", args->frames, "the run's frames.csv (with --exposure or --windows)");
  sub.add_option("--windows", args->windows_s,
                 "also print the error gained in each window of this many seconds (where the run fails), with what "
                 "the run's frames.csv (--frames) shows there: LiDAR degeneracy, patches, skipped updates, inliers, τ");
  sub.callback([args] { run_eval(*args); });
}

const bool registered =
    register_command({"eval", "APE/RPE of an estimated trajectory against ground truth (evo's definitions)", 60,
                      &setup_eval});

}  // namespace
}  // namespace hylivo::cli
