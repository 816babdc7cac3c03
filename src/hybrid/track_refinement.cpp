#include <hylivo/hybrid/track_refinement.hpp>

#include <array>
#include <cmath>
#include <cstdint>

#include <Eigen/Cholesky>

#include <hylivo/vio/image.hpp>

namespace hylivo::hybrid {

namespace {

constexpr int kMaxHalfWindow = 7;
constexpr int kMaxSamples = (2 * kMaxHalfWindow + 1) * (2 * kMaxHalfWindow + 1);

/// The patch (centre ± half) lies where vio::interpolate_with_gradient() may read.
inline bool inside(const cv::Mat& img, const Eigen::Vector2d& c, int half) {
  return vio::can_sample(img, c.x(), c.y(), half);
}

}  // namespace

bool refine_track(const cv::Mat& previous, const cv::Mat& current, const Eigen::Vector2d& previous_position,
                  Eigen::Vector2d& position, const TrackRefinementOptions& options) {
  const int half = std::min(options.half_window, kMaxHalfWindow);
  if (half < 1 || previous.type() != CV_8UC1 || current.type() != CV_8UC1 || previous.size != current.size) return false;
  if (!previous_position.allFinite() || !position.allFinite() || !inside(previous, previous_position, half)) return false;
  std::array<float, kMaxSamples> t{};
  float t_mean = 0.F;
  int n = 0;
  for (int v = -half; v <= half; ++v) {
    for (int u = -half; u <= half; ++u) {
      t[static_cast<std::size_t>(n)] = vio::interpolate_with_gradient(previous, previous_position.x() + u, previous_position.y() + v).value;
      t_mean += t[static_cast<std::size_t>(n++)];
    }
  }
  t_mean /= static_cast<float>(n);
  // Residual e = I(p + w) - a (T(w) - mean T) - b over the patch; unknowns (dx, dy, a, b).
  Eigen::Vector2d p = position;
  double a = 1.0;
  double b = t_mean;
  bool converged = false;
  double weakest = 0.0;  // smallest eigenvalue of the translation block of H, per pixel
  for (int it = 0; it < options.max_iterations; ++it) {
    if (!inside(current, p, half)) return false;
    Eigen::Matrix4d H = Eigen::Matrix4d::Zero();
    Eigen::Vector4d g = Eigen::Vector4d::Zero();
    int k = 0;
    for (int v = -half; v <= half; ++v) {
      for (int u = -half; u <= half; ++u) {
        const vio::BilinearSample s = vio::interpolate_with_gradient(current, p.x() + u, p.y() + v);
        const double tc = t[static_cast<std::size_t>(k++)] - t_mean;
        const double e = s.value - a * tc - b;
        const Eigen::Vector4d J(s.dx, s.dy, -tc, -1.0);
        H.noalias() += J * J.transpose();
        g.noalias() += J * e;
      }
    }
    const Eigen::Matrix2d Ht = H.topLeftCorner<2, 2>();
    const double half_trace = 0.5 * Ht.trace();
    const double det = Ht(0, 0) * Ht(1, 1) - Ht(0, 1) * Ht(1, 0);
    weakest = (half_trace - std::sqrt(std::max(0.0, half_trace * half_trace - det))) / n;
    const Eigen::LDLT<Eigen::Matrix4d> ldlt(H);
    if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 1e-6 * H.trace())) return false;
    const Eigen::Vector4d d = -ldlt.solve(g);
    if (!d.allFinite()) return false;
    p += d.head<2>();
    a += d(2);
    b += d(3);
    if ((p - position).norm() > options.max_shift_px + 1.0) return false;
    if (d.head<2>().squaredNorm() < 1e-4) {
      converged = true;
      break;
    }
  }
  if (!converged || !inside(current, p, half) || !((p - position).norm() <= options.max_shift_px)) return false;
  if (!(weakest >= options.min_gradient_dn * options.min_gradient_dn)) return false;
  // Zero-mean normalised cross-correlation of the aligned patches.
  double sc = 0.0;
  double s_mean = 0.0;
  std::array<float, kMaxSamples> c{};
  int k = 0;
  for (int v = -half; v <= half; ++v) {
    for (int u = -half; u <= half; ++u) {
      c[static_cast<std::size_t>(k)] = vio::interpolate_with_gradient(current, p.x() + u, p.y() + v).value;
      s_mean += c[static_cast<std::size_t>(k++)];
    }
  }
  s_mean /= n;
  double tt = 0.0;
  double cc = 0.0;
  for (int i = 0; i < n; ++i) {
    const double tc = t[static_cast<std::size_t>(i)] - t_mean;
    const double ci = c[static_cast<std::size_t>(i)] - s_mean;
    sc += tc * ci;
    tt += tc * tc;
    cc += ci * ci;
  }
  if (!(tt > 0.0 && cc > 0.0) || !(sc / std::sqrt(tt * cc) >= options.min_zncc)) return false;
  position = p;
  return true;
}

}  // namespace hylivo::hybrid
