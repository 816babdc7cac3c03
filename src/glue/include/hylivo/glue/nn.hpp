#pragma once
// The few dense-network building blocks the matchers need, over Eigen:
// row-major [points, channels] activations, Linear layers in the PyTorch
// layout (y = x W^T + b), normalisations, activations and multi-head
// attention. Work is split into fixed row chunks run by TBB, so results do not
// depend on the thread count. Scratch memory lives in `Buffer`s that only grow,
// so a forward pass reuses the memory of the previous one.
#include <cstddef>
#include <vector>

#include <Eigen/Core>

namespace hylivo::glue {

using MatrixRM = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using MapRM = Eigen::Map<MatrixRM>;
using MRef = Eigen::Ref<MatrixRM>;
using CRef = Eigen::Ref<const MatrixRM>;

/// A fully connected layer (or a 1x1 Conv1d): weight [out, in], bias [out].
struct Linear {
  MatrixRM weight;
  Eigen::RowVectorXf bias;
  MatrixRM weight_t{};  ///< weight^T [in, out] for the fast kernels (prepare_linear); empty: Eigen's product
  [[nodiscard]] Eigen::Index in() const { return weight.cols(); }
  [[nodiscard]] Eigen::Index out() const { return weight.rows(); }
};

/// Per-channel affine normalisation: LayerNorm's (gamma, beta) or an
/// inference-mode BatchNorm folded to y = x * scale + shift.
struct ChannelAffine {
  Eigen::RowVectorXf scale;
  Eigen::RowVectorXf shift;
};

/// Growable float storage handing out row-major views; never shrinks.
class Buffer {
 public:
  MapRM view(Eigen::Index rows, Eigen::Index cols);
  Eigen::Map<Eigen::VectorXf> vec(Eigen::Index size);
  [[nodiscard]] const float* data() const { return data_.data(); }
  [[nodiscard]] std::size_t capacity_bytes() const { return data_.capacity() * sizeof(float); }

 private:
  std::vector<float> data_;
};

/// Runs fn(begin, end) over [0, n) in chunks of `chunk` (fixed boundaries), in parallel.
template <class Fn>
void parallel_chunks(Eigen::Index n, Eigen::Index chunk, const Fn& fn);

/// Fills layer.weight_t (after the weights are final).
void prepare_linear(Linear& layer);
/// y = x W^T + b (y must not alias x).
void linear(const Linear& layer, const CRef& x, MRef y);
/// LayerNorm over each row (biased variance), then the affine part.
void layer_norm_rows(MRef x, const ChannelAffine& affine, float eps);
/// y = x * scale + shift per column (BatchNorm in inference mode).
void channel_affine(MRef x, const ChannelAffine& affine);
void gelu_erf(MRef x);  ///< exact GELU: x/2 (1 + erf(x/sqrt 2))
void relu(MRef x);
void softmax_rows(MRef x);

[[nodiscard]] float log_sigmoid(float x);
[[nodiscard]] float sigmoid(float x);

/// Multi-head scaled dot-product attention: out_h = softmax(q_h k_h^T * scale) v_h,
/// head h = columns [h*d, (h+1)*d) of q [M, H*d], k, v [N, H*d], out [M, H*d].
class Attention {
 public:
  void run(const CRef& q, const CRef& k, const CRef& v, int heads, float scale, MRef out);
  [[nodiscard]] std::size_t capacity_bytes() const {
    return scores_.capacity_bytes() + keys_t_.capacity_bytes() + sums_.capacity_bytes();
  }

 private:
  Buffer scores_, keys_t_, sums_;
};

}  // namespace hylivo::glue

#include <hylivo/glue/nn_parallel.hpp>
