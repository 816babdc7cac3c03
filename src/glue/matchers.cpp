#include <hylivo/glue/matchers.hpp>

#include <algorithm>

#include <hylivo/common/error.hpp>
#include <hylivo/glue/weights_file.hpp>

namespace hylivo::glue {

namespace {

void collect(const MatchResult& result, std::vector<features::Match>& out) {
  out.clear();
  for (std::size_t i = 0; i < result.matches0.size(); ++i) {
    if (result.matches0[i] >= 0) out.push_back({static_cast<int>(i), result.matches0[i], result.scores0[i]});
  }
}

bool empty(const features::Features& f) { return f.keypoints.empty(); }

}  // namespace

GlueImage FeatureView::view(const features::Features& f, int expected_dim, const std::string& matcher) {
  const auto n = static_cast<Eigen::Index>(f.keypoints.size());
  const cv::Mat& d = f.descriptors;
  if (d.type() != CV_32F || d.rows != n || d.cols != expected_dim) {
    fail(ErrorCode::kBadData, "{} needs {} float descriptors of size {} (one per keypoint), got {}x{} of OpenCV type "
         "{}: pair it with an extractor of that descriptor size", matcher, n, expected_dim, d.rows, d.cols, d.type());
  }
  if (f.image_size.width <= 0 || f.image_size.height <= 0) {
    fail(ErrorCode::kBadData, "{}: Features::image_size is {}x{}; the extractor must set it", matcher,
         f.image_size.width, f.image_size.height);
  }
  MapRM k = keypoints_.view(n, 2);
  for (Eigen::Index i = 0; i < n; ++i) {
    k(i, 0) = f.keypoints[static_cast<std::size_t>(i)].x;
    k(i, 1) = f.keypoints[static_cast<std::size_t>(i)].y;
  }
  const float* desc = d.ptr<float>(0);
  if (!d.isContinuous()) {
    MapRM copy = descriptors_.view(n, expected_dim);
    for (int r = 0; r < d.rows; ++r) copy.row(r) = Eigen::Map<const Eigen::RowVectorXf>(d.ptr<float>(r), d.cols);
    desc = copy.data();
  }
  return {{k.data(), n, 2}, {desc, n, expected_dim},
          static_cast<float>(f.image_size.width), static_cast<float>(f.image_size.height)};
}

Eigen::Map<const Eigen::VectorXf> FeatureView::scores(const features::Features& f) {
  auto s = scores_.vec(static_cast<Eigen::Index>(f.keypoints.size()));
  for (Eigen::Index i = 0; i < s.size(); ++i) s(i) = f.keypoints[static_cast<std::size_t>(i)].score;
  return {s.data(), s.size()};
}

const features::Features& KeypointCap::apply(const features::Features& f, int max_keypoints) {
  const auto n = static_cast<int>(f.keypoints.size());
  capped_ = max_keypoints > 0 && n > max_keypoints;
  if (!capped_) return f;
  kept_.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) kept_[static_cast<std::size_t>(i)] = i;
  const auto by_score = [&](int x, int y) {
    const float sx = f.keypoints[static_cast<std::size_t>(x)].score;
    const float sy = f.keypoints[static_cast<std::size_t>(y)].score;
    return sx != sy ? sx > sy : x < y;
  };
  std::nth_element(kept_.begin(), kept_.begin() + max_keypoints, kept_.end(), by_score);
  kept_.resize(static_cast<std::size_t>(max_keypoints));
  std::sort(kept_.begin(), kept_.end());
  subset_.image_size = f.image_size;
  subset_.keypoints.resize(kept_.size());
  subset_.descriptors.create(max_keypoints, f.descriptors.cols, f.descriptors.type());
  for (int r = 0; r < max_keypoints; ++r) {
    const int i = kept_[static_cast<std::size_t>(r)];
    subset_.keypoints[static_cast<std::size_t>(r)] = f.keypoints[static_cast<std::size_t>(i)];
    if (i < f.descriptors.rows) f.descriptors.row(i).copyTo(subset_.descriptors.row(r));
  }
  return subset_;
}

void uncap_matches(const KeypointCap& a, const KeypointCap& b, std::vector<features::Match>& matches) {
  for (features::Match& m : matches) {
    m.index_a = a.original(m.index_a);
    m.index_b = b.original(m.index_b);
  }
}

LightGlueMatcher::LightGlueMatcher(std::string name, LightGlueWeights weights, LightGlueOptions options,
                                   int max_keypoints)
    : name_(std::move(name)), glue_(std::move(weights), options), max_keypoints_(max_keypoints) {}

void LightGlueMatcher::match(const features::Features& a_in, const features::Features& b_in,
                             std::vector<features::Match>& out) {
  out.clear();
  if (empty(a_in) || empty(b_in)) return;
  const features::Features& a = cap_a_.apply(a_in, max_keypoints_);
  const features::Features& b = cap_b_.apply(b_in, max_keypoints_);
  const int dim = glue_.weights().input_dim;
  glue_.match(view_a_.view(a, dim, name_), view_b_.view(b, dim, name_), result_);
  collect(result_, out);
  uncap_matches(cap_a_, cap_b_, out);
}

SuperGlueMatcher::SuperGlueMatcher(SuperGlueWeights weights, SuperGlueOptions options, int max_keypoints)
    : glue_(std::move(weights), options), max_keypoints_(max_keypoints) {}

void SuperGlueMatcher::match(const features::Features& a_in, const features::Features& b_in,
                             std::vector<features::Match>& out) {
  out.clear();
  if (empty(a_in) || empty(b_in)) return;
  const features::Features& a = cap_a_.apply(a_in, max_keypoints_);
  const features::Features& b = cap_b_.apply(b_in, max_keypoints_);
  const int dim = glue_.weights().dim;
  const SuperGlueImage ia{view_a_.view(a, dim, "superglue"), view_a_.scores(a)};
  const SuperGlueImage ib{view_b_.view(b, dim, "superglue"), view_b_.scores(b)};
  glue_.match(ia, ib, result_);
  collect(result_, out);
  uncap_matches(cap_a_, cap_b_, out);
}

LightGlueWeights load_lightglue(const std::string& path) {
  TensorMap tensors = load_tensor_map(path);
  if (is_onnx_export(tensors)) tensors = from_lightglue_onnx(tensors);
  return LightGlueWeights::from_tensors(rename_legacy_lightglue(std::move(tensors)));
}

SuperGlueWeights load_superglue(const std::string& path, int heads) {
  return SuperGlueWeights::from_tensors(load_tensor_map(path), heads);
}

}  // namespace hylivo::glue
