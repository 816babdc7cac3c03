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
    // Input strides in elements; per output axis: its length and input stride.
    std::array<std::size_t, kMaxDims> in_stride{};
    std::size_t s = 1;
    for (int i = dims - 1; i >= 0; --i) {
      in_stride[static_cast<std::size_t>(i)] = s;
      s *= static_cast<std::size_t>(in.size[i]);
    }
    std::array<std::size_t, kMaxDims> len{};
    std::array<std::size_t, kMaxDims> stride{};
    int n = 0;
    for (int i = 0; i < dims; ++i) {
      const auto a = static_cast<std::size_t>(order[static_cast<std::size_t>(i)]);
      const auto l = static_cast<std::size_t>(in.size[static_cast<int>(a)]);
      if (l == 1) continue;
      // Merge with the previous output axis where the input is contiguous across both.
      if (n > 0 && stride[static_cast<std::size_t>(n - 1)] == in_stride[a] * l) {
        len[static_cast<std::size_t>(n - 1)] *= l;
        stride[static_cast<std::size_t>(n - 1)] = in_stride[a];
        continue;
      }
      len[static_cast<std::size_t>(n)] = l;
      stride[static_cast<std::size_t>(n)] = in_stride[a];
      ++n;
    }
    const auto* src = in.ptr<float>();  // 4-byte elements either way
    auto* dst = out.ptr<float>();
    if (n == 0) {
      if (in.total() > 0) dst[0] = src[0];
      return;
    }
    const std::size_t inner = len[static_cast<std::size_t>(n - 1)];
    const std::size_t inner_stride = stride[static_cast<std::size_t>(n - 1)];
    std::array<std::size_t, kMaxDims> index{};
    const std::size_t total = in.total();
    std::size_t base = 0;
    for (std::size_t done = 0; done < total; done += inner) {
      const float* p = src + base;
      if (inner_stride == 1) {
        std::copy_n(p, inner, dst);
      } else {
        for (std::size_t j = 0; j < inner; ++j) dst[j] = p[j * inner_stride];
      }
      dst += inner;
      // Odometer over the outer output axes.
      for (int d = n - 2; d >= 0; --d) {
        const auto u = static_cast<std::size_t>(d);
        base += stride[u];
        if (++index[u] < len[u]) break;
        base -= stride[u] * len[u];
        index[u] = 0;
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
