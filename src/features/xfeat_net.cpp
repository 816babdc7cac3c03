#include <hylivo/features/xfeat_net.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include <opencv2/dnn.hpp>
#include <opencv2/dnn/all_layers.hpp>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <hylivo/common/error.hpp>
#include <hylivo/features/kernels.hpp>

namespace hylivo::features {

namespace {

constexpr int kTile = 16;        // output channels padded to this (the GEMM's one-vector tile on AVX-512)
constexpr int kChunk = 64;       // output pixels per im2col block (<= 64 x 1152 floats: L2-sized)
constexpr int kLogits = 65;
constexpr int kChannels = 64;

/// The architecture of verlab's XFeatModel as exported to ONNX (batch norms folded):
/// layer name, in, out, kernel, stride, ReLU.
struct Spec {
  const char* name;
  int in, out, kernel, stride;
  bool relu;
};
constexpr Spec kSpecs[] = {
    {"block1/block1.0/layer/layer.0", 1, 4, 3, 1, true},
    {"block1/block1.1/layer/layer.0", 4, 8, 3, 2, true},
    {"block1/block1.2/layer/layer.0", 8, 8, 3, 1, true},
    {"block1/block1.3/layer/layer.0", 8, 24, 3, 2, true},
    {"skip1/skip1.1", 1, 24, 1, 1, false},
    {"block2/block2.0/layer/layer.0", 24, 24, 3, 1, true},
    {"block2/block2.1/layer/layer.0", 24, 24, 3, 1, true},
    {"block3/block3.0/layer/layer.0", 24, 64, 3, 2, true},
    {"block3/block3.1/layer/layer.0", 64, 64, 3, 1, true},
    {"block3/block3.2/layer/layer.0", 64, 64, 1, 1, true},
    {"block4/block4.0/layer/layer.0", 64, 64, 3, 2, true},
    {"block4/block4.1/layer/layer.0", 64, 64, 3, 1, true},
    {"block4/block4.2/layer/layer.0", 64, 64, 3, 1, true},
    {"block5/block5.0/layer/layer.0", 64, 128, 3, 2, true},
    {"block5/block5.1/layer/layer.0", 128, 128, 3, 1, true},
    {"block5/block5.2/layer/layer.0", 128, 128, 3, 1, true},
    {"block5/block5.3/layer/layer.0", 128, 64, 1, 1, true},
    {"block_fusion/block_fusion.0/layer/layer.0", 64, 64, 3, 1, true},
    {"block_fusion/block_fusion.1/layer/layer.0", 64, 64, 3, 1, true},
    {"block_fusion/block_fusion.2", 64, 64, 1, 1, false},
    {"heatmap_head/heatmap_head.0/layer/layer.0", 64, 64, 1, 1, true},
    {"heatmap_head/heatmap_head.1/layer/layer.0", 64, 64, 1, 1, true},
    {"heatmap_head/heatmap_head.2", 64, 1, 1, 1, false},
    {"keypoint_head/keypoint_head.0/layer/layer.0", 64, 64, 1, 1, true},
    {"keypoint_head/keypoint_head.1/layer/layer.0", 64, 64, 1, 1, true},
    {"keypoint_head/keypoint_head.2/layer/layer.0", 64, 64, 1, 1, true},
    {"keypoint_head/keypoint_head.3", 64, kLogits, 1, 1, false},
};

/// Activations, in the order of the forward pass.
enum Act : int {
  kNorm, kA1_0, kA1_1, kA1_2, kX2, kA2_0, kA2_1, kA3_0, kA3_1, kX3, kA4_0, kA4_1, kX4, kA5_0, kA5_1, kA5_2, kX5,
  kFused, kAF0, kAF1, kFeats, kAH0, kAH1, kHeat, kUnfold, kAK0, kAK1, kAK2, kLogit, kActs
};

/// Per-thread buffers of one im2col block and its GEMM output.
struct Scratch {
  std::vector<float> col, out;
};

int round_up(int v, int m) { return (v + m - 1) / m * m; }

[[noreturn]] void bad_graph(const std::filesystem::path& onnx, const std::string& what) {
  fail(ErrorCode::kModelMissing,
       "{} is not the XFeat 480x640 network hylivo knows ({}); re-download the model file",
       onnx.string(), what);
}

/// PyTorch's bilinear source index (align_corners=False) for upsampling `in` -> `out` cells.
struct Tap {
  int i0, i1;
  float w0, w1;
};
std::vector<Tap> bilinear_taps(int in, int out) {
  std::vector<Tap> taps(static_cast<std::size_t>(out));
  const float scale = static_cast<float>(in) / static_cast<float>(out);
  for (int o = 0; o < out; ++o) {
    const float src = std::max((static_cast<float>(o) + 0.5F) * scale - 0.5F, 0.F);
    const int i0 = std::min(static_cast<int>(src), in - 1);
    const int i1 = std::min(i0 + 1, in - 1);
    const float l1 = src - static_cast<float>(i0);
    taps[static_cast<std::size_t>(o)] = {i0, i1, 1.F - l1, l1};
  }
  return taps;
}

}  // namespace

/// Copies the `channels` x 3 runs of the 3 x 3 windows of output pixels x0 .. x0 + n - 1
/// of output row y into col[n][9 * channels]; fixed-size copies for the narrow layers (a
/// libc call per 3-float run costs more than the first layer's GEMM), libc's for the wide ones.
template <int C>
void im2col_fixed(const XFeatNet::Tensor& in, int stride, int y, int x0, int n, float* col) {
  constexpr int kRun = 3 * C;
  for (int j = 0; j < n; ++j) {
    float* dst = col + static_cast<std::ptrdiff_t>(j) * 3 * kRun;
    const int xi = (x0 + j) * stride - 1;
    for (int ky = 0; ky < 3; ++ky) std::memcpy(dst + ky * kRun, in.at(y * stride - 1 + ky, xi), sizeof(float) * kRun);
  }
}

void im2col(const XFeatNet::Tensor& in, int channels, int stride, int y, int x0, int n, float* col) {
  switch (channels) {
    case 1: return im2col_fixed<1>(in, stride, y, x0, n, col);
    case 4: return im2col_fixed<4>(in, stride, y, x0, n, col);
    case 8: return im2col_fixed<8>(in, stride, y, x0, n, col);
    default: break;
  }
  const int run = 3 * channels;
  for (int j = 0; j < n; ++j) {
    float* dst = col + static_cast<std::ptrdiff_t>(j) * 3 * run;
    const int xi = (x0 + j) * stride - 1;
    for (int ky = 0; ky < 3; ++ky) {
      std::memcpy(dst + ky * run, in.at(y * stride - 1 + ky, xi), sizeof(float) * static_cast<std::size_t>(run));
    }
  }
}

void XFeatNet::Tensor::shape(int height, int width, int channels, int border) {
  const auto size = static_cast<std::size_t>(height + 2 * border) * static_cast<std::size_t>(width + 2 * border) *
                    static_cast<std::size_t>(channels);
  if (h == height && w == width && c == channels && pad == border && data.size() == size) return;
  h = height;
  w = width;
  c = channels;
  pad = border;
  data.assign(size, 0.F);  // the border stays zero: layers write the interior only
}

XFeatNet::XFeatNet(const std::filesystem::path& onnx, int threads) {
  if (threads > 0) arena_ = std::make_unique<tbb::task_arena>(threads);
  static_assert(std::size(kSpecs) == kLayers, "one Spec per layer");
  load(onnx);
}

void XFeatNet::load(const std::filesystem::path& onnx) {
  cv::dnn::Net net;
  try {
    net = cv::dnn::readNetFromONNX(onnx.string());
  } catch (const cv::Exception& e) {
    std::string what = e.what();
    std::replace(what.begin(), what.end(), '\n', ' ');
    fail(ErrorCode::kModelMissing, "cannot read the XFeat network {}: {} (re-download the model file)", onnx.string(),
         what);
  }
  const auto layer = [&](const std::string& name) {
    cv::Ptr<cv::dnn::Layer> l;
    try {
      l = net.getLayer("onnx_node!/" + name);
    } catch (const cv::Exception&) {
    }
    if (l.empty()) bad_graph(onnx, "no layer " + name);
    return l;
  };
  for (int i = 0; i < kLayers; ++i) {
    const Spec& s = kSpecs[i];
    const auto l = layer(std::string(s.name) + "/Conv");
    const auto conv = l.dynamicCast<cv::dnn::BaseConvolutionLayer>();
    const bool shaped = conv && l->blobs.size() == 2 && l->blobs[0].dims == 4 && l->blobs[0].size[0] == s.out &&
                        l->blobs[0].size[1] == s.in && l->blobs[0].size[2] == s.kernel &&
                        l->blobs[0].size[3] == s.kernel && l->blobs[1].total() == static_cast<std::size_t>(s.out) &&
                        l->blobs[0].type() == CV_32F && l->blobs[1].type() == CV_32F;
    const std::size_t pad = s.kernel / 2;
    if (!shaped || conv->strides.size() != 2 || conv->strides[0] != static_cast<std::size_t>(s.stride) ||
        conv->strides[1] != static_cast<std::size_t>(s.stride) || conv->pads_begin.size() != 2 ||
        conv->pads_begin[0] != pad || conv->pads_begin[1] != pad || conv->pads_end[0] != pad ||
        conv->pads_end[1] != pad) {
      bad_graph(onnx, fmt::format("layer {} is not a {}x{} convolution {} -> {} with stride {} and bias", s.name,
                                  s.kernel, s.kernel, s.in, s.out, s.stride));
    }
    Conv& c = conv_[static_cast<std::size_t>(i)];
    c.in = s.in;
    c.out = s.out;
    c.out_ld = round_up(s.out, kTile);
    c.kernel = s.kernel;
    c.stride = s.stride;
    c.relu = s.relu;
    const int taps = s.kernel * s.kernel;
    c.weight.assign(static_cast<std::size_t>(taps * s.in * c.out_ld), 0.F);
    c.bias.assign(static_cast<std::size_t>(c.out_ld), 0.F);
    const float* w = l->blobs[0].ptr<float>();
    for (int o = 0; o < s.out; ++o) {
      for (int ci = 0; ci < s.in; ++ci) {
        for (int t = 0; t < taps; ++t) {
          c.weight[static_cast<std::size_t>((t * s.in + ci) * c.out_ld + o)] = w[(o * s.in + ci) * taps + t];
        }
      }
      c.bias[static_cast<std::size_t>(o)] = l->blobs[1].ptr<float>()[o];
    }
  }
  // InstanceNorm2d(1): OpenCV imports it as MVN (eps) and a 1 x 1 affine batch norm.
  const auto mvn = layer("norm/InstanceNormalization/MVN").dynamicCast<cv::dnn::MVNLayer>();
  const auto affine = layer("norm/InstanceNormalization");
  if (!mvn || !mvn->normVariance || affine->blobs.size() != 4) bad_graph(onnx, "no instance norm at the input");
  for (const cv::Mat& b : affine->blobs) {
    if (b.total() != 1 || b.type() != CV_32F) bad_graph(onnx, "the instance norm has more than one channel");
  }
  if (affine->blobs[0].at<float>(0) != 0.F || affine->blobs[1].at<float>(0) != 1.F) {
    bad_graph(onnx, "the instance norm's affine part has a mean or variance");
  }
  norm_eps_ = mvn->eps;
  norm_scale_ = affine->blobs[2].at<float>(0);
  norm_bias_ = affine->blobs[3].at<float>(0);
  for (const char* name : {"skip1/skip1.0/AveragePool", "Resize", "Resize_1", "heatmap_head/heatmap_head.3/Sigmoid"}) {
    layer(name);
  }
  t_.resize(kActs);
  feats_.resize(static_cast<std::size_t>(kChannels * kCellsY * kCellsX));
  keypoints_.resize(static_cast<std::size_t>(kLogits * kCellsY * kCellsX));
  heatmap_.resize(static_cast<std::size_t>(kCellsY * kCellsX));
}

void XFeatNet::run(Layer id, const Tensor& in, Tensor& out, int out_pad) {
  const Conv& c = conv_[static_cast<std::size_t>(id)];
  if (in.c != c.in || (c.kernel == 3 && in.pad < 1)) {
    fail(ErrorCode::kInternal, "XFeat layer {}: input of {} channels with border {}", kSpecs[id].name, in.c, in.pad);
  }
  const int ho = (in.h + 2 * (c.kernel / 2) - c.kernel) / c.stride + 1;
  const int wo = (in.w + 2 * (c.kernel / 2) - c.kernel) / c.stride + 1;
  out.shape(ho, wo, c.out, out_pad);
  const int k = c.kernel * c.kernel * c.in;
  const bool direct = c.out_ld == c.out;  // GEMM straight into the activation
  static tbb::enumerable_thread_specific<Scratch> scratch;
  const int chunks = (wo + kChunk - 1) / kChunk;
  tbb::parallel_for(tbb::blocked_range<int>(0, ho * chunks), [&](const tbb::blocked_range<int>& range) {
    Scratch& s = scratch.local();
    for (int item = range.begin(); item < range.end(); ++item) {
      const int y = item / chunks;
      const int x0 = (item % chunks) * kChunk;
      const int n = std::min(kChunk, wo - x0);
      const float* a = in.at(y, x0);
      kernels::Index lda = in.c;
      if (c.kernel == 3) {
        // im2col: per output pixel the 3 rows of 3 input pixels x channels (contiguous runs).
        if (s.col.size() < static_cast<std::size_t>(kChunk * k)) s.col.resize(static_cast<std::size_t>(kChunk * k));
        im2col(in, c.in, c.stride, y, x0, n, s.col.data());
        a = s.col.data();
        lda = k;
      }
      float* dst = out.at(y, x0);
      if (direct) {
        kernels::gemm(n, c.out, k, a, lda, c.weight.data(), c.out_ld, dst, c.out, c.bias.data());
        if (c.relu) {
          for (int i = 0; i < n * c.out; ++i) dst[i] = std::max(dst[i], 0.F);
        }
        continue;
      }
      if (s.out.size() < static_cast<std::size_t>(kChunk * c.out_ld)) {
        s.out.resize(static_cast<std::size_t>(kChunk * c.out_ld));
      }
      kernels::gemm(n, c.out_ld, k, a, lda, c.weight.data(), c.out_ld, s.out.data(), c.out_ld, c.bias.data());
      for (int j = 0; j < n; ++j) {
        const float* src = s.out.data() + static_cast<std::ptrdiff_t>(j) * c.out_ld;
        float* d = dst + static_cast<std::ptrdiff_t>(j) * c.out;
        if (c.relu) {
          for (int o = 0; o < c.out; ++o) d[o] = std::max(src[o], 0.F);
        } else {
          std::memcpy(d, src, sizeof(float) * static_cast<std::size_t>(c.out));
        }
      }
    }
  });
}

void XFeatNet::forward(const float* grey) {
  if (!arena_) return layers(grey);
  // Each output is computed by one task in a fixed order: the arena only bounds the threads.
  arena_->execute([&] { layers(grey); });
}

void XFeatNet::layers(const float* grey) {
  constexpr int kPixels = kWidth * kHeight;
  auto& t = t_;
  // InstanceNorm2d over the one channel: biased variance, eps from the graph.
  double sum = 0.0;
  for (int i = 0; i < kPixels; ++i) sum += grey[i];
  const double mean = sum / kPixels;
  double sq = 0.0;
  for (int i = 0; i < kPixels; ++i) sq += (grey[i] - mean) * (grey[i] - mean);
  const double inv_std = 1.0 / std::sqrt(sq / kPixels + static_cast<double>(norm_eps_));
  const auto gain = static_cast<float>(inv_std * norm_scale_);
  const auto offset = static_cast<float>(norm_bias_ - mean * inv_std * norm_scale_);
  Tensor& norm = t[kNorm];
  norm.shape(kHeight, kWidth, 1, 1);
  for (int y = 0; y < kHeight; ++y) {
    float* row = norm.at(y, 0);
    const float* g = grey + static_cast<std::ptrdiff_t>(y) * kWidth;
    for (int x = 0; x < kWidth; ++x) row[x] = g[x] * gain + offset;
  }

  run(kB1_0, norm, t[kA1_0], 1);
  run(kB1_1, t[kA1_0], t[kA1_1], 1);
  run(kB1_2, t[kA1_1], t[kA1_2], 1);
  run(kB1_3, t[kA1_2], t[kX2], 1);
  // x1 + skip1(x): 4 x 4 average pool, then a 1 x 1 convolution 1 -> 24.
  {
    const Conv& skip = conv_[kSkip];
    Tensor& x2 = t[kX2];
    tbb::parallel_for(tbb::blocked_range<int>(0, x2.h), [&](const tbb::blocked_range<int>& rows) {
      for (int y = rows.begin(); y < rows.end(); ++y) {
        for (int x = 0; x < x2.w; ++x) {
          float s = 0.F;
          for (int dy = 0; dy < 4; ++dy) {
            const float* r = norm.at(4 * y + dy, 4 * x);
            s += (r[0] + r[1]) + (r[2] + r[3]);
          }
          const float p = s / 16.F;
          float* v = x2.at(y, x);
          for (int o = 0; o < skip.out; ++o) v[o] += p * skip.weight[static_cast<std::size_t>(o)] + skip.bias[static_cast<std::size_t>(o)];
        }
      }
    });
  }
  run(kB2_0, t[kX2], t[kA2_0], 1);
  run(kB2_1, t[kA2_0], t[kA2_1], 1);
  run(kB3_0, t[kA2_1], t[kA3_0], 1);
  run(kB3_1, t[kA3_0], t[kA3_1], 0);
  run(kB3_2, t[kA3_1], t[kX3], 1);
  run(kB4_0, t[kX3], t[kA4_0], 1);
  run(kB4_1, t[kA4_0], t[kA4_1], 1);
  run(kB4_2, t[kA4_1], t[kX4], 1);
  run(kB5_0, t[kX4], t[kA5_0], 1);
  run(kB5_1, t[kA5_0], t[kA5_1], 1);
  run(kB5_2, t[kA5_1], t[kA5_2], 0);
  run(kB5_3, t[kA5_2], t[kX5], 0);
  // x3 + bilinear(x4) + bilinear(x5) at 1/8 (align_corners=False).
  {
    const Tensor& x3 = t[kX3];
    const Tensor& x4 = t[kX4];
    const Tensor& x5 = t[kX5];
    Tensor& fused = t[kFused];
    fused.shape(x3.h, x3.w, kChannels, 1);
    // The map sizes are fixed (480 x 640 input): the taps are computed once.
    static const std::vector<Tap> y4 = bilinear_taps(kCellsY / 2, kCellsY), x4t = bilinear_taps(kCellsX / 2, kCellsX);
    static const std::vector<Tap> y5 = bilinear_taps(kCellsY / 4, kCellsY), x5t = bilinear_taps(kCellsX / 4, kCellsX);
    if (x3.h != kCellsY || x3.w != kCellsX || x4.h != kCellsY / 2 || x4.w != kCellsX / 2 || x5.h != kCellsY / 4 ||
        x5.w != kCellsX / 4) {
      fail(ErrorCode::kInternal, "XFeat pyramid of {}x{}, {}x{}, {}x{} cells", x3.h, x3.w, x4.h, x4.w, x5.h, x5.w);
    }
    tbb::parallel_for(tbb::blocked_range<int>(0, x3.h), [&](const tbb::blocked_range<int>& rows) {
      for (int y = rows.begin(); y < rows.end(); ++y) {
        const Tap& a4 = y4[static_cast<std::size_t>(y)];
        const Tap& a5 = y5[static_cast<std::size_t>(y)];
        for (int x = 0; x < x3.w; ++x) {
          const Tap& b4 = x4t[static_cast<std::size_t>(x)];
          const Tap& b5 = x5t[static_cast<std::size_t>(x)];
          const float *p00 = x4.at(a4.i0, b4.i0), *p01 = x4.at(a4.i0, b4.i1);
          const float *p10 = x4.at(a4.i1, b4.i0), *p11 = x4.at(a4.i1, b4.i1);
          const float *q00 = x5.at(a5.i0, b5.i0), *q01 = x5.at(a5.i0, b5.i1);
          const float *q10 = x5.at(a5.i1, b5.i0), *q11 = x5.at(a5.i1, b5.i1);
          const float* s = x3.at(y, x);
          float* d = fused.at(y, x);
          for (int ch = 0; ch < kChannels; ++ch) {
            const float u4 = a4.w0 * (b4.w0 * p00[ch] + b4.w1 * p01[ch]) + a4.w1 * (b4.w0 * p10[ch] + b4.w1 * p11[ch]);
            const float u5 = a5.w0 * (b5.w0 * q00[ch] + b5.w1 * q01[ch]) + a5.w1 * (b5.w0 * q10[ch] + b5.w1 * q11[ch]);
            d[ch] = (s[ch] + u4) + u5;
          }
        }
      }
    });
  }
  run(kF0, t[kFused], t[kAF0], 1);
  run(kF1, t[kAF0], t[kAF1], 0);
  run(kF2, t[kAF1], t[kFeats], 0);
  run(kH0, t[kFeats], t[kAH0], 0);
  run(kH1, t[kAH0], t[kAH1], 0);
  run(kH2, t[kAH1], t[kHeat], 0);
  // Keypoint head on the 8 x 8 unfold of the normalised image: channel dy * 8 + dx.
  Tensor& unfold = t[kUnfold];
  unfold.shape(kCellsY, kCellsX, kChannels, 0);
  for (int cy = 0; cy < kCellsY; ++cy) {
    for (int cx = 0; cx < kCellsX; ++cx) {
      float* d = unfold.at(cy, cx);
      for (int dy = 0; dy < 8; ++dy) std::memcpy(d + dy * 8, norm.at(8 * cy + dy, 8 * cx), 8 * sizeof(float));
    }
  }
  run(kK0, unfold, t[kAK0], 0);
  run(kK1, t[kAK0], t[kAK1], 0);
  run(kK2, t[kAK1], t[kAK2], 0);
  run(kK3, t[kAK2], t[kLogit], 0);
  // Channel-major outputs, as the ONNX graph's.
  constexpr int kCells = kCellsX * kCellsY;
  const float* f = t[kFeats].data.data();
  const float* l = t[kLogit].data.data();
  const float* h = t[kHeat].data.data();
  for (int p = 0; p < kCells; ++p) {
    for (int ch = 0; ch < kChannels; ++ch) feats_[static_cast<std::size_t>(ch * kCells + p)] = f[p * kChannels + ch];
    for (int ch = 0; ch < kLogits; ++ch) keypoints_[static_cast<std::size_t>(ch * kCells + p)] = l[p * kLogits + ch];
    heatmap_[static_cast<std::size_t>(p)] = 1.F / (1.F + std::exp(-h[p]));
  }
}

}  // namespace hylivo::features
