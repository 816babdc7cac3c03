#pragma once
// Absolute and relative pose error (translation and rotation), with evo's
// definitions (github.com/MichaelGrupp/evo, metrics.APE / metrics.RPE).
// Pure functions on trajectories; reading files and the CLI sit on top.
#include <array>
#include <string>
#include <utility>
#include <vector>

#include <hylivo/common/types.hpp>
#include <hylivo/eval/alignment.hpp>
#include <hylivo/eval/stats.hpp>

namespace hylivo::eval {

struct ApeOptions {
  Alignment alignment = Alignment::kSe3;
  double max_dt_s = 0.01;  ///< association window (s)
  int align_first_n = -1;  ///< align with only the first n pairs (-1: all)
};

struct ApeResult {
  ErrorStats stats;                      ///< of the translation error (m)
  Sim3 alignment;                        ///< applied to the estimate
  std::vector<StampedPose> ref;          ///< associated reference poses
  std::vector<StampedPose> est_aligned;  ///< associated estimated poses after alignment
  std::vector<double> errors;            ///< |p_ref − p_est_aligned| per pair (m)
  std::vector<double> yaw_errors_deg;    ///< heading difference est − ref per pair, in (−180, 180]
};

/// APE, translation part. Throws hylivo::Error(kBadData) on empty or
/// non-associable input and degenerate alignment.
ApeResult compute_ape(const std::vector<StampedPose>& ref, const std::vector<StampedPose>& est,
                      const ApeOptions& options = {});

enum class DeltaUnit { kMeters, kFrames };
constexpr auto enum_names(DeltaUnit) {
  return std::array{std::pair{DeltaUnit::kMeters, "m"}, std::pair{DeltaUnit::kFrames, "frames"}};
}
/// Parses "m" | "frames" (throws hylivo::Error(kUsage)).
DeltaUnit parse_delta_unit(const std::string& name);

struct RpeOptions {
  double delta = 1.0;
  DeltaUnit unit = DeltaUnit::kMeters;
  double max_dt_s = 0.01;
};

struct RpeResult {
  ErrorStats translation;   ///< m
  ErrorStats rotation_deg;  ///< degrees
  std::vector<std::pair<std::size_t, std::size_t>> pairs;  ///< indices into the associated poses
};

/// RPE over consecutive pairs `delta` apart (frames: every delta-th pose;
/// metres: path length on the reference, evo's filter_pairs_by_path).
/// E = (ref_i⁻¹ ref_j)⁻¹ (est_i⁻¹ est_j). Throws kBadData when no pair exists.
RpeResult compute_rpe(const std::vector<StampedPose>& ref, const std::vector<StampedPose>& est,
                      const RpeOptions& options = {});

/// Heading (yaw about world z) of an orientation, in degrees.
double yaw_deg(const Eigen::Quaterniond& q);

}  // namespace hylivo::eval
