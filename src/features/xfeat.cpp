#include <hylivo/features/xfeat.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>

#include <opencv2/imgproc.hpp>

#include <hylivo/common/error.hpp>
#include <hylivo/features/keypoint_ops.hpp>

namespace hylivo::features {

namespace {

constexpr int kCell = 8;
constexpr int kLogits = 65;

/// Step 1: unit descriptors, transposed to pixel-major for the bicubic taps.
void unit_feats(const XFeatDense& d, std::vector<float>& out) {
  const std::size_t plane = static_cast<std::size_t>(d.hc) * static_cast<std::size_t>(d.wc);
  const auto ch = static_cast<std::size_t>(d.channels);
  out.resize(plane * ch);
  for (std::size_t p = 0; p < plane; ++p) {
    float* v = out.data() + p * ch;
    for (std::size_t c = 0; c < ch; ++c) v[c] = d.feats[c * plane + p];
    l2_normalise(v, d.channels, 1e-12F);
  }
}

/// Step 2: max-subtracted softmax over 65, dustbin dropped, depth-to-space.
/// Vectorised over cells: `logits` is viewed as a 65 x (hc * wc) matrix.
void keypoint_heatmap(const XFeatDense& d, XFeatScratch& s) {
  const int plane = d.hc * d.wc;
  const cv::Mat logits(kLogits, plane, CV_32F, const_cast<float*>(d.keypoints));
  cv::reduce(logits, s.cell_max, 0, cv::REDUCE_MAX);
  cv::repeat(s.cell_max, kLogits, 1, s.repeated);
  cv::subtract(logits, s.repeated, s.softmax);
  cv::exp(s.softmax, s.softmax);
  cv::reduce(s.softmax, s.cell_sum, 0, cv::REDUCE_SUM);
  s.heat.create(d.hc * kCell, d.wc * kCell, CV_32F);
  const float* sum = s.cell_sum.ptr<float>();
  for (int c = 0; c < kLogits - 1; ++c) {
    const float* e = s.softmax.ptr<float>(c);
    const int dy = c / kCell;
    const int dx = c % kCell;
    for (int cy = 0; cy < d.hc; ++cy) {
      float* row = s.heat.ptr<float>(cy * kCell + dy) + dx;
      const int base = cy * d.wc;
      for (int cx = 0; cx < d.wc; ++cx) row[cx * kCell] = e[base + cx] / sum[base + cx];
    }
  }
}

/// grid_sample(align_corners=False) source coordinate of pixel x in a map of
/// `size` cells for an image of `image_size` pixels (xfeat's normgrid uses W-1).
float source_coordinate(float x, int image_size, int size) {
  const float g = 2.F * (x / static_cast<float>(image_size - 1)) - 1.F;
  return (g + 1.F) * (static_cast<float>(size) / 2.F) - 0.5F;
}

/// Bilinear lookup of one plane with zero padding.
float bilinear_plane(const float* map, int h, int w, float u, float v) {
  float value = 0.F;
  bilinear_sample_chw(map, 1, h, w, u, v, &value);
  return value;
}

/// Steps 3-5: 5 x 5 NMS + threshold (row-major), score = nearest(heat) * bilinear(reliability).
void candidates_and_scores(const XFeatDense& d, const XFeatConfig& cfg, XFeatScratch& s) {
  const int w = s.heat.cols;
  const int h = s.heat.rows;
  cv::dilate(s.heat, s.local_max, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(5, 5)));
  cv::compare(s.heat, cfg.threshold, s.above, cv::CMP_GT);
  cv::compare(s.heat, s.local_max, s.is_max, cv::CMP_EQ);
  cv::bitwise_and(s.above, s.is_max, s.is_max);
  s.points.clear();
  if (cv::countNonZero(s.is_max) > 0) cv::findNonZero(s.is_max, s.points);  // row-major order
  s.candidates.clear();
  s.scores.clear();
  for (const cv::Point& pt : s.points) {
    const auto fx = static_cast<float>(pt.x);
    const auto fy = static_cast<float>(pt.y);
    const auto nx = static_cast<int>(std::nearbyint(source_coordinate(fx, w, w)));
    const auto ny = static_cast<int>(std::nearbyint(source_coordinate(fy, h, h)));
    const float k = (nx >= 0 && nx < w && ny >= 0 && ny < h) ? s.heat.at<float>(ny, nx) : 0.F;
    const float r = bilinear_plane(d.heatmap, d.hc, d.wc, source_coordinate(fx, w, d.wc), source_coordinate(fy, h, d.hc));
    s.candidates.push_back(pt.y * w + pt.x);
    s.scores.push_back((pt.x == 0 && pt.y == 0) ? -1.F : k * r);
  }
}

}  // namespace

