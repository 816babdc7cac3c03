#pragma once
// The photometric measurement model of the sparse-direct update
// (FAST-LIVO2 computeJacobianAndUpdateEKF). For patch pixel i of a map point
// at pyramid level l:
//   r_i(x) = τ · I_l(u_l(x) + d_i) − τ_ref · P_ref,l(d_i),   u_l = π(T_cam_imu T_imu_world(x) p) / 2^l
// with τ = x.inv_exposure. The error state enters through
//   p_imu = R_world_imuᵀ (p − p_world_imu):  ∂p_imu/∂δθ = [p_imu]×,  ∂p_imu/∂δp = −R_world_imuᵀ
//   ∂r_i/∂δ(θ,p) = τ ∇I_l · 2^-l · ∂π/∂p_cam · R_cam_imu · ∂p_imu/∂δ(θ,p),   ∂r_i/∂δτ = I_l.
// The normal equations are accumulated per patch from 2x2 gradient moments,
// which is exact and 7x cheaper than stacking the 64x7 Jacobian.
#include <array>
#include <cstdint>
#include <span>

#include <Eigen/Core>

#include <hylivo/lio/iterated_update.hpp>
#include <hylivo/lio/state.hpp>
#include <hylivo/vio/camera.hpp>
#include <hylivo/vio/image.hpp>

namespace hylivo::vio {

/// One map point prepared for the update: the reference patch warped into
/// the current view at every pyramid level.
struct PatchTarget {
  int point = -1;                      ///< index in the VisualMap (-1: not from the map)
  int cell = -1;                       ///< grid cell of the current image
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();
  Eigen::Vector2d px = Eigen::Vector2d::Zero();  ///< pixel under the prior pose
  double depth = 0.0;
  double inv_exposure_ref = 1.0;
  float error = 0.F;                   ///< Σ (τ I − τ_ref P)² at the finest valid level, prior pose
  std::uint8_t valid_levels = 0;       ///< bit l: ref_patch level l is usable
  std::array<float, kMaxLevels * kPatchArea> ref_patch{};
};

/// T_cam_imu as rotation and translation.
struct CameraExtrinsics {
  Eigen::Matrix3d R_cam_imu = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t_cam_imu = Eigen::Vector3d::Zero();
};

/// How a patch's brightness may differ from its reference beyond the global
/// inverse exposure τ. The per-patch parameters are nuisances, eliminated
/// from the normal equations (Schur complement per patch and level):
///   kGlobal: r_i = τ I_i − τ_ref P_i                    (FAST-LIVO2)
///   kGain:   r_i = τ I_i − (1 + a) τ_ref P_i            (light on the surface changed: a moving lamp)
///   kAffine: r_i = τ I_i − (1 + a) τ_ref P_i − b        (... and an offset: glare, black level)
///   kRamp:   r_i = τ I_i − (1 + a + a_x dx_i + a_y dy_i) τ_ref P_i − b
///            (the gain varies linearly across the patch, dx, dy ∈ [−1, 1]: a lamp moving with the camera
///            lights the image with a cone that falls off across the patch, and the patch moves through it)
enum class PatchBrightness { kGlobal, kGain, kAffine, kRamp };

struct PhotometricOptions {
  double img_point_cov = 100.0;
  bool estimate_exposure = true;
  PatchBrightness brightness = PatchBrightness::kGlobal;
};

/// Residuals (64) and Jacobian (64x7: δθ, δp, δτ) of one patch at `level` (kGlobal model; the nuisance
/// columns of kGain / kAffine are −τ_ref P_i and −1);
/// false when the patch is not visible at that level.
bool patch_residuals(const Camera& camera, const ImagePyramid& pyramid, const CameraExtrinsics& extrinsics,
                     const PatchTarget& target, int level, const lio::State& x,
                     Eigen::Matrix<double, kPatchArea, 1>& r, Eigen::Matrix<double, kPatchArea, 7>& J);

/// Adds every visible patch of `targets` at `level` to `eq` (indices kRot, kPos, kExp).
/// Returns the number of patches used.
int accumulate_level(const Camera& camera, const ImagePyramid& pyramid, const CameraExtrinsics& extrinsics,
                     std::span<const PatchTarget> targets, int level, const lio::State& x,
                     const PhotometricOptions& options, lio::NormalEquations& eq);

}  // namespace hylivo::vio
