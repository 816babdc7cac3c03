#pragma once
// Helpers of the fidelity tests: reading reference tensors and comparing.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <hylivo/features/safetensors.hpp>
#include <hylivo/glue/nn.hpp>

namespace hylivo::glue::testing {

inline std::string testdata(const std::string& relative) { return std::string(HYLIVO_SHARED_DIR) + "/testdata/" + relative; }

/// A float tensor viewed as rows x cols (the product of the leading dimensions x the last).
inline MatrixRM matrix(const features::SafeTensors& f, const std::string& name) {
  const auto& shape = f.info(name).shape;
  const auto data = f.f32(name);
  const Eigen::Index cols = shape.empty() ? 1 : shape.back();
  return Eigen::Map<const MatrixRM>(data.data(), static_cast<Eigen::Index>(data.size()) / cols, cols);
}

inline std::vector<int> ints(const features::SafeTensors& f, const std::string& name) {
  const auto data = f.i64(name);
  return {data.begin(), data.end()};
}

inline std::vector<float> floats(const features::SafeTensors& f, const std::string& name) {
  const auto data = f.f32(name);
  return {data.begin(), data.end()};
}

inline float max_abs_diff(const CRef& a, const CRef& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) return std::numeric_limits<float>::infinity();
  return (a - b).cwiseAbs().maxCoeff();
}

inline float max_abs_diff(const std::vector<float>& a, const std::vector<float>& b) {
  if (a.size() != b.size()) return std::numeric_limits<float>::infinity();
  float worst = 0.F;
  for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, std::abs(a[i] - b[i]));
  return worst;
}

}  // namespace hylivo::glue::testing
