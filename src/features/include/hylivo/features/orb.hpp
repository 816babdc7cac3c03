#pragma once
// ORB (OpenCV) extractor and brute-force Hamming matcher (paper Table III).
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/features2d.hpp>

#include <hylivo/features/config.hpp>
#include <hylivo/features/features.hpp>

namespace hylivo::features {

class OrbExtractor final : public Extractor {
 public:
  explicit OrbExtractor(const OrbConfig& config);
  void extract(const cv::Mat& image, Features& out) override;
  [[nodiscard]] std::string name() const override { return "orb"; }

 private:
  cv::Ptr<cv::ORB> orb_;
  cv::Mat gray_;
  std::vector<cv::KeyPoint> cv_keypoints_;
};

/// Brute force over all pairs with popcount; optional mutual check and ratio
/// test. Confidence = 1 - distance / descriptor bits.
class HammingMatcher final : public Matcher {
 public:
  explicit HammingMatcher(const HammingConfig& config);
  void match(const Features& a, const Features& b, std::vector<Match>& out) override;
  [[nodiscard]] std::string name() const override { return "hamming"; }

 private:
  struct Best {
    int index = -1;
    int distance = 0;
    int second = 0;
  };
  /// Row i's nearest and second nearest of B, and column j's nearest of A, after the distance of (i, j).
  [[gnu::always_inline]] void fold(int i, int j, int d) {
    Best& bi = best_of_a_[static_cast<std::size_t>(i)];
    if (d < bi.distance) {
      bi.second = bi.distance;
      bi.distance = d;
      bi.index = j;
    } else if (d < bi.second) {
      bi.second = d;
    }
    Best& bj = best_of_b_[static_cast<std::size_t>(j)];
    if (d < bj.distance) {
      bj.distance = d;
      bj.index = i;
    }
  }
  void nearest_popcnt(const cv::Mat& da, const cv::Mat& db);
  void nearest_portable(const cv::Mat& da, const cv::Mat& db);

  HammingConfig config_;
  std::vector<Best> best_of_a_;
  std::vector<Best> best_of_b_;
};

/// Hamming distance of two binary descriptors of `bytes` bytes.
int hamming_distance(const std::uint8_t* a, const std::uint8_t* b, int bytes);

}  // namespace hylivo::features
