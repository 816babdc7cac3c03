#include <hylivo/glue/nn.hpp>

#include <cmath>

#include <unsupported/Eigen/SpecialFunctions>

#include <hylivo/features/kernels.hpp>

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

void prepare_linear(Linear& layer) { layer.weight_t = layer.weight.transpose(); }

void linear(const Linear& layer, const CRef& x, MRef y) {
  if (layer.weight_t.rows() == layer.in() && layer.weight_t.cols() == layer.out()) {
    parallel_chunks(x.rows(), kRowChunk, [&](Eigen::Index begin, Eigen::Index end) {
      kernels::gemm(end - begin, layer.out(), layer.in(), x.data() + begin * x.outerStride(), x.outerStride(),
                    layer.weight_t.data(), layer.out(), y.data() + begin * y.outerStride(), y.outerStride(),
                    layer.bias.data());
    });
    return;
  }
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
  parallel_chunks(x.rows(), kRowChunk, [&](Eigen::Index begin, Eigen::Index end) {
    kernels::gelu_rows(x.data() + begin * x.outerStride(), end - begin, x.cols(), x.outerStride());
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
  if (m == 0) return;
  if (n == 0) {
    out.setZero();
    return;
  }
  const Eigen::Index chunks = (m + kAttentionChunk - 1) / kAttentionChunk;
  // Keys transposed [heads * d, n_pad] (zero padding to whole register tiles),
  // so that both products are plain row-major GEMMs.
  constexpr Eigen::Index kPad = 32;
  const Eigen::Index n_pad = (n + kPad - 1) / kPad * kPad;
  MapRM keys_t = keys_t_.view(heads * d, n_pad);
  keys_t.leftCols(n) = k.transpose();
  keys_t.rightCols(n_pad - n).setZero();
  MapRM scores = scores_.view(heads * chunks * kAttentionChunk, n_pad);
  auto sums = sums_.vec(heads * chunks * kAttentionChunk);
  // One task per (head, query chunk); each owns its rows of `scores`. The
  // softmax's division is applied to the d outputs instead of the n weights.
  parallel_chunks(heads * chunks, 1, [&](Eigen::Index task, Eigen::Index /*end*/) {
    const Eigen::Index h = task / chunks;
    const Eigen::Index begin = (task % chunks) * kAttentionChunk;
    const Eigen::Index rows = std::min(kAttentionChunk, m - begin);
    float* s = scores.data() + task * kAttentionChunk * n_pad;
    float* sum = sums.data() + task * kAttentionChunk;
    kernels::gemm(rows, n_pad, d, q.data() + begin * q.outerStride() + h * d, q.outerStride(),
                  keys_t.data() + h * d * n_pad, n_pad, s, n_pad, nullptr);
    kernels::exp_rows(s, rows, n, n_pad, scale, sum);
    auto o = out.block(begin, h * d, rows, d);
    kernels::gemm(rows, d, n, s, n_pad, v.data() + h * d, v.outerStride(), o.data(), out.outerStride(), nullptr);
    for (Eigen::Index r = 0; r < rows; ++r) o.row(r) *= 1.F / sum[r];
  });
}

}  // namespace hylivo::glue
