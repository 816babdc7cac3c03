#include <hylivo/glue/matchers.hpp>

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

LightGlueMatcher::LightGlueMatcher(std::string name, LightGlueWeights weights, LightGlueOptions options)
    : name_(std::move(name)), glue_(std::move(weights), options) {}

void LightGlueMatcher::match(const features::Features& a, const features::Features& b,
                             std::vector<features::Match>& out) {
  out.clear();
  if (empty(a) || empty(b)) return;
  const int dim = glue_.weights().input_dim;
  glue_.match(view_a_.view(a, dim, name_), view_b_.view(b, dim, name_), result_);
  collect(result_, out);
}

SuperGlueMatcher::SuperGlueMatcher(SuperGlueWeights weights, SuperGlueOptions options)
    : glue_(std::move(weights), options) {}

void SuperGlueMatcher::match(const features::Features& a, const features::Features& b,
                             std::vector<features::Match>& out) {
  out.clear();
  if (empty(a) || empty(b)) return;
  const int dim = glue_.weights().dim;
  const SuperGlueImage ia{view_a_.view(a, dim, "superglue"), view_a_.scores(a)};
  const SuperGlueImage ib{view_b_.view(b, dim, "superglue"), view_b_.scores(b)};
  glue_.match(ia, ib, result_);
  collect(result_, out);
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
