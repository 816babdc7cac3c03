#pragma once
// Parameters of the feature extractors and matchers (YAML section `features:`),
// the paper's Table III values (../shared/DESIGN.md §6).
#include <string>

namespace hylivo::features {

/// OpenCV ORB (cv::ORB::create arguments).
struct OrbConfig {
  int max_features = 1000;
  int levels = 8;
  double scale_factor = 1.2;
  int edge_threshold = 31;  ///< px
  int fast_threshold = 20;
  int patch_size = 31;  ///< px
};
template <class V>
void fields(V& v, OrbConfig& c) {
  v("max_features", c.max_features, "maximum number of ORB features");
  v("levels", c.levels, "pyramid levels");
  v("scale_factor", c.scale_factor, "pyramid scale between levels");
  v("edge_threshold", c.edge_threshold, "border where no features are detected (px)");
  v("fast_threshold", c.fast_threshold, "FAST corner threshold");
  v("patch_size", c.patch_size, "size of the oriented BRIEF patch (px)");
}

/// Brute-force Hamming matching of binary descriptors.
struct HammingConfig {
  bool mutual_check = true;  ///< keep a pair only if each is the other's nearest
  double ratio = 0.0;        ///< Lowe ratio test best < ratio * second (0: off)
  int max_distance = 256;    ///< reject matches with a larger Hamming distance (bits)
};
template <class V>
void fields(V& v, HammingConfig& c) {
  v("mutual_check", c.mutual_check, "keep only mutual nearest neighbours");
  v("ratio", c.ratio, "ratio test: best distance < ratio * second best (0: off)");
  v("max_distance", c.max_distance, "largest accepted Hamming distance (bits)");
}

/// SuperPoint post-processing (MagicLeap reference).
struct SuperPointConfig {
  double threshold = 0.015;  ///< heatmap confidence
  int nms_radius = 4;        ///< px (grid NMS window 2r+1)
  int border = 4;            ///< px removed at the image border
  int top_k = 0;             ///< keep the best k (0: all)
  int input_width = 640;     ///< network input; other images are resized
  int input_height = 480;
};
template <class V>
void fields(V& v, SuperPointConfig& c) {
  v("threshold", c.threshold, "heatmap confidence threshold");
  v("nms_radius", c.nms_radius, "non-maximum suppression radius (px)");
  v("border", c.border, "border removed (px)");
  v("top_k", c.top_k, "keep the k best keypoints (0: all)");
  v("input_width", c.input_width, "network input width (multiple of 8)");
  v("input_height", c.input_height, "network input height (multiple of 8)");
}

/// XFeat post-processing (verlab reference, detectAndCompute).
struct XFeatConfig {
  double threshold = 0.001;  ///< keypoint heatmap threshold (paper; the reference code uses 0.05)
  int top_k = 4096;
  std::string backend = "native";  ///< native (hylivo's kernels, xfeat_net.hpp) or opencv (OpenCV DNN)
};
template <class V>
void fields(V& v, XFeatConfig& c) {
  v("threshold", c.threshold, "keypoint heatmap threshold (paper 0.001, reference code 0.05)");
  v("top_k", c.top_k, "keep the k best keypoints");
  v("backend", c.backend, "network runtime: native (hylivo's kernels, 2-3x faster) or opencv (OpenCV DNN); same outputs within the reference tolerance");
}

/// Mutual nearest neighbour matching of unit float descriptors.
struct MnnConfig {
  double min_cossim = -1.0;  ///< also require cosine similarity > this (-1: off)
};
template <class V>
void fields(V& v, MnnConfig& c) {
  v("min_cossim", c.min_cossim, "minimum cosine similarity of a match (-1: no filter; reference match() uses 0.82)");
}

struct FeaturesConfig {
  std::string model_dir;  ///< empty: $HYLIVO_MODELS_DIR, then the default search path
  int threads = 0;        ///< OpenCV/DNN/GEMM threads (0: leave the library default)
  OrbConfig orb;
  HammingConfig hamming;
  SuperPointConfig superpoint;
  XFeatConfig xfeat;
  MnnConfig mnn;
};

template <class V>
void fields(V& v, FeaturesConfig& c) {
  v("model_dir", c.model_dir, "directory with the model weights, searched first (then $HYLIVO_MODELS_DIR, the user cache, the models/ of the repository)");
  v("threads", c.threads, "threads of OpenCV DNN, the native XFeat network and matching (0: library default)");
  v("orb", c.orb, "");
  v("hamming", c.hamming, "");
  v("superpoint", c.superpoint, "");
  v("xfeat", c.xfeat, "");
  v("mnn", c.mnn, "");
}

}  // namespace hylivo::features
