#pragma once
// Parameters of the transformer matchers (YAML section `glue:` where the
// pipeline nests it). Defaults: the reference implementations and the paper
// (match confidence 0.1 for LightGlue, 0.2 for SuperGlue).
namespace hylivo::glue {

struct LightGlueConfig {
  double depth_confidence = 0.95;  ///< early stop ratio (<= 0: off)
  double width_confidence = 0.99;  ///< prune below matchability 1 - this (<= 0: off)
  double filter_threshold = 0.1;   ///< minimum match score
  int max_keypoints = 0;           ///< match only the best-scoring keypoints of each image (<= 0: all)
};
template <class V>
void fields(V& v, LightGlueConfig& c) {
  v("depth_confidence", c.depth_confidence, "adaptive depth: stop when this fraction of points is confident (<= 0: off)");
  v("width_confidence", c.width_confidence, "adaptive width: prune points with matchability <= 1 - this (<= 0: off)");
  v("filter_threshold", c.filter_threshold, "minimum score of a mutual match");
  v("max_keypoints", c.max_keypoints,
    "match only this many best-scoring keypoints per image (<= 0: all; the cost grows with its square)");
}

struct SuperGlueConfig {
  int sinkhorn_iterations = 100;
  double match_threshold = 0.2;
  int max_keypoints = 0;  ///< match only the best-scoring keypoints of each image (<= 0: all)
};
template <class V>
void fields(V& v, SuperGlueConfig& c) {
  v("sinkhorn_iterations", c.sinkhorn_iterations, "iterations of the log-space Sinkhorn algorithm");
  v("match_threshold", c.match_threshold, "minimum score of a mutual match");
  v("max_keypoints", c.max_keypoints, "match only this many best-scoring keypoints per image (<= 0: all)");
}

struct GlueConfig {
  LightGlueConfig lightglue;    ///< SuperPoint-LightGlue
  /// LighterGlue for XFeat: XFeat gives up to 4096 keypoints, and the
  /// transformer costs ≈ 1.9 s per frame on 2 cores at that size; 1024 keeps
  /// the best quarter.
  LightGlueConfig lighterglue{0.95, 0.99, 0.1, 1024};
  SuperGlueConfig superglue;
};
template <class V>
void fields(V& v, GlueConfig& c) {
  v("lightglue", c.lightglue, "");
  v("lighterglue", c.lighterglue, "");
  v("superglue", c.superglue, "");
}

}  // namespace hylivo::glue
