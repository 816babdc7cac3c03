#include <hylivo/vio/photometric.hpp>

#include <array>
#include <cmath>

#include <hylivo/common/so3.hpp>

namespace hylivo::vio {

namespace {

using Matrix26 = Eigen::Matrix<double, 2, 6>;

/// Patch centre at `level` and ∂u_l/∂(δθ, δp); false when not usable.
bool patch_geometry(const Camera& camera, const cv::Mat& img, const CameraExtrinsics& e,
                    const PatchTarget& t, int level, const lio::State& x, Eigen::Vector2d& centre,
                    Matrix26& J_pose) {
  if (((t.valid_levels >> level) & 1U) == 0) return false;
  const Eigen::Vector3d p_imu = x.R_world_imu.transpose() * (t.p_world - x.p_world_imu);
  const Eigen::Vector3d p_cam = e.R_cam_imu * p_imu + e.t_cam_imu;
  Eigen::Vector2d uv;
  Eigen::Matrix<double, 2, 3> J_proj;
  if (!camera.project(p_cam, uv, J_proj)) return false;
  const double s = std::ldexp(1.0, -level);
  centre = uv * s;
  if (!can_sample(img, centre.x(), centre.y(), kPatchHalf + 1.5)) return false;
  const Eigen::Matrix<double, 2, 3> J_cam = s * J_proj * e.R_cam_imu;
  J_pose.leftCols<3>() = J_cam * so3::hat(p_imu);
  J_pose.rightCols<3>() = -J_cam * x.R_world_imu.transpose();
  return true;
}

/// The patch and a 1-pixel border, bilinearly sampled around `centre`: all
/// samples share one sub-pixel offset, so the weights are computed once.
constexpr int kPadded = kPatchSize + 2;
using PaddedPatch = std::array<float, kPadded * kPadded>;

void sample_padded(const cv::Mat& img, const Eigen::Vector2d& centre, PaddedPatch& out) {
  const double x0 = centre.x() - kPatchHalf - 1.0;
  const double y0 = centre.y() - kPatchHalf - 1.0;
  const int ix = static_cast<int>(std::floor(x0));
  const int iy = static_cast<int>(std::floor(y0));
  const auto ax = static_cast<float>(x0 - ix);
  const auto ay = static_cast<float>(y0 - iy);
  const float w00 = (1.F - ax) * (1.F - ay), w01 = ax * (1.F - ay), w10 = (1.F - ax) * ay, w11 = ax * ay;
  const auto step = static_cast<std::size_t>(img.step[0]);
  for (int y = 0; y < kPadded; ++y) {
    const std::uint8_t* p = img.data + static_cast<std::size_t>(iy + y) * step + static_cast<std::size_t>(ix);
    float* o = out.data() + y * kPadded;
    for (int x = 0; x < kPadded; ++x) {
      o[x] = w00 * static_cast<float>(p[x]) + w01 * static_cast<float>(p[x + 1]) +
             w10 * static_cast<float>(p[step + x]) + w11 * static_cast<float>(p[step + x + 1]);
    }
  }
}

struct PixelSample {
  float value, gx, gy;
};

/// Intensity and central-difference gradient of patch pixel (x, y).
inline PixelSample at(const PaddedPatch& p, int x, int y) {
  const float* c = p.data() + (y + 1) * kPadded + (x + 1);
  return {c[0], 0.5F * (c[1] - c[-1]), 0.5F * (c[kPadded] - c[-kPadded])};
}

}  // namespace

bool patch_residuals(const Camera& camera, const ImagePyramid& pyramid, const CameraExtrinsics& extrinsics,
                     const PatchTarget& target, int level, const lio::State& x,
                     Eigen::Matrix<double, kPatchArea, 1>& r, Eigen::Matrix<double, kPatchArea, 7>& J) {
  const cv::Mat& img = pyramid.level(level);
  Eigen::Vector2d c;
  Matrix26 J_pose;
  if (!patch_geometry(camera, img, extrinsics, target, level, x, c, J_pose)) return false;
  const float* ref = target.ref_patch.data() + static_cast<std::ptrdiff_t>(level) * kPatchArea;
  PaddedPatch padded;
  sample_padded(img, c, padded);
  for (int y = 0; y < kPatchSize; ++y) {
    for (int xx = 0; xx < kPatchSize; ++xx) {
      const int i = y * kPatchSize + xx;
      const PixelSample s = at(padded, xx, y);
      r(i) = x.inv_exposure * s.value - target.inv_exposure_ref * ref[i];
      J.block<1, 6>(i, 0) = x.inv_exposure * (Eigen::RowVector2d(s.gx, s.gy) * J_pose);
      J(i, 6) = s.value;
    }
  }
  return true;
}

int accumulate_level(const Camera& camera, const ImagePyramid& pyramid, const CameraExtrinsics& extrinsics,
                     std::span<const PatchTarget> targets, int level, const lio::State& x,
                     const PhotometricOptions& options, lio::NormalEquations& eq) {
  const cv::Mat& img = pyramid.level(level);
  const double w = 1.0 / options.img_point_cov;
  const double tau = x.inv_exposure;
  int used = 0;
  for (const PatchTarget& t : targets) {
    Eigen::Vector2d c;
    Matrix26 J_pose;
    if (!patch_geometry(camera, img, extrinsics, t, level, x, c, J_pose)) continue;
    const float* ref = t.ref_patch.data() + static_cast<std::ptrdiff_t>(level) * kPatchArea;
    const auto tau_ref = static_cast<float>(t.inv_exposure_ref);
    const auto tau_f = static_cast<float>(tau);
    // Moments of (∇I, I, r) over the patch.
    float gxx = 0.F, gxy = 0.F, gyy = 0.F, gxI = 0.F, gyI = 0.F, II = 0.F;
    float gxr = 0.F, gyr = 0.F, Ir = 0.F, rr = 0.F;
    PaddedPatch padded;
    sample_padded(img, c, padded);
    for (int y = 0; y < kPatchSize; ++y) {
      for (int xx = 0; xx < kPatchSize; ++xx) {
        const PixelSample s = at(padded, xx, y);
        const float r = tau_f * s.value - tau_ref * ref[y * kPatchSize + xx];
        gxx += s.gx * s.gx;
        gxy += s.gx * s.gy;
        gyy += s.gy * s.gy;
        gxI += s.gx * s.value;
        gyI += s.gy * s.value;
        II += s.value * s.value;
        gxr += s.gx * r;
        gyr += s.gy * r;
        Ir += s.value * r;
        rr += r * r;
      }
    }
    Eigen::Matrix2d G;
    G << gxx, gxy, gxy, gyy;
    const Eigen::Matrix<double, 6, 2> Jt = J_pose.transpose();
    eq.HtRinvH.block<6, 6>(lio::kRot, lio::kRot).noalias() += (w * tau * tau) * (Jt * G * J_pose);
    eq.HtRinvz.segment<6>(lio::kRot).noalias() -= (w * tau) * (Jt * Eigen::Vector2d(gxr, gyr));
    if (options.estimate_exposure) {
      const Eigen::Matrix<double, 6, 1> cross = (w * tau) * (Jt * Eigen::Vector2d(gxI, gyI));
      eq.HtRinvH.block<6, 1>(lio::kRot, lio::kExp) += cross;
      eq.HtRinvH.block<1, 6>(lio::kExp, lio::kRot) += cross.transpose();
      eq.HtRinvH(lio::kExp, lio::kExp) += w * II;
      eq.HtRinvz(lio::kExp) -= w * Ir;
    }
    eq.cost += w * rr;
    eq.count += kPatchArea;
    ++used;
  }
  return used;
}

}  // namespace hylivo::vio
