#include <hylivo/vio/warp.hpp>

#include <cmath>

#include <Eigen/LU>

namespace hylivo::vio {

namespace {

/// Point on the reference plane seen through reference pixel px (reference camera frame).
bool intersect(const Camera& camera, const Eigen::Vector2d& px, const Eigen::Vector3d& n_ref, double d,
               Eigen::Vector3d& X) {
  const Eigen::Vector3d f = camera.unproject(px);
  const double nf = n_ref.dot(f);
  if (std::abs(nf) < 1e-3) return false;
  const double t = d / nf;
  if (t <= 0.0) return false;
  X = t * f;
  return true;
}

}  // namespace

bool affine_warp(const Camera& camera, const Observation& ref, const Eigen::Vector3d& p_world,
                 const Eigen::Vector3d& n_world, const Eigen::Matrix3d& R_cam_world,
                 const Eigen::Vector3d& t_cam_world, Eigen::Matrix2d& A_cur_ref) {
  const Eigen::Matrix3d R_ref_world = ref.R_world_cam.transpose();
  const Eigen::Vector3d X_ref = R_ref_world * (p_world - ref.p_world_cam);
  const Eigen::Vector3d n_ref = R_ref_world * n_world;
  const double d = n_ref.dot(X_ref);
  if (std::abs(d) < 1e-6) return false;
  // T_cur_ref = T_cur_world · T_world_ref
  const Eigen::Matrix3d R_cur_ref = R_cam_world * ref.R_world_cam;
  const Eigen::Vector3d t_cur_ref = R_cam_world * ref.p_world_cam + t_cam_world;
  Eigen::Vector2d c;
  if (!camera.project(R_cur_ref * X_ref + t_cur_ref, c)) return false;
  constexpr double kStep = kPatchSize / 2;
  for (int axis = 0; axis < 2; ++axis) {
    Eigen::Vector2d px = ref.px;
    px(axis) += kStep;
    Eigen::Vector3d X;
    Eigen::Vector2d uv;
    if (!intersect(camera, px, n_ref, d, X) || !camera.project(R_cur_ref * X + t_cur_ref, uv)) return false;
    A_cur_ref.col(axis) = (uv - c) / kStep;
  }
  return std::abs(A_cur_ref.determinant()) > 1e-6;
}

int search_level(const Eigen::Matrix2d& A_ref_cur, int max_level) {
  double D = std::abs(A_ref_cur.determinant());
  int level = 0;
  while (D > 3.0 && level < max_level) {
    ++level;
    D *= 0.25;
  }
  return level;
}

std::uint8_t warp_patches(const Observation& ref, const Eigen::Matrix2d& A_cur_ref, int levels, float* out) {
  const Eigen::Matrix2d A_ref_cur = A_cur_ref.inverse();
  const int k0 = search_level(A_ref_cur, levels - 1);
  std::uint8_t mask = 0;
  for (int l = 0; l < levels; ++l) {
    const int k = std::min(k0 + l, levels - 1);
    float* patch = out + static_cast<std::ptrdiff_t>(l) * kPatchArea;
    if (!ref.valid(k)) continue;
    const Eigen::Matrix2d M = A_ref_cur * std::ldexp(1.0, l - k);
    const Eigen::Vector2d centre = ref.px * std::ldexp(1.0, -k) - ref.origin(k);
    const std::uint8_t* w = ref.window(k);
    bool inside = true;
    for (int y = 0; y < kPatchSize && inside; ++y) {
      for (int x = 0; x < kPatchSize; ++x) {
        const Eigen::Vector2d q = centre + M * Eigen::Vector2d(patch_offset(x), patch_offset(y));
        if (q.x() < 0.0 || q.y() < 0.0 || q.x() >= kWindowSize - 1.0 || q.y() >= kWindowSize - 1.0) {
          inside = false;
          break;
        }
        const int ix = static_cast<int>(q.x()), iy = static_cast<int>(q.y());
        const auto ax = static_cast<float>(q.x() - ix), ay = static_cast<float>(q.y() - iy);
        const std::uint8_t* p = w + iy * kWindowSize + ix;
        patch[y * kPatchSize + x] =
            (1.F - ay) * ((1.F - ax) * static_cast<float>(p[0]) + ax * static_cast<float>(p[1])) +
            ay * ((1.F - ax) * static_cast<float>(p[kWindowSize]) + ax * static_cast<float>(p[kWindowSize + 1]));
      }
    }
    if (inside) mask = static_cast<std::uint8_t>(mask | (1U << l));
  }
  return mask;
}

}  // namespace hylivo::vio
