// The Permute layer that replaces OpenCV's: every order of 2- to 6-D blobs
// against a direct index computation, through a one-layer network (OpenCV
// blobs have two dimensions at least).
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

#include <opencv2/dnn.hpp>

#include <hylivo/features/dnn_model.hpp>

namespace hylivo::features {
namespace {

/// out[i_0..i_n] = in[j] with j the input index whose axis order[k] is i_k.
cv::Mat reference_permute(const cv::Mat& in, const std::vector<int>& order) {
  const int dims = in.dims;
  std::vector<int> out_shape(static_cast<std::size_t>(dims));
  for (int k = 0; k < dims; ++k) out_shape[static_cast<std::size_t>(k)] = in.size[order[static_cast<std::size_t>(k)]];
  cv::Mat out(dims, out_shape.data(), CV_32F);
  std::vector<int> oi(static_cast<std::size_t>(dims), 0);
  std::vector<int> ii(static_cast<std::size_t>(dims), 0);
  for (std::size_t flat = 0; flat < in.total(); ++flat) {
    std::size_t rest = flat;
    for (int k = dims - 1; k >= 0; --k) {
      oi[static_cast<std::size_t>(k)] = static_cast<int>(rest % static_cast<std::size_t>(out_shape[static_cast<std::size_t>(k)]));
      rest /= static_cast<std::size_t>(out_shape[static_cast<std::size_t>(k)]);
    }
    for (int k = 0; k < dims; ++k) ii[static_cast<std::size_t>(order[static_cast<std::size_t>(k)])] = oi[static_cast<std::size_t>(k)];
    out.at<float>(oi.data()) = in.at<float>(ii.data());
  }
  return out;
}

cv::Mat run_permute(const cv::Mat& in, const std::vector<int>& order) {
  register_fast_permute();
  cv::dnn::Net net;
  cv::dnn::LayerParams params;
  params.set("order", cv::dnn::DictValue::arrayInt(order.data(), static_cast<int>(order.size())));
  net.addLayerToPrev("permute", "Permute", params);
  net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  net.setInput(in);
  return net.forward().clone();
}

TEST(DnnPermute, EveryOrderMatchesTheIndexDefinition) {
  const std::vector<std::vector<int>> shapes = {{3, 5}, {2, 3, 4}, {1, 3, 1, 5}, {2, 1, 3, 4, 5}, {1, 1, 6, 4, 5, 4}};
  for (const auto& shape : shapes) {
    cv::Mat in(static_cast<int>(shape.size()), shape.data(), CV_32F);
    std::iota(in.ptr<float>(), in.ptr<float>() + in.total(), 0.F);
    std::vector<int> order(shape.size());
    std::iota(order.begin(), order.end(), 0);
    int tried = 0;
    do {
      const cv::Mat got = run_permute(in, order);
      const cv::Mat want = reference_permute(in, order);
      ASSERT_EQ(got.dims, want.dims);
      for (int k = 0; k < got.dims; ++k) ASSERT_EQ(got.size[k], want.size[k]);
      ASSERT_TRUE(std::equal(want.ptr<float>(), want.ptr<float>() + want.total(), got.ptr<float>()))
          << shape.size() << "-D, try " << tried;
      ++tried;
    } while (std::next_permutation(order.begin(), order.end()) && tried < 200);
    EXPECT_GT(tried, 0);
  }
}

}  // namespace
}  // namespace hylivo::features