void xfeat_postprocess(const XFeatDense& dense, const XFeatConfig& config, XFeatScratch& s, Features& out) {
  unit_feats(dense, s.unit_feats);
  keypoint_heatmap(dense, s);
  candidates_and_scores(dense, config, s);
  const int w = s.heat.cols;
  const int h = s.heat.rows;
  // Step 6: best top_k by score (ties: row-major order), then drop scores <= 0.
  s.order.resize(s.candidates.size());
  for (std::size_t i = 0; i < s.order.size(); ++i) s.order[i] = static_cast<std::int32_t>(i);
  const auto by_score = [&s](std::int32_t a, std::int32_t b) {
    const float sa = s.scores[static_cast<std::size_t>(a)];
    const float sb = s.scores[static_cast<std::size_t>(b)];
    return sa != sb ? sa > sb : a < b;
  };
  const std::size_t keep = std::min(s.order.size(), static_cast<std::size_t>(std::max(config.top_k, 0)));
  std::partial_sort(s.order.begin(), s.order.begin() + static_cast<std::ptrdiff_t>(keep), s.order.end(), by_score);
  s.order.resize(keep);
  while (!s.order.empty() && !(s.scores[static_cast<std::size_t>(s.order.back())] > 0.F)) s.order.pop_back();
  // Steps 7-8: bicubic descriptors of the unit feature map, normalised.
  out.keypoints.resize(s.order.size());
  out.descriptors.create(static_cast<int>(s.order.size()), dense.channels, CV_32F);
  for (std::size_t k = 0; k < s.order.size(); ++k) {
    const auto i = static_cast<std::size_t>(s.order[k]);
    const int x = s.candidates[i] % w;
    const int y = s.candidates[i] / w;
    const auto fx = static_cast<float>(x);
    const auto fy = static_cast<float>(y);
    out.keypoints[k] = Keypoint{fx, fy, s.scores[i]};
    float* desc = out.descriptors.ptr<float>(static_cast<int>(k));
    bicubic_sample_hwc(s.unit_feats.data(), dense.channels, dense.hc, dense.wc, source_coordinate(fx, w, dense.wc),
                       source_coordinate(fy, h, dense.hc), desc);
    l2_normalise(desc, dense.channels, 1e-12F);
  }
  out.image_size = cv::Size(w, h);
}

XFeatExtractor::XFeatExtractor(const std::filesystem::path& onnx, const FeaturesConfig& config)
    : config_(config.xfeat) {
  if (config_.threshold < 0.0 || config_.top_k <= 0) {
    fail(ErrorCode::kConfig, "features.xfeat: need threshold >= 0 and top_k > 0, got {} and {}", config_.threshold,
         config_.top_k);
  }
  if (config_.backend == "native") {
    net_ = std::make_unique<XFeatNet>(onnx, config.threads);
    grey_.create(kHeight, kWidth, CV_32F);
  } else if (config_.backend == "opencv") {
    model_ = std::make_unique<DnnModel>(onnx, config.threads, std::vector<std::string>{"feats", "keypoints", "heatmap"});
  } else {
    fail(ErrorCode::kConfig, "features.xfeat.backend: '{}' is not native or opencv", config_.backend);
  }
  const int size[4] = {1, 3, kHeight, kWidth};
  blob_.create(4, size, CV_32F);
  for (int c = 0; c < 3; ++c) channels_.emplace_back(kHeight, kWidth, CV_32F, blob_.ptr<float>(0, c));
}

void XFeatExtractor::fill_input(const cv::Mat& image) {
  if (image.empty() || image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3)) {
    fail(ErrorCode::kBadData, "xfeat needs a non-empty CV_8UC1 or CV_8UC3 (BGR) image");
  }
  const cv::Size input(kWidth, kHeight);
  const cv::Mat* source = &image;
  if (image.size() != input) {
    const bool shrink = image.cols > kWidth || image.rows > kHeight;
    cv::resize(image, resized_, input, 0, 0, shrink ? cv::INTER_AREA : cv::INTER_LINEAR);
    source = &resized_;
  }
  constexpr double kUnit = 1.0 / 255.0;
  if (source->channels() == 1) {
    source->convertTo(channels_[0], CV_32F, kUnit);
    channels_[0].copyTo(channels_[1]);
    channels_[0].copyTo(channels_[2]);
    return;
  }
  // BGR -> planes R, G, B (the network averages them).
  const int from_to[] = {2, 0, 1, 1, 0, 2};
  for (cv::Mat& p : planes8_) p.create(input, CV_8U);
  cv::mixChannels(source, 1, planes8_.data(), 3, from_to, 3);
  for (std::size_t c = 0; c < 3; ++c) planes8_[c].convertTo(channels_[c], CV_32F, kUnit);
}

void XFeatExtractor::extract(const cv::Mat& image, Features& out) {
  fill_input(image);
  if (net_) {
    // The graph's ReduceMean over the three planes.
    const auto* r = channels_[0].ptr<float>();
    const auto* g = channels_[1].ptr<float>();
    const auto* b = channels_[2].ptr<float>();
    auto* grey = grey_.ptr<float>();
    for (int i = 0; i < kWidth * kHeight; ++i) grey[i] = (r[i] + g[i] + b[i]) / 3.F;
    net_->forward(grey);
  } else {
    model_->forward(blob_, outputs_);
  }
  xfeat_postprocess(dense(), config_, scratch_, out);
  scale_keypoints(out, image.size());
}

XFeatDense XFeatExtractor::dense() const {
  constexpr int hc = kHeight / kCell;
  constexpr int wc = kWidth / kCell;
  if (net_) return XFeatDense{net_->feats(), net_->keypoints(), net_->heatmap(), hc, wc, 64};
  check_blob(outputs_.at(0), 64, hc, wc, "XFeat feats");
  check_blob(outputs_.at(1), kLogits, hc, wc, "XFeat keypoints");
  check_blob(outputs_.at(2), 1, hc, wc, "XFeat heatmap");
  return XFeatDense{outputs_[0].ptr<float>(), outputs_[1].ptr<float>(), outputs_[2].ptr<float>(), hc, wc, 64};
}

}  // namespace hylivo::features
