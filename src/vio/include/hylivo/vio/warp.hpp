#pragma once
// The affine warp of a reference patch into the current view, induced by the
// point's plane (FAST-LIVO2's getWarpMatrixAffineHomography), the choice of
// the reference pyramid level from the warp's determinant, and the warped
// patch at each pyramid level of the current image.
#include <cstdint>

#include <Eigen/Core>

#include <hylivo/vio/camera.hpp>
#include <hylivo/vio/visual_map.hpp>

namespace hylivo::vio {

/// A_cur_ref: pixel displacement in the current image per pixel in the
/// reference image around the point, for the plane (p_world, n_world).
/// False when the plane is seen edge-on or a pixel does not project.
bool affine_warp(const Camera& camera, const Observation& ref, const Eigen::Vector3d& p_world,
                 const Eigen::Vector3d& n_world, const Eigen::Matrix3d& R_cam_world,
                 const Eigen::Vector3d& t_cam_world, Eigen::Matrix2d& A_cur_ref);

/// Reference level whose scale best matches the current level 0:
/// the smallest k with det(A_ref_cur)/4^k ≤ 3 (at most max_level).
int search_level(const Eigen::Matrix2d& A_ref_cur, int max_level);

/// Warps the reference observation into current-image patches, one 8x8 patch
/// per level l < levels (out[l·64 + y·8 + x]); returns the mask of levels whose
/// samples all fall inside the stored windows.
std::uint8_t warp_patches(const Observation& ref, const Eigen::Matrix2d& A_cur_ref, int levels, float* out);

}  // namespace hylivo::vio
