#include <hylivo/vio/photometric.hpp>

#include <algorithm>
#include <array>
#include <cmath>

#include <Eigen/Cholesky>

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

namespace {

/// Global model (FAST-LIVO2): moments over one patch of the per-pixel Jacobian factors
/// a_i = (∂I/∂u, ∂I/∂v, I) (the state enters through blockdiag(τ J_pose, 1)) and the residual r_i.
struct GlobalMoments {
  float gxx = 0.F, gxy = 0.F, gyy = 0.F, gxI = 0.F, gyI = 0.F, II = 0.F;
  float gxr = 0.F, gyr = 0.F, Ir = 0.F, rr = 0.F;
};

/// The patch's normal equations in a: A = Σ a aᵀ, c = Σ a r, rr = Σ r².
void global_equations(const PaddedPatch& padded, const float* ref, float tau, float tau_ref, Eigen::Matrix3d& A,
                      Eigen::Vector3d& c, double& rr) {
  GlobalMoments m;
  for (int y = 0; y < kPatchSize; ++y) {
    for (int xx = 0; xx < kPatchSize; ++xx) {
      const PixelSample s = at(padded, xx, y);
      const float r = tau * s.value - tau_ref * ref[y * kPatchSize + xx];
      m.gxx += s.gx * s.gx;
      m.gxy += s.gx * s.gy;
      m.gyy += s.gy * s.gy;
      m.gxI += s.gx * s.value;
      m.gyI += s.gy * s.value;
      m.II += s.value * s.value;
      m.gxr += s.gx * r;
      m.gyr += s.gy * r;
      m.Ir += s.value * r;
      m.rr += r * r;
    }
  }
  A << m.gxx, m.gxy, m.gxI, m.gxy, m.gyy, m.gyI, m.gxI, m.gyI, m.II;
  c << m.gxr, m.gyr, m.Ir;
  rr = m.rr;
}

/// Nuisance columns of pixel (x, y), in this order (sign dropped: it cancels in the Schur complement):
/// gain τ_ref P, offset 1, and the gain's ramps across the patch τ_ref P·dx, τ_ref P·dy.
constexpr int kMaxNuisance = 4;
using Nuisance = Eigen::Matrix<double, kMaxNuisance, 1>;

int nuisance_count(PatchBrightness model) {
  switch (model) {
    case PatchBrightness::kGlobal: return 0;
    case PatchBrightness::kGain: return 1;
    case PatchBrightness::kAffine: return 2;
    case PatchBrightness::kRamp: return 4;
  }
  return 0;
}

/// The same with the per-patch brightness nuisances eliminated (Schur complement), in double: the
/// complement subtracts nearly equal sums.
void nuisance_equations(const PaddedPatch& padded, const float* ref, float tau, float tau_ref,
                        PatchBrightness model, Eigen::Matrix3d& A, Eigen::Vector3d& c, double& rr) {
  // Order of the nuisances: gain, offset, ramp x, ramp y (the first k are used).
  constexpr int kDim = 3 + kMaxNuisance + 1;  // a, n, r
  Eigen::Matrix<double, kDim, kDim> M = Eigen::Matrix<double, kDim, kDim>::Zero();
  Eigen::Matrix<double, kDim, 1> v;
  constexpr double kHalf = 0.5 * (kPatchSize - 1);
  for (int y = 0; y < kPatchSize; ++y) {
    for (int xx = 0; xx < kPatchSize; ++xx) {
      const PixelSample s = at(padded, xx, y);
      const double p = static_cast<double>(tau_ref) * ref[y * kPatchSize + xx];
      v << s.gx, s.gy, s.value, p, 1.0, p * (xx - kHalf) / kHalf, p * (y - kHalf) / kHalf,
          static_cast<double>(tau) * s.value - p;
      M.selfadjointView<Eigen::Upper>().rankUpdate(v);
    }
  }
  M.triangularView<Eigen::StrictlyLower>() = M.transpose();
  const int k = nuisance_count(model);
  const Eigen::Matrix3d Aa = M.topLeftCorner<3, 3>();
  const Eigen::Vector3d ca = M.block<3, 1>(0, kDim - 1);
  const double r2 = M(kDim - 1, kDim - 1);
  Eigen::Matrix<double, kMaxNuisance, kMaxNuisance> N = M.block<kMaxNuisance, kMaxNuisance>(3, 3);
  Eigen::Matrix<double, 3, kMaxNuisance> K = M.block<3, kMaxNuisance>(0, 3);
  Nuisance q = M.block<kMaxNuisance, 1>(3, kDim - 1);
  // Unused nuisances: identity rows, no coupling.
  for (int j = k; j < kMaxNuisance; ++j) {
    N.row(j).setZero();
    N.col(j).setZero();
    N(j, j) = 1.0;
    K.col(j).setZero();
    q(j) = 0.0;
  }
  // A tiny relative ridge keeps a flat reference patch (gain and offset collinear) solvable; it must stay far
  // below the complement's cancellation (Σ r² can exceed the reduced cost by 10⁴).
  N.diagonal().array() *= 1.0 + 1e-12;
  N.diagonal().array() += 1e-12;
  const Eigen::LDLT<Eigen::Matrix<double, kMaxNuisance, kMaxNuisance>> ldlt(N);
  A = Aa - K * ldlt.solve(K.transpose());
  c = ca - K * ldlt.solve(q);
  rr = std::max(r2 - q.dot(ldlt.solve(q)), 0.0);
}

}  // namespace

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
    PaddedPatch padded;
    sample_padded(img, c, padded);
    Eigen::Matrix3d A;
    Eigen::Vector3d b;
    double rr = 0.0;
    if (options.brightness == PatchBrightness::kGlobal) {
      global_equations(padded, ref, tau_f, tau_ref, A, b, rr);
    } else {
      nuisance_equations(padded, ref, tau_f, tau_ref, options.brightness, A, b, rr);
    }
    const Eigen::Matrix<double, 6, 2> Jt = J_pose.transpose();
    eq.HtRinvH.block<6, 6>(lio::kRot, lio::kRot).noalias() += (w * tau * tau) * (Jt * A.topLeftCorner<2, 2>() * J_pose);
    eq.HtRinvz.segment<6>(lio::kRot).noalias() -= (w * tau) * (Jt * b.head<2>());
    if (options.estimate_exposure) {
      const Eigen::Matrix<double, 6, 1> cross = (w * tau) * (Jt * A.block<2, 1>(0, 2));
      eq.HtRinvH.block<6, 1>(lio::kRot, lio::kExp) += cross;
      eq.HtRinvH.block<1, 6>(lio::kExp, lio::kRot) += cross.transpose();
      eq.HtRinvH(lio::kExp, lio::kExp) += w * A(2, 2);
      eq.HtRinvz(lio::kExp) -= w * b(2);
    }
    eq.cost += w * rr;
    eq.count += kPatchArea;
    ++used;
  }
  return used;
}

}  // namespace hylivo::vio
