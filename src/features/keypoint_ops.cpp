#include <hylivo/features/keypoint_ops.hpp>

#include <cmath>

namespace hylivo::features {

void bilinear_sample_chw(const float* map, int channels, int h, int w, float u, float v, float* out) {
  const int x0 = static_cast<int>(std::floor(u));
  const int y0 = static_cast<int>(std::floor(v));
  const float fx = u - static_cast<float>(x0);
  const float fy = v - static_cast<float>(y0);
  const int xs[2] = {x0, x0 + 1};
  const int ys[2] = {y0, y0 + 1};
  const float wx[2] = {1.F - fx, fx};
  const float wy[2] = {1.F - fy, fy};
  for (int c = 0; c < channels; ++c) out[c] = 0.F;
  const std::size_t plane = static_cast<std::size_t>(h) * static_cast<std::size_t>(w);
  for (int j = 0; j < 2; ++j) {
    if (ys[j] < 0 || ys[j] >= h) continue;
    for (int i = 0; i < 2; ++i) {
      if (xs[i] < 0 || xs[i] >= w) continue;
      const float weight = wx[i] * wy[j];
      const float* p = map + static_cast<std::size_t>(ys[j]) * static_cast<std::size_t>(w) + static_cast<std::size_t>(xs[i]);
      for (int c = 0; c < channels; ++c) out[c] += weight * p[static_cast<std::size_t>(c) * plane];
    }
  }
}

namespace {

/// Cubic convolution weights (Keys, a = -0.75) for taps at t+1, t, 1-t, 2-t (PyTorch's get_cubic_upsample_coefficients).
void cubic_weights(float t, float (&k)[4]) {
  constexpr float a = -0.75F;
  const auto near = [](float x) { return ((a + 2.F) * x - (a + 3.F)) * x * x + 1.F; };
  const auto far = [](float x) { return ((a * x - 5.F * a) * x + 8.F * a) * x - 4.F * a; };
  k[0] = far(t + 1.F);
  k[1] = near(t);
  k[2] = near(1.F - t);
  k[3] = far(2.F - t);
}

}  // namespace

void bicubic_sample_hwc(const float* map, int channels, int h, int w, float u, float v, float* out) {
  const float fx0 = std::floor(u);
  const float fy0 = std::floor(v);
  float kx[4];
  float ky[4];
  cubic_weights(u - fx0, kx);
  cubic_weights(v - fy0, ky);
  const int x0 = static_cast<int>(fx0) - 1;
  const int y0 = static_cast<int>(fy0) - 1;
  for (int c = 0; c < channels; ++c) out[c] = 0.F;
  for (int j = 0; j < 4; ++j) {
    const int y = y0 + j;
    if (y < 0 || y >= h) continue;
    for (int i = 0; i < 4; ++i) {
      const int x = x0 + i;
      if (x < 0 || x >= w) continue;
      const float weight = kx[i] * ky[j];
      const float* p = map + (static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)) *
                                 static_cast<std::size_t>(channels);
      for (int c = 0; c < channels; ++c) out[c] += weight * p[c];
    }
  }
}

void l2_normalise(float* v, int n, float min_norm) {
  float sum = 0.F;
  for (int i = 0; i < n; ++i) sum += v[i] * v[i];
  float norm = std::sqrt(sum);
  if (norm < min_norm) norm = min_norm;
  if (norm == 0.F) return;
  for (int i = 0; i < n; ++i) v[i] /= norm;
}

void scale_keypoints(Features& out, cv::Size image_size) {
  if (out.image_size == image_size) return;
  const float sx = static_cast<float>(image_size.width) / static_cast<float>(out.image_size.width);
  const float sy = static_cast<float>(image_size.height) / static_cast<float>(out.image_size.height);
  for (Keypoint& k : out.keypoints) {
    k.x *= sx;
    k.y *= sy;
  }
  out.image_size = image_size;
}

}  // namespace hylivo::features
