#pragma once
// The one interface of the visual front-ends (../shared/DESIGN.md §6-7):
//   extract(image)          -> keypoints (x, y, score) + descriptors
//   match(A, B)             -> index pairs with confidence
// Extractors and matchers are created by name from the registry
// (hylivo/features/registry.hpp); a configuration names a pair.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

namespace hylivo::features {

struct Keypoint {
  float x = 0.F;  ///< column, pixels of the image given to extract()
  float y = 0.F;  ///< row
  float score = 0.F;
};

struct Features {
  std::vector<Keypoint> keypoints;
  /// One row per keypoint: CV_32F (learned, L2-normalised) or CV_8U (binary, ORB).
  cv::Mat descriptors;
  cv::Size image_size;  ///< size of the image the keypoints refer to
};

struct Match {
  int index_a = -1;
  int index_b = -1;
  float confidence = 0.F;
};

class Extractor {
 public:
  virtual ~Extractor() = default;
  /// `image`: CV_8UC1 or CV_8UC3 (BGR), any size (learned models resize to
  /// their input and scale keypoints back to `image`'s pixels).
  virtual void extract(const cv::Mat& image, Features& out) = 0;
  [[nodiscard]] virtual std::string name() const = 0;
};

class Matcher {
 public:
  virtual ~Matcher() = default;
  /// Matches a against b; `out` is cleared first. Must not allocate per call in
  /// the steady state (reuse internal buffers).
  virtual void match(const Features& a, const Features& b, std::vector<Match>& out) = 0;
  /// The matches of match() whose index_a is in `rows_a` (sorted ascending,
  /// no repeats), in the same order: a matcher may compute fewer similarities
  /// (MNN does); this default runs match() and filters.
  virtual void match_rows(const Features& a, std::span<const int> rows_a, const Features& b, std::vector<Match>& out);
  [[nodiscard]] virtual std::string name() const = 0;
};

}  // namespace hylivo::features
