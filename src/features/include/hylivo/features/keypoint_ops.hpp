#pragma once
// Small numeric helpers of the post-processing of the learned extractors.
#include <opencv2/core/types.hpp>

#include <hylivo/features/features.hpp>

namespace hylivo::features {

/// Bilinear sample of a channel-major map [channels][h][w] at continuous
/// (u, v) (cell centres at integers), taps outside the map count as zero
/// (grid_sample, padding zeros).
void bilinear_sample_chw(const float* map, int channels, int h, int w, float u, float v, float* out);

/// Bicubic sample (cubic convolution, a = -0.75, 4 x 4 taps, zeros outside) of a
/// pixel-major map [h][w][channels] at (u, v), as grid_sample(mode='bicubic').
void bicubic_sample_hwc(const float* map, int channels, int h, int w, float u, float v, float* out);

/// Divides by max(L2 norm, min_norm) (min_norm 0: plain division).
void l2_normalise(float* v, int n, float min_norm);

/// Scales keypoints from out.image_size to `image_size` (x * W_image / W_input)
/// and sets out.image_size; no-op when equal.
void scale_keypoints(Features& out, cv::Size image_size);

}  // namespace hylivo::features
