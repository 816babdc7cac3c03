// A Permute (ONNX Transpose) layer for OpenCV DNN in place of the built-in
// one, which walks every element through a generic index computation (XFeat's
// 8x8 unfold of the 480x640 image: 3 ms of its 35 ms forward on 2 cores,
// measured with cv::dnn::Net::getPerfProfile). This one merges the dimensions
// that stay contiguous and copies along the innermost output dimension with a
// constant input stride. Pure data movement: the outputs are the same bits.
#include <hylivo/features/dnn_model.hpp>

#include <array>
#include <mutex>

#include <opencv2/dnn/layer.details.hpp>

#include <hylivo/common/error.hpp>

namespace hylivo::features {

namespace {

constexpr int kMaxDims = 8;

class FastPermuteLayer final : public cv::dnn::Layer {
 public:
  explicit FastPermuteLayer(const cv::dnn::LayerParams& params) {
    setParamsFrom(params);
    if (params.has("order")) {
      const cv::dnn::DictValue& order = params.get("order");
      for (int i = 0; i < order.size(); ++i) order_.push_back(order.get<int>(i));
    }
  }

  static cv::Ptr<cv::dnn::Layer> create(cv::dnn::LayerParams& params) {
    return cv::makePtr<FastPermuteLayer>(params);
  }

  bool getMemoryShapes(const std::vector<cv::dnn::MatShape>& inputs, int /*required*/,
                       std::vector<cv::dnn::MatShape>& outputs,
                       std::vector<cv::dnn::MatShape>& /*internals*/) const override {
    outputs.clear();
    for (const cv::dnn::MatShape& in : inputs) {
      const std::vector<int> order = full_order(static_cast<int>(in.size()));
      cv::dnn::MatShape out(in.size());
      for (std::size_t i = 0; i < in.size(); ++i) out[i] = in[static_cast<std::size_t>(order[i])];
      outputs.push_back(out);
    }
    return false;
  }

  void forward(cv::InputArrayOfArrays inputs_arr, cv::OutputArrayOfArrays outputs_arr,
               cv::OutputArrayOfArrays /*internals*/) override {
    std::vector<cv::Mat> inputs;
    std::vector<cv::Mat> outputs;
    inputs_arr.getMatVector(inputs);
    outputs_arr.getMatVector(outputs);
    for (std::size_t k = 0; k < inputs.size(); ++k) permute(inputs[k], outputs[k]);
  }

 private:
  /// The order for `dims` dimensions (none given: reverse, as ONNX Transpose).
  std::vector<int> full_order(int dims) const {
    std::vector<int> order = order_;
    if (order.empty()) {
      for (int i = dims - 1; i >= 0; --i) order.push_back(i);
    }
    if (static_cast<int>(order.size()) != dims || dims > kMaxDims) {
      fail(ErrorCode::kBadData, "DNN Permute {}: order of {} axes for a {}-D blob", name, order.size(), dims);
    }
    return order;
  }

  void permute(const cv::Mat& in, cv::Mat& out) const {
    if (in.depth() != CV_32F && in.depth() != CV_32S) {
      fail(ErrorCode::kBadData, "DNN Permute {}: unsupported blob depth {}", name, in.depth());
    }
    const int dims = in.dims;
    const std::vector<int> order = full_order(dims);
    std::array<std::size_t, kMaxDims> in_stride{};
    std::size_t s = 1;
    for (int i = dims - 1; i >= 0; --i) {
      in_stride[static_cast<std::size_t>(i)] = s;
      s *= static_cast<std::size_t>(in.size[i]);
    }
    // The output axes, in output order, with their input strides; runs that
    // are contiguous in the input too are merged, length-1 axes dropped.
    struct Axis {
      std::size_t len, in_stride, out_stride;
    };
    std::array<Axis, kMaxDims> axes{};
    int n = 0;
    for (int i = 0; i < dims; ++i) {
      const auto a = static_cast<std::size_t>(order[static_cast<std::size_t>(i)]);
      const auto l = static_cast<std::size_t>(in.size[static_cast<int>(a)]);
      if (l == 1) continue;
      if (n > 0 && axes[static_cast<std::size_t>(n - 1)].in_stride == in_stride[a] * l) {
        axes[static_cast<std::size_t>(n - 1)].len *= l;
        axes[static_cast<std::size_t>(n - 1)].in_stride = in_stride[a];
        continue;
      }
      axes[static_cast<std::size_t>(n++)] = Axis{l, in_stride[a], 0};
    }
    const auto* src = in.ptr<float>();  // 4-byte elements either way
    auto* dst = out.ptr<float>();
    if (n == 0) {
      if (in.total() > 0) dst[0] = src[0];
      return;
    }
    std::size_t o = 1;
    for (int k = n - 1; k >= 0; --k) {
      axes[static_cast<std::size_t>(k)].out_stride = o;
      o *= axes[static_cast<std::size_t>(k)].len;
    }
    // Innermost loop: the output's last axis (contiguous writes), unless it is
    // short and the input's contiguous axis is longer (e.g. moving 3 channels
    // last): then contiguous reads. Any loop order addresses the same elements.
    for (int k = 0; k + 1 < n; ++k) {
      const Axis& a = axes[static_cast<std::size_t>(k)];
      if (a.in_stride == 1 && a.len > axes[static_cast<std::size_t>(n - 1)].len &&
          axes[static_cast<std::size_t>(n - 1)].len < 16) {
        std::swap(axes[static_cast<std::size_t>(k)], axes[static_cast<std::size_t>(n - 1)]);
        break;
      }
    }
    const Axis inner = axes[static_cast<std::size_t>(n - 1)];
    std::array<std::size_t, kMaxDims> index{};
    const std::size_t total = in.total();
    std::size_t from = 0;
    std::size_t to = 0;
    for (std::size_t done = 0; done < total; done += inner.len) {
      const float* p = src + from;
      float* q = dst + to;
      if (inner.in_stride == 1 && inner.out_stride == 1) {
        std::copy_n(p, inner.len, q);
      } else {
        for (std::size_t j = 0; j < inner.len; ++j) q[j * inner.out_stride] = p[j * inner.in_stride];
      }
      // Odometer over the outer axes.
      for (int d = n - 2; d >= 0; --d) {
        const Axis& a = axes[static_cast<std::size_t>(d)];
        from += a.in_stride;
        to += a.out_stride;
        if (++index[static_cast<std::size_t>(d)] < a.len) break;
        from -= a.in_stride * a.len;
        to -= a.out_stride * a.len;
        index[static_cast<std::size_t>(d)] = 0;
      }
    }
  }

  std::vector<int> order_;
};

}  // namespace

void register_fast_permute() {
  static std::once_flag once;
  std::call_once(once, [] { cv::dnn::LayerFactory::registerLayer("Permute", FastPermuteLayer::create); });
}

}  // namespace hylivo::features
