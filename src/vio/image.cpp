#include <hylivo/vio/image.hpp>

#include <cmath>

#include <opencv2/imgproc.hpp>

#include <hylivo/common/error.hpp>

namespace hylivo::vio {

void ImagePyramid::build(const cv::Mat& gray, int levels) {
  if (gray.type() != CV_8UC1) fail(ErrorCode::kBadData, "image pyramid: expected an 8-bit mono image");
  if (levels < 1 || levels > kMaxLevels) {
    fail(ErrorCode::kConfig, "vio.pyramid_levels must be in [1, {}] (got {})", kMaxLevels, levels);
  }
  gray.copyTo(levels_[0]);
  for (int l = 1; l < levels; ++l) {
    const auto i = static_cast<std::size_t>(l);
    cv::pyrDown(levels_[i - 1], levels_[i]);
  }
  count_ = levels;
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
