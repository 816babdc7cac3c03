// LightGlue forward pass (cvg/LightGlue `LightGlue._forward`).
#include <hylivo/glue/lightglue.hpp>

#include <cmath>

#include <hylivo/common/error.hpp>

namespace hylivo::glue {

namespace {

// Rotary embedding on every head of t [N, H*d]: pairs (2i, 2i+1) turn by angle p_i.
void apply_rotary(MRef t, const CRef& cos, const CRef& sin, int heads, int head_dim) {
  const int pairs = head_dim / 2;
  for (Eigen::Index r = 0; r < t.rows(); ++r) {
    float* row = t.row(r).data();
    for (int h = 0; h < heads; ++h) {
      float* x = row + static_cast<std::ptrdiff_t>(h) * head_dim;
      for (int i = 0; i < pairs; ++i) {
        const float c = cos(r, i);
        const float s = sin(r, i);
        const float even = x[2 * i];
        const float odd = x[2 * i + 1];
        x[2 * i] = even * c - odd * s;
        x[2 * i + 1] = odd * c + even * s;
      }
    }
  }
}

// Compacts the rows of m listed in `keep` (ascending) to the top.
void keep_rows(MRef m, const std::vector<int>& keep) {
  for (std::size_t j = 0; j < keep.size(); ++j) {
    if (static_cast<int>(j) != keep[j]) m.row(static_cast<Eigen::Index>(j)) = m.row(keep[j]);
  }
}

}  // namespace

LightGlue::LightGlue(LightGlueWeights weights, LightGlueOptions options)
    : weights_(std::move(weights)), options_(options) {
  if (weights_.input_proj) prepare_linear(*weights_.input_proj);
  for (LightGlueLayerWeights& l : weights_.layers) {
    for (Linear* p : {&l.self_qkv, &l.self_out, &l.self_ffn.in, &l.self_ffn.out, &l.cross_qk, &l.cross_v,
                      &l.cross_out, &l.cross_ffn.in, &l.cross_ffn.out}) {
      prepare_linear(*p);
    }
  }
  for (auto& a : weights_.assignment) {
    if (a) prepare_linear(a->final_proj);
  }
}

void LightGlue::prepare(const GlueImage& image, int index) {
  const Eigen::Index n = image.keypoints.rows();
  if (image.keypoints.cols() != 2 || image.descriptors.rows() != n ||
      image.descriptors.cols() != weights_.input_dim) {
    fail(ErrorCode::kBadData, "LightGlue: image {} has {}x{} keypoints and {}x{} descriptors; expected N x 2 and "
         "N x {} (wrong extractor for this matcher?)", index, n, image.keypoints.cols(), image.descriptors.rows(),
         image.descriptors.cols(), weights_.input_dim);
  }
  if (!(image.width > 0.F && image.height > 0.F)) {
    fail(ErrorCode::kBadData, "LightGlue: image {} has size {}x{}; set Features::image_size", index, image.width,
         image.height);
  }
  if (!image.keypoints.allFinite() || !image.descriptors.allFinite()) {
    fail(ErrorCode::kBadData, "LightGlue: image {} has NaN or infinite keypoints or descriptors", index);
  }
  Image& img = images_[index];
  img.count = n;
  const int d = weights_.dim;
  MapRM x = img.x.view(n, d);
  if (weights_.input_proj) {
    linear(*weights_.input_proj, image.descriptors, x);
  } else {
    x = image.descriptors;
  }
  // normalize_keypoints: (k - size/2) / (max(W, H)/2); then p = kn Wr^T.
  const float scale = std::max(image.width, image.height) / 2.F;
  const int pairs = weights_.head_dim / 2;
  MapRM cos = img.cos.view(n, pairs);
  MapRM sin = img.sin.view(n, pairs);
  for (Eigen::Index r = 0; r < n; ++r) {
    const float kx = (image.keypoints(r, 0) - image.width / 2.F) / scale;
    const float ky = (image.keypoints(r, 1) - image.height / 2.F) / scale;
    for (int i = 0; i < pairs; ++i) {
      const float p = kx * weights_.posenc(i, 0) + ky * weights_.posenc(i, 1);
      cos(r, i) = std::cos(p);
      sin(r, i) = std::sin(p);
    }
  }
  img.index.resize(static_cast<std::size_t>(n));
  for (Eigen::Index r = 0; r < n; ++r) img.index[r] = static_cast<int>(r);
  img.prune.assign(static_cast<std::size_t>(n), 1);
  img.has_token = false;
}

void LightGlue::ffn_residual(const FfnWeights& ffn, int index) {
  Image& img = images_[index];
  const Eigen::Index n = img.count;
  const int d = weights_.dim;
  MapRM x = img.x.view(n, d);
  MapRM cat = img.cat.view(n, 2 * d);  // right half holds the message already
  cat.leftCols(d) = x;
  MapRM hidden = img.hidden.view(n, 2 * d);
  linear(ffn.in, cat, hidden);
  layer_norm_rows(hidden, ffn.norm, 1e-5F);
  gelu_erf(hidden);
  MapRM delta = img.projected.view(n, d);
  linear(ffn.out, hidden, delta);
  x += delta;
}

void LightGlue::self_block(const LightGlueLayerWeights& layer, int index) {
  Image& img = images_[index];
  const Eigen::Index n = img.count;
  const int d = weights_.dim;
  const int pairs = weights_.head_dim / 2;
  MapRM qkv = qkv_.view(n, 3 * d);
  linear(layer.self_qkv, img.x.view(n, d), qkv);
  const MapRM cos = img.cos.view(n, pairs);
  const MapRM sin = img.sin.view(n, pairs);
  apply_rotary(qkv.leftCols(d), cos, sin, weights_.heads, weights_.head_dim);
  apply_rotary(qkv.middleCols(d, d), cos, sin, weights_.heads, weights_.head_dim);
  MapRM context = img.context.view(n, d);
  attention_.run(qkv.leftCols(d), qkv.middleCols(d, d), qkv.rightCols(d), weights_.heads,
                 1.F / std::sqrt(static_cast<float>(weights_.head_dim)), context);
  linear(layer.self_out, context, img.cat.view(n, 2 * d).rightCols(d));
  ffn_residual(layer.self_ffn, index);
}

void LightGlue::cross_block(const LightGlueLayerWeights& layer) {
  const int d = weights_.dim;
  for (Image& img : images_) {
    linear(layer.cross_qk, img.x.view(img.count, d), img.a.view(img.count, d));
    linear(layer.cross_v, img.x.view(img.count, d), img.v.view(img.count, d));
  }
  const float scale = 1.F / std::sqrt(static_cast<float>(weights_.head_dim));
  for (int i = 0; i < 2; ++i) {
    Image& self = images_[i];
    Image& other = images_[1 - i];
    attention_.run(self.a.view(self.count, d), other.a.view(other.count, d), other.v.view(other.count, d),
                   weights_.heads, scale, self.context.view(self.count, d));
  }
  for (int i = 0; i < 2; ++i) {
    Image& img = images_[i];
    linear(layer.cross_out, img.context.view(img.count, d), img.cat.view(img.count, 2 * d).rightCols(d));
    ffn_residual(layer.cross_ffn, i);
  }
}

void LightGlue::token_confidence(const Linear& token, int index) {
  Image& img = images_[index];
  auto c = img.token.vec(img.count);
  const MapRM x = img.x.view(img.count, weights_.dim);
  for (Eigen::Index r = 0; r < img.count; ++r) c(r) = sigmoid(x.row(r).dot(token.weight.row(0)) + token.bias(0));
  img.has_token = true;
}

bool LightGlue::should_stop(int layer, Eigen::Index total_points) {
  const float threshold = weights_.confidence_thresholds[layer];
  Eigen::Index unconfident = 0;
  for (Image& img : images_) unconfident += (img.token.vec(img.count).array() < threshold).count();
  const float ratio = 1.F - static_cast<float>(unconfident) / static_cast<float>(total_points);
  return ratio > options_.depth_confidence;
}

void LightGlue::prune(int layer, int index) {
  Image& img = images_[index];
  const Linear& matchability = weights_.assignment[layer]->matchability;
  const float threshold = weights_.confidence_thresholds[layer];
  const MapRM x = img.x.view(img.count, weights_.dim);
  std::vector<int>& keep = img.index;  // rewritten in place: original indices of the kept points
  auto token = img.token.vec(img.count);
  int kept = 0;
  const int pairs = weights_.head_dim / 2;
  MapRM cos = img.cos.view(img.count, pairs);
  MapRM sin = img.sin.view(img.count, pairs);
  std::vector<int>& rows = scratch_rows_;
  rows.clear();
  for (Eigen::Index r = 0; r < img.count; ++r) {
    const float score = sigmoid(x.row(r).dot(matchability.weight.row(0)) + matchability.bias(0));
    const bool keep_point = score > 1.F - options_.width_confidence || (img.has_token && token(r) <= threshold);
    if (!keep_point) continue;
    rows.push_back(static_cast<int>(r));
    keep[kept++] = keep[r];
  }
  keep.resize(static_cast<std::size_t>(kept));
  for (int original : keep) ++img.prune[original];
  keep_rows(x, rows);
  keep_rows(cos, rows);
  keep_rows(sin, rows);
  if (img.has_token) {
    for (int j = 0; j < kept; ++j) token(j) = token(rows[static_cast<std::size_t>(j)]);
  }
  img.count = kept;
}

void LightGlue::match(const GlueImage& a, const GlueImage& b, MatchResult& result) {
  prepare(a, 0);
  prepare(b, 1);
  const Eigen::Index m = images_[0].count;
  const Eigen::Index n = images_[1].count;
  const int n_layers = static_cast<int>(weights_.layers.size());
  const bool early_stop = options_.depth_confidence > 0.F;
  const bool pruning = options_.width_confidence > 0.F;
  int last = 0;
  int executed = 0;
  for (int l = 0; l < n_layers; ++l) {
    if (images_[0].count == 0 || images_[1].count == 0) break;
    last = l;
    executed = l + 1;
    self_block(weights_.layers[l], 0);
    self_block(weights_.layers[l], 1);
    cross_block(weights_.layers[l]);
    const bool has_next = l + 1 < n_layers;
    const bool can_stop = has_next && early_stop && weights_.token_confidence[l] && weights_.assignment[l];
    images_[0].has_token = images_[1].has_token = false;
    if (can_stop) {
      token_confidence(*weights_.token_confidence[l], 0);
      token_confidence(*weights_.token_confidence[l], 1);
    }
    if (observer_) {
      const int d = weights_.dim;
      observer_({l, images_[0].x.view(images_[0].count, d), images_[1].x.view(images_[1].count, d),
                 images_[0].has_token ? images_[0].token.vec(images_[0].count).data() : nullptr,
                 images_[1].has_token ? images_[1].token.vec(images_[1].count).data() : nullptr});
    }
    if (!has_next) break;
    if (can_stop && should_stop(l, m + n)) break;
    if (pruning && weights_.assignment[l]) {
      for (int i = 0; i < 2; ++i) {
        if (images_[i].count > options_.pruning_min_points) prune(l, i);
      }
    }
  }
  // The head of the layer the pass ended on (the reference's loop variable):
  // the last layer's head always exists, and stopping requires the layer's head.
  finish(*weights_.assignment[last], pruning, executed, m, n, result);
}

}  // namespace hylivo::glue
