#include <hylivo/vio/image.hpp>

#include <cmath>

#include <opencv2/imgproc.hpp>

#include <hylivo/common/error.hpp>

namespace hylivo::vio {

void ImagePyramid::build(const cv::Mat& gray, int levels, const Vignetting* vignetting,
                         const LocalNormalisation& normalise) {
  if (gray.type() != CV_8UC1) fail(ErrorCode::kBadData, "image pyramid: expected an 8-bit mono image");
  if (levels < 1 || levels > kMaxLevels) {
    fail(ErrorCode::kConfig, "vio.pyramid_levels must be in [1, {}] (got {})", kMaxLevels, levels);
  }
  if (vignetting != nullptr && vignetting->enabled()) {
    vignetting->apply(gray, levels_[0]);
  } else {
    gray.copyTo(levels_[0]);
  }
  if (normalise.window >= 3) normalise_level0(normalise);
  for (int l = 1; l < levels; ++l) {
    const auto i = static_cast<std::size_t>(l);
    cv::pyrDown(levels_[i - 1], levels_[i]);
  }
  count_ = levels;
}

void ImagePyramid::normalise_level0(const LocalNormalisation& n) {
  cv::Mat& img = levels_[0];
  cv::boxFilter(img, mean_, CV_32F, cv::Size(n.window, n.window), cv::Point(-1, -1), true, cv::BORDER_REFLECT);
  // The floor scales with the image (and half a grey level keeps a black image finite): the result does
  // not change when the whole image gets brighter or darker.
  const auto offset = static_cast<float>(n.floor * cv::mean(img)[0] + 0.5);
  const auto level = static_cast<float>(n.level);
  for (int y = 0; y < img.rows; ++y) {
    std::uint8_t* p = img.ptr<std::uint8_t>(y);
    const float* m = mean_.ptr<float>(y);
    for (int x = 0; x < img.cols; ++x) {
      const float v = level * static_cast<float>(p[x]) / (m[x] + offset) + 0.5F;  // ≥ 0.5: rounds to nearest
      p[x] = static_cast<std::uint8_t>(v < 255.F ? v : 255.F);
    }
  }
}

Vignetting::Vignetting(const std::vector<double>& k, int width, int height, double cx, double cy)
    : width_(width), height_(height) {
  if (k.empty()) return;
  if (k.size() > 3) {
    fail(ErrorCode::kConfig, "sensors.camera.vignetting: takes at most 3 values (k1 k2 k3), got {}", k.size());
  }
  const double norm = cx * cx + cy * cy;
  if (!(norm > 0.0) || width < 1 || height < 1) {
    fail(ErrorCode::kConfig, "sensors.camera.vignetting: needs a principal point inside the image");
  }
  gain_.resize(static_cast<std::size_t>(width) * static_cast<std::size_t>(height));
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const double r2 = ((x - cx) * (x - cx) + (y - cy) * (y - cy)) / norm;
      double v = 1.0, rp = 1.0;
      for (double ki : k) {
        rp *= r2;
        v += ki * rp;
      }
      if (!(v >= 0.1 && v <= 1.5)) {
        fail(ErrorCode::kConfig,
             "sensors.camera.vignetting: V = {:.3f} at pixel ({}, {}), outside [0.1, 1.5]; check the coefficients "
             "(k1 k2 k3 of V = 1 + k1 r^2 + k2 r^4 + k3 r^6, r = 1 at pixel (0, 0))",
             v, x, y);
      }
      gain_[static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)] =
          static_cast<std::uint16_t>(std::lround(4096.0 / v));
    }
  }
}

void Vignetting::apply(const cv::Mat& in, cv::Mat& out) const {
  if (in.type() != CV_8UC1 || in.cols != width_ || in.rows != height_) {
    fail(ErrorCode::kBadData, "vignetting: expected an 8-bit mono {}x{} image", width_, height_);
  }
  out.create(height_, width_, CV_8UC1);
  for (int y = 0; y < height_; ++y) {
    const std::uint8_t* src = in.ptr<std::uint8_t>(y);
    std::uint8_t* dst = out.ptr<std::uint8_t>(y);
    const std::uint16_t* g = gain_.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(width_);
    for (int x = 0; x < width_; ++x) {
      const std::uint32_t v = (static_cast<std::uint32_t>(src[x]) * g[x] + 2048U) >> 12U;
      dst[x] = static_cast<std::uint8_t>(v > 255U ? 255U : v);
    }
  }
}

float shi_tomasi_score(const cv::Mat& img, int u, int v) {
  constexpr int kHalf = kPatchSize / 2;
  if (u - kHalf - 1 < 0 || v - kHalf - 1 < 0 || u + kHalf + 1 >= img.cols || v + kHalf + 1 >= img.rows) {
    return 0.F;
  }
  float xx = 0.F, yy = 0.F, xy = 0.F;
  for (int y = v - kHalf; y < v + kHalf; ++y) {
    const std::uint8_t* row = img.ptr<std::uint8_t>(y);
    const std::uint8_t* up = img.ptr<std::uint8_t>(y - 1);
    const std::uint8_t* down = img.ptr<std::uint8_t>(y + 1);
    for (int x = u - kHalf; x < u + kHalf; ++x) {
      const float dx = 0.5F * (static_cast<float>(row[x + 1]) - static_cast<float>(row[x - 1]));
      const float dy = 0.5F * (static_cast<float>(down[x]) - static_cast<float>(up[x]));
      xx += dx * dx;
      yy += dy * dy;
      xy += dx * dy;
    }
  }
  const float n = static_cast<float>(kPatchArea);
  xx /= n;
  yy /= n;
  xy /= n;
  return 0.5F * (xx + yy - std::sqrt((xx - yy) * (xx - yy) + 4.F * xy * xy));
}

float ncc(const float* a, const float* b, int n) {
  float ma = 0.F, mb = 0.F;
  for (int i = 0; i < n; ++i) {
    ma += a[i];
    mb += b[i];
  }
  ma /= static_cast<float>(n);
  mb /= static_cast<float>(n);
  float ab = 0.F, aa = 0.F, bb = 0.F;
  for (int i = 0; i < n; ++i) {
    const float da = a[i] - ma, db = b[i] - mb;
    ab += da * db;
    aa += da * da;
    bb += db * db;
  }
  const float denom = std::sqrt(aa * bb);
  return denom > 1e-6F ? ab / denom : 0.F;
}

}  // namespace hylivo::vio
