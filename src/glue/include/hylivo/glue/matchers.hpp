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

class LightGlueMatcher final : public features::Matcher {
 public:
  LightGlueMatcher(std::string name, LightGlueWeights weights, LightGlueOptions options);
  void match(const features::Features& a, const features::Features& b, std::vector<features::Match>& out) override;
  [[nodiscard]] std::string name() const override { return name_; }
  [[nodiscard]] LightGlue& network() { return glue_; }
  /// Full result of the last match() (per-point matches, layers run, pruning).
  [[nodiscard]] const MatchResult& result() const { return result_; }

 private:
  std::string name_;
  LightGlue glue_;
  FeatureView view_a_, view_b_;
  MatchResult result_;
};

class SuperGlueMatcher final : public features::Matcher {
 public:
  SuperGlueMatcher(SuperGlueWeights weights, SuperGlueOptions options);
  void match(const features::Features& a, const features::Features& b, std::vector<features::Match>& out) override;
  [[nodiscard]] std::string name() const override { return "superglue"; }
  [[nodiscard]] SuperGlue& network() { return glue_; }
  [[nodiscard]] const MatchResult& result() const { return result_; }

 private:
  SuperGlue glue_;
  FeatureView view_a_, view_b_;
  MatchResult result_;
};

/// Loads LightGlue weights from a .safetensors file with official names, or
/// with the ONNX initializer names of a LighterGlue export.
LightGlueWeights load_lightglue(const std::string& path);
SuperGlueWeights load_superglue(const std::string& path, int heads = 4);

}  // namespace hylivo::glue
