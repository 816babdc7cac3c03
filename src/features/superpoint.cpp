#include <hylivo/features/superpoint.hpp>

#include <algorithm>
#include <cmath>

#include <hylivo/common/error.hpp>
#include <hylivo/features/image_input.hpp>
#include <hylivo/features/keypoint_ops.hpp>

namespace hylivo::features {

namespace {

constexpr int kCell = 8;
constexpr int kLogits = 65;

/// Step 1-2: softmax (no max subtraction, +1e-5 as the reference), dustbin dropped, depth-to-space.
void heatmap(const SuperPointDense& d, std::vector<float>& heat) {
  const int w = d.wc * kCell;
  const std::size_t plane = static_cast<std::size_t>(d.hc) * static_cast<std::size_t>(d.wc);
  heat.resize(plane * kCell * kCell);
  float e[kLogits];
  for (int cy = 0; cy < d.hc; ++cy) {
    for (int cx = 0; cx < d.wc; ++cx) {
      const std::size_t cell = static_cast<std::size_t>(cy) * static_cast<std::size_t>(d.wc) + static_cast<std::size_t>(cx);
      float sum = 0.F;
      for (int c = 0; c < kLogits; ++c) {
        e[c] = std::exp(d.semi[static_cast<std::size_t>(c) * plane + cell]);
        sum += e[c];
      }
      const float denom = sum + 1e-5F;
      for (int c = 0; c < kLogits - 1; ++c) {
        const int y = cy * kCell + c / kCell;
        const int x = cx * kCell + c % kCell;
        heat[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)] = e[c] / denom;
      }
    }
  }
}

/// Steps 3-5: candidates >= threshold, greedy grid NMS; `order` ends with the kept
/// pixel indices sorted by confidence (ties: row-major order).
void grid_nms(const std::vector<float>& heat, int w, int h, const SuperPointConfig& cfg, SuperPointScratch& s) {
  const auto threshold = static_cast<float>(cfg.threshold);
  s.order.clear();
  for (std::size_t i = 0; i < heat.size(); ++i) {
    if (heat[i] >= threshold) s.order.push_back(static_cast<std::int32_t>(i));
  }
  const auto by_score = [&heat](std::int32_t a, std::int32_t b) {
    const float sa = heat[static_cast<std::size_t>(a)];
    const float sb = heat[static_cast<std::size_t>(b)];
    return sa != sb ? sa > sb : a < b;
  };
  std::sort(s.order.begin(), s.order.end(), by_score);
  const int r = cfg.nms_radius;
  const int gw = w + 2 * r;
  s.grid.assign(static_cast<std::size_t>(gw) * static_cast<std::size_t>(h + 2 * r), 0);
  const auto at = [&](int x, int y) -> std::int8_t& {
    return s.grid[static_cast<std::size_t>(y + r) * static_cast<std::size_t>(gw) + static_cast<std::size_t>(x + r)];
  };
  for (const std::int32_t i : s.order) at(i % w, i / w) = 1;
  std::size_t kept = 0;
  for (const std::int32_t i : s.order) {
    const int x = i % w;
    const int y = i / w;
    if (at(x, y) != 1) continue;
    for (int dy = -r; dy <= r; ++dy) {
      for (int dx = -r; dx <= r; ++dx) at(x + dx, y + dy) = 0;
    }
    at(x, y) = -1;
    s.order[kept++] = i;  // kept points stay in confidence order
  }
  s.order.resize(kept);
}

/// Step 7: bilinear sample (grid_sample, align_corners=False) + L2 normalisation.
void sample_descriptor(const SuperPointDense& d, int w, int h, float x, float y, float* out) {
  const auto gx = static_cast<float>(static_cast<double>(x) / (w / 2.0) - 1.0);
  const auto gy = static_cast<float>(static_cast<double>(y) / (h / 2.0) - 1.0);
  const float u = ((gx + 1.F) * static_cast<float>(d.wc) - 1.F) / 2.F;
  const float v = ((gy + 1.F) * static_cast<float>(d.hc) - 1.F) / 2.F;
  bilinear_sample_chw(d.desc, d.channels, d.hc, d.wc, u, v, out);
  l2_normalise(out, d.channels, 0.F);
}

}  // namespace

void superpoint_postprocess(const SuperPointDense& dense, const SuperPointConfig& config, SuperPointScratch& scratch,
                            Features& out) {
  const int w = dense.wc * kCell;
  const int h = dense.hc * kCell;
  heatmap(dense, scratch.heat);
  grid_nms(scratch.heat, w, h, config, scratch);
  const int b = config.border;
  out.keypoints.clear();
  for (const std::int32_t i : scratch.order) {
    const int x = i % w;
    const int y = i / w;
    if (x < b || x >= w - b || y < b || y >= h - b) continue;
    out.keypoints.push_back(
        Keypoint{static_cast<float>(x), static_cast<float>(y), scratch.heat[static_cast<std::size_t>(i)]});
    if (config.top_k > 0 && static_cast<int>(out.keypoints.size()) == config.top_k) break;
  }
  out.descriptors.create(static_cast<int>(out.keypoints.size()), dense.channels, CV_32F);
  for (std::size_t k = 0; k < out.keypoints.size(); ++k) {
    sample_descriptor(dense, w, h, out.keypoints[k].x, out.keypoints[k].y,
                      out.descriptors.ptr<float>(static_cast<int>(k)));
  }
  out.image_size = cv::Size(w, h);
}

SuperPointExtractor::SuperPointExtractor(const std::filesystem::path& onnx, const FeaturesConfig& config)
    : config_(config.superpoint), model_(onnx, config.threads, {"semi", "desc"}) {
  const SuperPointConfig& c = config_;
  if (c.input_width <= 0 || c.input_height <= 0 || c.input_width % kCell != 0 || c.input_height % kCell != 0) {
    fail(ErrorCode::kConfig, "features.superpoint.input_width/height must be positive multiples of 8, got {}x{}",
         c.input_width, c.input_height);
  }
  if (c.threshold <= 0.0 || c.nms_radius < 0 || c.border < 0 || c.top_k < 0) {
    fail(ErrorCode::kConfig,
         "features.superpoint: need threshold > 0, nms_radius >= 0, border >= 0, top_k >= 0 (0: all)");
  }
  const int size[4] = {1, 1, c.input_height, c.input_width};
  blob_.create(4, size, CV_32F);
}

void SuperPointExtractor::extract(const cv::Mat& image, Features& out) {
  const cv::Size input(config_.input_width, config_.input_height);
  to_gray(image, gray_);
  plane_ = cv::Mat(input, CV_32F, blob_.ptr<float>());  // the blob's only plane
  to_unit_plane(gray_, input, resized_, plane_);
  model_.forward(blob_, outputs_);
  const SuperPointDense d = dense();
  superpoint_postprocess(d, config_, scratch_, out);
  scale_keypoints(out, image.size());
}

SuperPointDense SuperPointExtractor::dense() const {
  const int hc = config_.input_height / kCell;
  const int wc = config_.input_width / kCell;
  check_blob(outputs_.at(0), kLogits, hc, wc, "SuperPoint semi");
  const int channels = outputs_.at(1).dims == 4 ? outputs_.at(1).size[1] : 0;
  check_blob(outputs_.at(1), channels, hc, wc, "SuperPoint desc");
  return SuperPointDense{outputs_[0].ptr<float>(), outputs_[1].ptr<float>(), hc, wc, channels};
}

}  // namespace hylivo::features
