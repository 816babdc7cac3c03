#pragma once
// Where a run fails: its APE error split into fixed windows of sequence time,
// each with the error it accumulated there and what the run's frames.csv says
// about that stretch (LiDAR degeneracy, patches, rejected patches, skipped
// camera updates, RANSAC inlier ratio, inverse exposure). Used by the report's
// drift.{md,csv} and `hylivo eval --frames ... --windows`.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <hylivo/bench/csv_table.hpp>
#include <hylivo/eval/metrics.hpp>

namespace hylivo::bench {

struct DriftWindow {
  double t0_s = 0.0;  ///< start, seconds after the run's first associated pose
  double t1_s = 0.0;  ///< end
  /// |e(t1) − e(t0)|, e = aligned estimate − truth at the first pose at or after each bound (the last pose for
  /// the final bound): the error the run accumulated in the window (m).
  double drift_m = 0.0;
  double max_error_m = 0.0;  ///< largest APE error in the window (m)
  // From frames.csv over the window (NaN where the run has no such column or no such step):
  double lidar_eig_ratio = 0.0;    ///< median over the steps of lio_eig_pos_min / lio_eig_pos_max
  double patches = 0.0;            ///< median SparseMapSize over the camera steps
  double rejected_fraction = 0.0;  ///< Σ vio_patches_rejected / Σ (used + rejected)
  double skipped_fraction = 0.0;   ///< camera steps whose hybrid_outcome is not 0 (applied) or 1 (fallback)
  double inlier_ratio = 0.0;       ///< median inlier_matches / initial_matches
  double log_tau_change = 0.0;     ///< log(τ at the end / τ at the start)
};

/// Windows of `window_s` seconds from the first associated pose of `ape` to the last. Throws
/// hylivo::Error(kConfig) for window_s <= 0 and hylivo::Error(kBadData) for an APE without poses.
std::vector<DriftWindow> drift_windows(const eval::ApeResult& ape, const CsvTable& frames, double window_s = 5.0);

/// LiDAR information weaker than this fraction of the strongest direction counts as degenerate (the
/// simulator's Degeneracy tests use the same 1e-3).
inline constexpr double kDegenerateEigRatio = 1e-3;

/// What stands out in a window, in words ("LiDAR degenerate (7e-05); 42 % patches rejected"), or "" when
/// nothing does.
std::string describe(const DriftWindow& w);

/// The window's fields as JSON (null where NaN), for eval --json and report.json.
nlohmann::json to_json(const DriftWindow& w);

/// The window with the largest drift (windows must not be empty).
const DriftWindow& worst_window(const std::vector<DriftWindow>& windows);

}  // namespace hylivo::bench
