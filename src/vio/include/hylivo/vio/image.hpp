#pragma once
// Image helpers of the sparse-direct update: a 4-level pyramid (cv::pyrDown,
// so that pixel u at level 0 is u / 2^l at level l), bilinear sampling,
// Shi-Tomasi corner score and normalised cross-correlation of patches.
#include <array>
#include <cstdint>
#include <vector>

#include <opencv2/core/mat.hpp>

namespace hylivo::vio {

constexpr int kPatchSize = 8;                          ///< patch edge (pixels)
constexpr int kPatchArea = kPatchSize * kPatchSize;    ///< pixels per patch
constexpr int kMaxLevels = 4;                          ///< pyramid levels used by the update
constexpr double kPatchHalf = 0.5 * (kPatchSize - 1);  ///< patch pixel x ↔ offset x − 3.5

/// Offset of patch pixel i (0..kPatchSize−1) from the patch centre.
constexpr double patch_offset(int i) { return static_cast<double>(i) - kPatchHalf; }

/// Photometric calibration of radial vignetting: the camera records a
/// surface at pixel (u, v) V(ρ) = 1 + k1 ρ² + k2 ρ⁴ + k3 ρ⁶ times as bright
/// as at the principal point, ρ² = ((u − cx)² + (v − cy)²) / (cx² + cy²)
/// (ρ = 1 at pixel (0, 0)). apply() divides it out, so that a patch keeps its
/// brightness wherever in the image it is seen (the sparse-direct residual
/// assumes so; uncorrected, the inverse exposure drifts with where the
/// patches sit). The centre keeps its values; the corners brighten, and
/// clip at 255 where V · 255 is exceeded.
class Vignetting {
 public:
  Vignetting() = default;
  /// No coefficients: disabled. Throws (kConfig) on more than 3, or a V
  /// that is not in [0.1, 1.5] somewhere in the image.
  Vignetting(const std::vector<double>& k, int width, int height, double cx, double cy);
  [[nodiscard]] bool enabled() const { return !gain_.empty(); }
  /// out = in / V, in 8-bit mono of the size given at construction.
  void apply(const cv::Mat& in, cv::Mat& out) const;

 private:
  int width_ = 0, height_ = 0;
  std::vector<std::uint16_t> gain_;  ///< 1/V in Q12 fixed point (exact enough: 1/4096)
};

/// Local illumination normalisation of level 0 (`vio.illumination_window_px`): every pixel becomes
/// level · I / (mean of I over a window×window box + floor · mean of the image + 0.5). What varies slowly
/// across the image (a lamp's cone, light falling off with distance, a shadow's edge, a light switch, the
/// exposure) is divided out; the texture relative to its surroundings stays. window 0: off.
struct LocalNormalisation {
  int window = 0;        ///< box edge (pixels); 0 = off, else ≥ 3
  double level = 128.0;  ///< grey level of a pixel as bright as its surroundings (a well exposed raw image's
                         ///< contrast; 2x its surroundings saturates)
  double floor = 0.02;   ///< fraction of the image mean added to the local mean (a black region is not
                         ///< amplified into noise)
};

class ImagePyramid {
 public:
  /// Builds the levels from an 8-bit mono image (copied into reused buffers; with an enabled
  /// `vignetting`, divided by it on the way into level 0, then normalised by `normalise`), the coarser
  /// levels by cv::pyrDown of the result.
  void build(const cv::Mat& gray, int levels, const Vignetting* vignetting = nullptr,
             const LocalNormalisation& normalise = {});
  [[nodiscard]] const cv::Mat& level(int l) const { return levels_[static_cast<std::size_t>(l)]; }
  [[nodiscard]] int levels() const { return count_; }

 private:
  void normalise_level0(const LocalNormalisation& n);

  std::array<cv::Mat, kMaxLevels> levels_;
  cv::Mat mean_;  ///< normalise_level0() scratch: the box mean (float)
  int count_ = 0;
};

/// Bilinear intensity at (x, y); the caller guarantees 0 ≤ x < cols−1, 0 ≤ y < rows−1.
inline float interpolate(const cv::Mat& img, double x, double y) {
  const int ix = static_cast<int>(x);
  const int iy = static_cast<int>(y);
  const auto ax = static_cast<float>(x - ix);
  const auto ay = static_cast<float>(y - iy);
  const auto step = static_cast<std::size_t>(img.step[0]);
  const std::uint8_t* p = img.data + static_cast<std::size_t>(iy) * step + static_cast<std::size_t>(ix);
  const float top = (1.F - ax) * static_cast<float>(p[0]) + ax * static_cast<float>(p[1]);
  const float bottom = (1.F - ax) * static_cast<float>(p[step]) + ax * static_cast<float>(p[step + 1]);
  return (1.F - ay) * top + ay * bottom;
}

/// Bilinear intensity and its derivatives along x and y at (x, y); the same bounds as interpolate().
struct BilinearSample {
  float value, dx, dy;
};
inline BilinearSample interpolate_with_gradient(const cv::Mat& img, double x, double y) {
  const int ix = static_cast<int>(x);
  const int iy = static_cast<int>(y);
  const auto ax = static_cast<float>(x - ix);
  const auto ay = static_cast<float>(y - iy);
  const auto step = static_cast<std::size_t>(img.step[0]);
  const std::uint8_t* p = img.data + static_cast<std::size_t>(iy) * step + static_cast<std::size_t>(ix);
  const auto p00 = static_cast<float>(p[0]);
  const auto p01 = static_cast<float>(p[1]);
  const auto p10 = static_cast<float>(p[step]);
  const auto p11 = static_cast<float>(p[step + 1]);
  const float top = p00 + ax * (p01 - p00);
  const float bottom = p10 + ax * (p11 - p10);
  return {top + ay * (bottom - top), (1.F - ay) * (p01 - p00) + ay * (p11 - p10), bottom - top};
}

/// True when (x, y) ± margin can be sampled bilinearly.
inline bool can_sample(const cv::Mat& img, double x, double y, double margin) {
  return x - margin >= 0.0 && y - margin >= 0.0 && x + margin < img.cols - 1.0 &&
         y + margin < img.rows - 1.0;
}

/// Shi-Tomasi score (smaller eigenvalue of the gradient structure tensor,
/// averaged over the 8x8 window centred at integer pixel (u, v)); 0 near borders.
float shi_tomasi_score(const cv::Mat& img, int u, int v);

/// Zero-mean normalised cross-correlation of two patches of n floats.
float ncc(const float* a, const float* b, int n);

}  // namespace hylivo::vio
