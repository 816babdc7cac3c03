#include <hylivo/glue/nn.hpp>

#include <cmath>

#include <unsupported/Eigen/SpecialFunctions>

namespace hylivo::glue {

namespace {
constexpr Eigen::Index kRowChunk = 128;  // rows per parallel GEMM task
constexpr Eigen::Index kAttentionChunk = 128;
}  // namespace

MapRM Buffer::view(Eigen::Index rows, Eigen::Index cols) {
  const auto size = static_cast<std::size_t>(rows * cols);
  if (size > data_.size()) data_.resize(size);
  return {data_.data(), rows, cols};
}

Eigen::Map<Eigen::VectorXf> Buffer::vec(Eigen::Index size) {
  if (static_cast<std::size_t>(size) > data_.size()) data_.resize(static_cast<std::size_t>(size));
  return {data_.data(), size};
}

void linear(const Linear& layer, const CRef& x, MRef y) {
  parallel_chunks(x.rows(), kRowChunk, [&](Eigen::Index begin, Eigen::Index end) {
    auto out = y.middleRows(begin, end - begin);
    out.noalias() = x.middleRows(begin, end - begin) * layer.weight.transpose();
    out.rowwise() += layer.bias;
  });
}

void layer_norm_rows(MRef x, const ChannelAffine& affine, float eps) {
  parallel_chunks(x.rows(), kRowChunk, [&](Eigen::Index begin, Eigen::Index end) {
    for (Eigen::Index r = begin; r < end; ++r) {
      auto row = x.row(r).array();
      const float mean = row.mean();
      row -= mean;
      const float var = row.square().mean();
      row *= 1.F / std::sqrt(var + eps);
      row = row * affine.scale.array() + affine.shift.array();
    }
  });
}

void channel_affine(MRef x, const ChannelAffine& affine) {
  for (Eigen::Index r = 0; r < x.rows(); ++r) {
    x.row(r).array() = x.row(r).array() * affine.scale.array() + affine.shift.array();
  }
}

void gelu_erf(MRef x) {
  const float inv_sqrt2 = static_cast<float>(1.0 / std::sqrt(2.0));
  parallel_chunks(x.rows(), kRowChunk, [&](Eigen::Index begin, Eigen::Index end) {
    auto block = x.middleRows(begin, end - begin).array();
    block = 0.5F * block * (1.F + (block * inv_sqrt2).erf());
  });
}

void relu(MRef x) { x = x.cwiseMax(0.F); }

void softmax_rows(MRef x) {
  for (Eigen::Index r = 0; r < x.rows(); ++r) {
    auto row = x.row(r).array();
    row = (row - row.maxCoeff()).exp();
    row /= row.sum();
  }
}

float log_sigmoid(float x) { return std::min(x, 0.F) - std::log1p(std::exp(-std::abs(x))); }

float sigmoid(float x) { return 1.F / (1.F + std::exp(-x)); }

void Attention::run(const CRef& q, const CRef& k, const CRef& v, int heads, float scale, MRef out) {
  const Eigen::Index m = q.rows();
  const Eigen::Index n = k.rows();
  const Eigen::Index d = q.cols() / heads;
  const Eigen::Index chunks = (m + kAttentionChunk - 1) / kAttentionChunk;
  MapRM scores = scores_.view(heads * chunks * kAttentionChunk, n);
  // One task per (head, query chunk); each owns its rows of `scores`.
  parallel_chunks(heads * chunks, 1, [&](Eigen::Index task, Eigen::Index /*end*/) {
    const Eigen::Index h = task / chunks;
    const Eigen::Index begin = (task % chunks) * kAttentionChunk;
    const Eigen::Index rows = std::min(kAttentionChunk, m - begin);
    auto s = scores.middleRows(task * kAttentionChunk, rows);
    s.noalias() = (q.block(begin, h * d, rows, d) * scale) * k.middleCols(h * d, d).transpose();
    softmax_rows(s);
    out.block(begin, h * d, rows, d).noalias() = s * v.middleCols(h * d, d);
  });
}

}  // namespace hylivo::glue
