#pragma once
// The transformer matchers behind the features::Matcher interface. Keypoints
// are in the pixels of Features::image_size (LightGlue and SuperGlue normalise
// them by that size); descriptors are CV_32F rows.
#include <memory>
#include <string>
#include <vector>

#include <hylivo/features/features.hpp>
#include <hylivo/glue/lightglue.hpp>
#include <hylivo/glue/superglue.hpp>

namespace hylivo::glue {

// A matcher keeps its workspaces between calls: use one instance per thread.

/// Keypoints [N, 2] and descriptors [N, D] of one Features as Eigen views
/// (copies only what is not already a contiguous float matrix).
class FeatureView {
 public:
  GlueImage view(const features::Features& f, int expected_dim, const std::string& matcher);
  Eigen::Map<const Eigen::VectorXf> scores(const features::Features& f);

 private:
  Buffer keypoints_, descriptors_, scores_;
};

/// Keeps the `max_keypoints` highest-scoring keypoints of an image (ties: lower
/// index first; kept in their original order) before a transformer matcher,
/// whose cost grows with the square of the point count. Buffers are reused.
class KeypointCap {
 public:
  /// `f` itself when it has at most `max_keypoints` points (or max <= 0), else the subset.
  const features::Features& apply(const features::Features& f, int max_keypoints);
  /// Index in the original features of point i of the last apply().
  [[nodiscard]] int original(int i) const { return capped_ ? kept_[static_cast<std::size_t>(i)] : i; }

 private:
  features::Features subset_;
  std::vector<int> kept_;
  bool capped_ = false;
};

/// Maps matches on capped features back to the original indices.
void uncap_matches(const KeypointCap& a, const KeypointCap& b, std::vector<features::Match>& matches);

class LightGlueMatcher final : public features::Matcher {
 public:
  LightGlueMatcher(std::string name, LightGlueWeights weights, LightGlueOptions options, int max_keypoints = 0);
  void match(const features::Features& a, const features::Features& b, std::vector<features::Match>& out) override;
  [[nodiscard]] std::string name() const override { return name_; }
  [[nodiscard]] LightGlue& network() { return glue_; }
  /// Full result of the last match() (per-point matches, layers run, pruning).
  [[nodiscard]] const MatchResult& result() const { return result_; }

 private:
  std::string name_;
  LightGlue glue_;
  int max_keypoints_ = 0;
  KeypointCap cap_a_, cap_b_;
  FeatureView view_a_, view_b_;
  MatchResult result_;
};

class SuperGlueMatcher final : public features::Matcher {
 public:
  SuperGlueMatcher(SuperGlueWeights weights, SuperGlueOptions options, int max_keypoints = 0);
  void match(const features::Features& a, const features::Features& b, std::vector<features::Match>& out) override;
  [[nodiscard]] std::string name() const override { return "superglue"; }
  [[nodiscard]] SuperGlue& network() { return glue_; }
  [[nodiscard]] const MatchResult& result() const { return result_; }

 private:
  SuperGlue glue_;
  int max_keypoints_ = 0;
  KeypointCap cap_a_, cap_b_;
  FeatureView view_a_, view_b_;
  MatchResult result_;
};

/// Loads LightGlue weights from a .safetensors file with official names, or
/// with the ONNX initializer names of a LighterGlue export.
LightGlueWeights load_lightglue(const std::string& path);
SuperGlueWeights load_superglue(const std::string& path, int heads = 4);

}  // namespace hylivo::glue
