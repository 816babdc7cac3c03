#pragma once
// One row of frames.csv: a fixed schema of named columns, filled without
// allocation on the hot path. A column that a step did not fill stays empty
// (NaN, written as an empty CSV cell). To add a column, add it to the X-list
// below (name in the CSV = the string); keep the paper's stage names exact.
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string_view>

#include <hylivo/common/types.hpp>

namespace hylivo {

// clang-format off
#define HYLIVO_FRAME_COLUMNS(X)                                                          \
  /* step */                                                                             \
  X(kStepTotalMs,            "step_total_ms")                                            \
  /* LIO (issue 7) */                                                                    \
  X(kLioPointsRaw,           "lio_points_raw")                                           \
  X(kLioPointsDown,          "lio_points_down")                                          \
  X(kLioPointsEffective,     "lio_points_effective")                                     \
  X(kLioIterations,          "lio_iterations")                                           \
  X(kLioPropagateMs,         "lio_propagate_ms")                                         \
  X(kLioUndistortMs,         "lio_undistort_ms")                                         \
  X(kLioDownsampleMs,        "lio_downsample_ms")                                        \
  X(kLioUpdateMs,            "lio_update_ms")                                            \
  X(kLioMapUpdateMs,         "lio_map_update_ms")                                        \
  X(kLioTotalMs,             "lio_total_ms")                                             \
  X(kLioEigPosMin,           "lio_eig_pos_min")                                          \
  X(kLioEigPosMax,           "lio_eig_pos_max")                                          \
  X(kLioEigRotMin,           "lio_eig_rot_min")                                          \
  X(kLioEigRotMax,           "lio_eig_rot_max")                                          \
  X(kLioWeakDirX,            "lio_weak_dir_x")                                           \
  X(kLioWeakDirY,            "lio_weak_dir_y")                                           \
  X(kLioWeakDirZ,            "lio_weak_dir_z")                                           \
  X(kMapVoxels,              "map_voxels")                                               \
  /* sparse-direct (issue 3): the paper's stage names */                                 \
  X(kRetrieveMs,             "retrieveFromVisualSparseMap")                              \
  X(kJacobianUpdateMs,       "computeJacobianAndUpdateEKF")                              \
  X(kGenerateMs,             "generateVisualMapPoints")                                  \
  X(kUpdateMapPointsMs,      "updateVisualMapPoints")                                    \
  X(kUpdateRefPatchMs,       "updateReferencePatch")                                     \
  X(kVioTotalMs,             "vio_total_ms")                                             \
  X(kSparseMapSize,          "SparseMapSize")                                            \
  X(kVisualMapPoints,        "visual_map_points")                                        \
  X(kVioPatchesUsed,         "vio_patches_used")                                         \
  X(kVioPatchesRejected,     "vio_patches_rejected")                                     \
  X(kVioIterations,          "vio_iterations")                                           \
  X(kVioStepRejected,        "vio_step_rejected")                                        \
  X(kPatchAgeS,              "patch_age_s")                                              \
  X(kExposureInv,            "inv_exposure")                                             \
  X(kVioResidual,            "vio_residual_dn")                                          \
  X(kVioBrightnessSpread,    "vio_brightness_spread")                                    \
  /* hybrid (issue 8) */                                                                 \
  X(kFeatureNum,             "FeatureNum")                                               \
  X(kInitialMatches,         "initial_matches")                                          \
  X(kInlierMatches,          "inlier_matches")                                           \
  X(kFeatureExtractionMs,    "feature_extraction_ms")                                    \
  X(kFeatureWaitMs,          "feature_wait_ms")                                          \
  X(kMatchingMs,             "matching_ms")                                              \
  X(kGeometricValidationMs,  "geometric_validation_ms")                                  \
  X(kHybridOutcome,          "hybrid_outcome")                                           \
  X(kMapPointsCarried,       "map_points_carried")                                       \
  X(kMapPointsReused,        "map_points_reused")                                        \
  X(kMapPointsCreated,       "map_points_created")                                     \
  /* hybrid patch_set=union (issue 26) */                                                \
  X(kHybridSdCandidates,     "hybrid_sd_candidates")                                     \
  X(kHybridContradicted,     "hybrid_contradicted")                                      \
  X(kHybridValidated,        "hybrid_validated")                                         \
  /* the inliers' reprojection residuals under the posterior (px): RMS, mean radial part */ \
  X(kInlierRmsPx,            "inlier_rms_px")                                            \
  X(kInlierRadialPx,         "inlier_radial_px")                                         \
  X(kHybridReprojection,     "hybrid_reprojection")                                      \
  X(kTracksRefined,          "tracks_refined")
// clang-format on

enum class Column : std::size_t {
#define HYLIVO_COLUMN_ENUM(id, name) id,
  HYLIVO_FRAME_COLUMNS(HYLIVO_COLUMN_ENUM)
#undef HYLIVO_COLUMN_ENUM
      kCount
};

constexpr std::size_t kColumnCount = static_cast<std::size_t>(Column::kCount);

constexpr std::array<std::string_view, kColumnCount> kColumnNames = {
#define HYLIVO_COLUMN_NAME(id, name) std::string_view{name},
    HYLIVO_FRAME_COLUMNS(HYLIVO_COLUMN_NAME)
#undef HYLIVO_COLUMN_NAME
};

/// What kind of estimator step produced a row.
enum class StepKind { kLidar, kCamera };

struct FrameStats {
  TimeNs stamp = 0;
  StepKind kind = StepKind::kLidar;
  std::array<double, kColumnCount> values{};

  FrameStats() { clear(); }
  void clear() { values.fill(std::numeric_limits<double>::quiet_NaN()); }
  void set(Column c, double v) { values[static_cast<std::size_t>(c)] = v; }
  void add(Column c, double v) {
    double& slot = values[static_cast<std::size_t>(c)];
    slot = std::isnan(slot) ? v : slot + v;
  }
  [[nodiscard]] double get(Column c) const { return values[static_cast<std::size_t>(c)]; }
  [[nodiscard]] bool has(Column c) const { return !std::isnan(get(c)); }
};

}  // namespace hylivo
