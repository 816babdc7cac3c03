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

namespace {
void check_descriptors(const cv::Mat& da, const cv::Mat& db) {
  if (da.type() != CV_32F || db.type() != CV_32F || da.cols != db.cols || !da.isContinuous() || !db.isContinuous()) {
    fail(ErrorCode::kBadData,
         "mnn matcher needs continuous float (CV_32F) descriptors of equal width; got types {}/{} widths {}/{}",
         da.type(), db.type(), da.cols, db.cols);
  }
}

/// Copies the listed rows of a row-major matrix (d floats per row) into `out`.
void gather_rows(const cv::Mat& m, const std::int32_t* rows, std::size_t n, std::vector<float>& out) {
  const auto d = static_cast<std::size_t>(m.cols);
  out.resize(n * d);
  for (std::size_t k = 0; k < n; ++k) std::copy_n(m.ptr<float>(rows[k]), d, out.data() + k * d);
}
}  // namespace

void MnnMatcher::match(const Features& a, const Features& b, std::vector<Match>& out) {
  out.clear();
  const cv::Mat& da = a.descriptors;
  const cv::Mat& db = b.descriptors;
  if (da.empty() || db.empty()) return;
  check_descriptors(da, db);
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

void MnnMatcher::match_rows(const Features& a, std::span<const int> rows_a, const Features& b,
                            std::vector<Match>& out) {
  out.clear();
  const cv::Mat& da = a.descriptors;
  const cv::Mat& db = b.descriptors;
  if (da.empty() || db.empty() || rows_a.empty()) return;
  check_descriptors(da, db);
  for (std::size_t k = 0; k < rows_a.size(); ++k) {
    if (rows_a[k] < 0 || rows_a[k] >= da.rows || (k > 0 && rows_a[k] <= rows_a[k - 1])) {
      fail(ErrorCode::kInternal, "mnn: match_rows needs ascending rows within [0, {}) (row {} at {})", da.rows,
           rows_a[k], k);
    }
  }
  // j*(i) for the listed rows (over every column of b, as match() does) ...
  gather_rows(da, rows_a.data(), rows_a.size(), rows_);
  workspace_.compute(rows_.data(), static_cast<int>(rows_a.size()), db.ptr<float>(), db.rows, da.cols, stripes_,
                     kernel_, argmax_);
  // ... then i*(j) over every row of a for the columns chosen. Every similarity is
  // computed by the same kernel sequence wherever it lies in a tile, and both sets
  // keep their order, so maxima and ties come out as in the full product.
  col_index_.clear();
  for (std::size_t k = 0; k < rows_a.size(); ++k) {
    if (argmax_.row_arg[k] >= 0) col_index_.push_back(argmax_.row_arg[k]);
  }
  std::sort(col_index_.begin(), col_index_.end());
  col_index_.erase(std::unique(col_index_.begin(), col_index_.end()), col_index_.end());
  if (col_index_.empty()) return;
  gather_rows(db, col_index_.data(), col_index_.size(), cols_);
  workspace_.compute(da.ptr<float>(), da.rows, cols_.data(), static_cast<int>(col_index_.size()), da.cols, stripes_,
                     kernel_, col_argmax_);
  const bool filter = config_.min_cossim > 0.0;
  const auto min_sim = static_cast<float>(config_.min_cossim);
  for (std::size_t k = 0; k < rows_a.size(); ++k) {
    const std::int32_t j = argmax_.row_arg[k];
    if (j < 0) continue;
    const auto c = static_cast<std::size_t>(std::lower_bound(col_index_.begin(), col_index_.end(), j) - col_index_.begin());
    if (col_argmax_.col_arg[c] != rows_a[k]) continue;
    const float s = argmax_.row_best[k];
    if (filter && !(s > min_sim)) continue;
    out.push_back(Match{rows_a[k], j, s});
  }
}

}  // namespace hylivo::features
