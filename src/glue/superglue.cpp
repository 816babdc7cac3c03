// SuperGlue forward pass (MagicLeap `SuperGlue.forward`).
#include <hylivo/glue/superglue.hpp>

#include <cmath>

#include <hylivo/common/error.hpp>

namespace hylivo::glue {

namespace {

// out_r = log_marginal_r - logsumexp_c(z(r, c) + add_c) for every row r of z.
void sinkhorn_half(const MapRM& z, const Eigen::Map<Eigen::VectorXf>& add, float log_marginal, float log_last,
                   Eigen::Map<Eigen::VectorXf>& out) {
  const Eigen::Index rows = z.rows();
  parallel_chunks(rows, 64, [&](Eigen::Index begin, Eigen::Index end) {
    for (Eigen::Index r = begin; r < end; ++r) {
      const auto shifted = z.row(r).transpose().array() + add.array();
      const float mx = shifted.maxCoeff();
      const float lse = mx + std::log((shifted - mx).exp().sum());
      out(r) = (r + 1 == rows ? log_last : log_marginal) - lse;
    }
  });
}

}  // namespace

SuperGlue::SuperGlue(SuperGlueWeights weights, SuperGlueOptions options)
    : weights_(std::move(weights)), options_(options) {}

void SuperGlue::prepare(const SuperGlueImage& in, int index) {
  const GlueImage& image = in.image;
  const Eigen::Index n = image.keypoints.rows();
  if (image.keypoints.cols() != 2 || image.descriptors.rows() != n || image.descriptors.cols() != weights_.dim ||
      in.scores.size() != n) {
    fail(ErrorCode::kBadData, "SuperGlue: image {} has {} keypoints, {} scores and {}x{} descriptors; expected N, N "
         "and N x {} (wrong extractor for this matcher?)", index, n, in.scores.size(), image.descriptors.rows(),
         image.descriptors.cols(), weights_.dim);
  }
  if (!(image.width > 0.F && image.height > 0.F)) {
    fail(ErrorCode::kBadData, "SuperGlue: image {} has size {}x{}; set Features::image_size", index, image.width,
         image.height);
  }
  if (!image.keypoints.allFinite() || !image.descriptors.allFinite() || !in.scores.allFinite()) {
    fail(ErrorCode::kBadData, "SuperGlue: image {} has NaN or infinite keypoints, scores or descriptors", index);
  }
  Image& img = images_[index];
  img.count = n;
  MapRM input = img.input.view(n, 3);
  const float scale = 0.7F * std::max(image.width, image.height);
  for (Eigen::Index r = 0; r < n; ++r) {
    input(r, 0) = (image.keypoints(r, 0) - image.width / 2.F) / scale;
    input(r, 1) = (image.keypoints(r, 1) - image.height / 2.F) / scale;
    input(r, 2) = in.scores(r);
  }
  MapRM x = img.x.view(n, weights_.dim);
  mlp(weights_.keypoint_encoder, input, x, img);
  x += image.descriptors;
  img.encoded.view(n, weights_.dim) = x;
}

void SuperGlue::mlp(const std::vector<MlpLayer>& layers, const CRef& input, MRef output, Image& img) {
  Buffer* buffers[2] = {&img.hidden_a, &img.hidden_b};
  const float* previous = nullptr;
  Eigen::Index previous_cols = 0;
  for (std::size_t i = 0; i < layers.size(); ++i) {
    const MlpLayer& layer = layers[i];
    const bool last = i + 1 == layers.size();
    MapRM next = last ? MapRM(output.data(), output.rows(), output.cols())
                      : buffers[i % 2]->view(img.count, layer.conv.out());
    if (i == 0) {
      linear(layer.conv, input, next);
    } else {
      linear(layer.conv, Eigen::Map<const MatrixRM>(previous, img.count, previous_cols), next);
    }
    if (layer.relu) relu(next);
    previous = next.data();
    previous_cols = next.cols();
  }
}

void SuperGlue::gnn_layer(const SuperGlueGnnLayer& layer, int index, int source) {
  Image& img = images_[index];
  Image& src = images_[source];
  const int d = weights_.dim;
  MapRM x = img.x.view(img.count, d);
  MapRM s = src.x.view(src.count, d);
  MapRM q = img.q.view(img.count, d);
  MapRM k = img.k.view(src.count, d);
  MapRM v = img.v.view(src.count, d);
  linear(layer.q, x, q);
  linear(layer.k, s, k);
  linear(layer.v, s, v);
  MapRM context = img.context.view(img.count, d);
  const int head_dim = d / weights_.heads;
  attention_.run(q, k, v, weights_.heads, 1.F / std::sqrt(static_cast<float>(head_dim)), context);
  MapRM cat = img.cat.view(img.count, 2 * d);
  cat.leftCols(d) = x;
  linear(layer.merge, context, cat.rightCols(d));
  mlp(layer.mlp, cat, img.delta.view(img.count, d), img);
}

void SuperGlue::match(const SuperGlueImage& a, const SuperGlueImage& b, MatchResult& result) {
  prepare(a, 0);
  prepare(b, 1);
  const int d = weights_.dim;
  if (images_[0].count == 0 || images_[1].count == 0) {  // nothing to attend to or match
    result.matches0.assign(static_cast<std::size_t>(images_[0].count), -1);
    result.matches1.assign(static_cast<std::size_t>(images_[1].count), -1);
    result.scores0.assign(static_cast<std::size_t>(images_[0].count), 0.F);
    result.scores1.assign(static_cast<std::size_t>(images_[1].count), 0.F);
    images_[0].count = images_[1].count = 0;
    return;
  }
  for (const SuperGlueGnnLayer& layer : weights_.layers) {
    // Both deltas use the descriptors from before this layer.
    gnn_layer(layer, 0, layer.cross ? 1 : 0);
    gnn_layer(layer, 1, layer.cross ? 0 : 1);
    for (Image& img : images_) img.x.view(img.count, d) += img.delta.view(img.count, d);
  }
  const Eigen::Index m = images_[0].count;
  const Eigen::Index n = images_[1].count;
  result.prune0.clear();
  result.prune1.clear();
  result.kept0.clear();
  result.kept1.clear();
  result.layers_run = static_cast<int>(weights_.layers.size());
  MapRM md0 = images_[0].projected.view(m, d);
  MapRM md1 = images_[1].projected.view(n, d);
  linear(weights_.final_proj, images_[0].x.view(m, d), md0);
  linear(weights_.final_proj, images_[1].x.view(n, d), md1);
  MapRM sim = similarity_.view(m, n);
  const float scale = 1.F / std::sqrt(static_cast<float>(d));
  parallel_chunks(m, 128, [&](Eigen::Index begin, Eigen::Index end) {
    sim.middleRows(begin, end - begin).noalias() = (md0.middleRows(begin, end - begin) * scale) * md1.transpose();
  });
  optimal_transport(m, n);
  filter_.run(transport().topLeftCorner(m, n), options_.match_threshold);
  result.matches0 = filter_.matches0;
  result.matches1 = filter_.matches1;
  result.scores0 = filter_.scores0;
  result.scores1 = filter_.scores1;
}

void SuperGlue::optimal_transport(Eigen::Index m, Eigen::Index n) {
  MapRM z = z_.view(m + 1, n + 1);
  MapRM zt = zt_.view(n + 1, m + 1);
  z.topLeftCorner(m, n) = similarity_.view(m, n);
  z.col(n).setConstant(weights_.bin_score);
  z.row(m).setConstant(weights_.bin_score);
  zt = z.transpose();
  const float norm = -std::log(static_cast<float>(m + n));
  const float log_m = std::log(static_cast<float>(m)) + norm;
  const float log_n = std::log(static_cast<float>(n)) + norm;
  auto u = u_.vec(m + 1);
  auto v = v_.vec(n + 1);
  u.setZero();
  v.setZero();
  for (int it = 0; it < options_.sinkhorn_iterations; ++it) {
    sinkhorn_half(z, v, norm, log_n, u);
    sinkhorn_half(zt, u, norm, log_m, v);
  }
  parallel_chunks(m + 1, 64, [&](Eigen::Index begin, Eigen::Index end) {
    for (Eigen::Index r = begin; r < end; ++r) z.row(r).array() += v.transpose().array() + (u(r) - norm);
  });
}

Eigen::Map<const MatrixRM> SuperGlue::encoded(int image) const {
  const Image& img = images_[image];
  return {img.encoded.data(), img.count, weights_.dim};
}

Eigen::Map<const MatrixRM> SuperGlue::final_descriptors(int image) const {
  const Image& img = images_[image];
  return {img.x.data(), img.count, weights_.dim};
}

Eigen::Map<const MatrixRM> SuperGlue::scores_before_transport() const {
  return {similarity_.data(), images_[0].count, images_[1].count};
}

Eigen::Map<const MatrixRM> SuperGlue::transport() const {
  return {z_.data(), images_[0].count + 1, images_[1].count + 1};
}

std::size_t SuperGlue::workspace_bytes() const {
  std::size_t total = attention_.capacity_bytes();
  for (const Buffer* b : {&similarity_, &z_, &zt_, &u_, &v_}) total += b->capacity_bytes();
  for (const Image& img : images_) {
    for (const Buffer* b : {&img.input, &img.hidden_a, &img.hidden_b, &img.x, &img.encoded, &img.delta, &img.q,
                            &img.k, &img.v, &img.context, &img.cat, &img.projected}) {
      total += b->capacity_bytes();
    }
  }
  return total;
}

}  // namespace hylivo::glue
