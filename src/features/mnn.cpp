#include <hylivo/features/mnn.hpp>

#include <algorithm>

#include <opencv2/core/utility.hpp>

#include <hylivo/common/error.hpp>

namespace hylivo::features {

MnnMatcher::MnnMatcher(const MnnConfig& config, int threads, GemmKernel kernel)
    : config_(config), stripes_(threads > 0 ? threads : std::max(1, cv::getNumThreads())), kernel_(kernel) {
  if (config.min_cossim > 1.0) {
    fail(ErrorCode::kConfig, "features.mnn.min_cossim must be <= 1 (-1: no filter), got {}", config.min_cossim);
  }
}

void MnnMatcher::match(const Features& a, const Features& b, std::vector<Match>& out) {
  out.clear();
  const cv::Mat& da = a.descriptors;
  const cv::Mat& db = b.descriptors;
  if (da.empty() || db.empty()) return;
  if (da.type() != CV_32F || db.type() != CV_32F || da.cols != db.cols || !da.isContinuous() || !db.isContinuous()) {
    fail(ErrorCode::kBadData,
         "mnn matcher needs continuous float (CV_32F) descriptors of equal width; got types {}/{} widths {}/{}",
         da.type(), db.type(), da.cols, db.cols);
  }
  workspace_.compute(da.ptr<float>(), da.rows, db.ptr<float>(), db.rows, da.cols, stripes_, kernel_, argmax_);
  const bool filter = config_.min_cossim > 0.0;
  const auto min_sim = static_cast<float>(config_.min_cossim);
  for (int i = 0; i < da.rows; ++i) {
    const std::int32_t j = argmax_.row_arg[static_cast<std::size_t>(i)];
    if (j < 0 || argmax_.col_arg[static_cast<std::size_t>(j)] != i) continue;
    const float s = argmax_.row_best[static_cast<std::size_t>(i)];
    if (filter && !(s > min_sim)) continue;
    out.push_back(Match{i, j, s});
  }
}

}  // namespace hylivo::features
