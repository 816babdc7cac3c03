#include <hylivo/features/orb.hpp>

#include <algorithm>
#include <array>
#include <cstring>
#include <limits>

#include <opencv2/imgproc.hpp>

#include <hylivo/common/error.hpp>
#include <hylivo/features/image_input.hpp>

namespace hylivo::features {

OrbExtractor::OrbExtractor(const OrbConfig& config) {
  if (config.max_features <= 0 || config.levels <= 0 || config.scale_factor <= 1.0 ||
      config.edge_threshold < 0 || config.fast_threshold <= 0 || config.patch_size < 2) {
    fail(ErrorCode::kConfig,
         "features.orb: invalid parameters (need max_features > 0, levels > 0, scale_factor > 1, "
         "edge_threshold >= 0, fast_threshold > 0, patch_size >= 2)");
  }
  orb_ = cv::ORB::create(config.max_features, static_cast<float>(config.scale_factor), config.levels,
                         config.edge_threshold, 0, 2, cv::ORB::HARRIS_SCORE, config.patch_size,
                         config.fast_threshold);
}

void OrbExtractor::extract(const cv::Mat& image, Features& out) {
  to_gray(image, gray_);
  cv_keypoints_.clear();
  orb_->detectAndCompute(gray_, cv::noArray(), cv_keypoints_, out.descriptors);
  out.keypoints.resize(cv_keypoints_.size());
  for (std::size_t i = 0; i < cv_keypoints_.size(); ++i) {
    const cv::KeyPoint& k = cv_keypoints_[i];
    out.keypoints[i] = Keypoint{k.pt.x, k.pt.y, k.response};
  }
  out.image_size = image.size();
}

namespace {

[[gnu::always_inline]] inline int distance_body(const std::uint8_t* a, const std::uint8_t* b, int bytes) {
  int distance = 0;
  int i = 0;
  for (; i + 8 <= bytes; i += 8) {
    std::uint64_t wa = 0;
    std::uint64_t wb = 0;
    std::memcpy(&wa, a + i, 8);
    std::memcpy(&wb, b + i, 8);
    distance += __builtin_popcountll(wa ^ wb);
  }
  for (; i < bytes; ++i) distance += __builtin_popcount(static_cast<unsigned>(a[i] ^ b[i]));
  return distance;
}

/// Distances of one row of A to every row of B: the hot loop, compiled twice
/// (with the POPCNT instruction where the CPU has it, and portable).
template <class Fold>
[[gnu::always_inline]] inline void row_body(const std::uint8_t* row_a, const cv::Mat& db, Fold&& fold) {
  for (int j = 0; j < db.rows; ++j) fold(j, distance_body(row_a, db.ptr<std::uint8_t>(j), db.cols));
}

bool has_popcnt() {
  static const bool available = __builtin_cpu_supports("popcnt");
  return available;
}

}  // namespace

int hamming_distance(const std::uint8_t* a, const std::uint8_t* b, int bytes) { return distance_body(a, b, bytes); }

HammingMatcher::HammingMatcher(const HammingConfig& config) : config_(config) {
  if (config.ratio < 0.0 || config.ratio > 1.0) {
    fail(ErrorCode::kConfig, "features.hamming.ratio must be in [0, 1] (0 disables the ratio test), got {}",
         config.ratio);
  }
}

template <class Fold>
[[gnu::always_inline]] inline void for_each_distance(const cv::Mat& da, const cv::Mat& db, Fold&& fold) {
  for (int i = 0; i < da.rows; ++i) {
    row_body(da.ptr<std::uint8_t>(i), db, [&](int j, int d) { fold(i, j, d); });
  }
}

/// The same for 32-byte descriptors (ORB's) in continuous rows: four words, no per-row pointer arithmetic.
template <class Fold>
[[gnu::always_inline]] inline void for_each_distance_32(const cv::Mat& da, const cv::Mat& db, Fold&& fold) {
  const std::uint8_t* b0 = db.ptr<std::uint8_t>(0);
  for (int i = 0; i < da.rows; ++i) {
    std::array<std::uint64_t, 4> wa{};
    std::memcpy(wa.data(), da.ptr<std::uint8_t>(i), 32);
    const std::uint8_t* b = b0;
    for (int j = 0; j < db.rows; ++j, b += 32) {
      std::array<std::uint64_t, 4> wb{};
      std::memcpy(wb.data(), b, 32);
      fold(i, j,
           __builtin_popcountll(wa[0] ^ wb[0]) + __builtin_popcountll(wa[1] ^ wb[1]) +
               __builtin_popcountll(wa[2] ^ wb[2]) + __builtin_popcountll(wa[3] ^ wb[3]));
    }
  }
}

__attribute__((target("popcnt"))) void HammingMatcher::nearest_popcnt(const cv::Mat& da, const cv::Mat& db) {
  if (db.cols == 32 && db.isContinuous()) {
    for_each_distance_32(da, db, [this](int i, int j, int d) { fold(i, j, d); });
  } else {
    for_each_distance(da, db, [this](int i, int j, int d) { fold(i, j, d); });
  }
}

void HammingMatcher::nearest_portable(const cv::Mat& da, const cv::Mat& db) {
  for_each_distance(da, db, [this](int i, int j, int d) { fold(i, j, d); });
}

void HammingMatcher::match(const Features& a, const Features& b, std::vector<Match>& out) {
  out.clear();
  const cv::Mat& da = a.descriptors;
  const cv::Mat& db = b.descriptors;
  if (da.empty() || db.empty()) return;
  if (da.type() != CV_8U || db.type() != CV_8U || da.cols != db.cols) {
    fail(ErrorCode::kBadData, "hamming matcher needs binary (CV_8U) descriptors of equal width; got types {}/{} widths {}/{}",
         da.type(), db.type(), da.cols, db.cols);
  }
  constexpr int kFar = std::numeric_limits<int>::max();
  best_of_a_.assign(static_cast<std::size_t>(da.rows), Best{-1, kFar, kFar});
  best_of_b_.assign(static_cast<std::size_t>(db.rows), Best{-1, kFar, kFar});
  if (has_popcnt()) {
    nearest_popcnt(da, db);
  } else {
    nearest_portable(da, db);
  }
  const float bits = static_cast<float>(8 * da.cols);
  for (int i = 0; i < da.rows; ++i) {
    const Best& bi = best_of_a_[static_cast<std::size_t>(i)];
    if (bi.index < 0 || bi.distance > config_.max_distance) continue;
    if (config_.mutual_check && best_of_b_[static_cast<std::size_t>(bi.index)].index != i) continue;
    if (config_.ratio > 0.0 && bi.second != kFar &&
        !(static_cast<double>(bi.distance) < config_.ratio * static_cast<double>(bi.second))) {
      continue;
    }
    out.push_back(Match{i, bi.index, 1.F - static_cast<float>(bi.distance) / bits});
  }
}

}  // namespace hylivo::features
