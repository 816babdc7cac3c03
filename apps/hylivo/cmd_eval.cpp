// hylivo eval: APE (and optionally RPE) of an estimated trajectory against ground truth.
#include <cstdio>
#include <fstream>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <hylivo/common/error.hpp>
#include <hylivo/eval/json.hpp>
#include <hylivo/eval/metrics.hpp>
#include <hylivo/io/trajectory_io.hpp>

#include "command.hpp"

namespace hylivo::cli {
namespace {

struct EvalArgs {
  std::string gt, est, gt_format = "tum", align = "se3", json, rpe_unit = "m", errors;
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

void run_eval(const EvalArgs& a) {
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
  sub.callback([args] { run_eval(*args); });
}

const bool registered =
    register_command({"eval", "APE/RPE of an estimated trajectory against ground truth (evo's definitions)", 60,
                      &setup_eval});

}  // namespace
}  // namespace hylivo::cli
