#include <hylivo/glue/tensor_map.hpp>

#include <fmt/ranges.h>

#include <hylivo/common/error.hpp>

namespace hylivo::glue {

const Tensor& TensorMap::at(const std::string& name) const {
  const auto it = tensors.find(name);
  if (it == tensors.end()) {
    fail(ErrorCode::kModelMissing, "weights '{}' have no parameter '{}': the file is not a model of this kind",
         source, name);
  }
  return it->second;
}

int TensorMap::count_indexed(const std::string& prefix) const {
  int count = 0;
  for (;;) {
    const std::string key = prefix + std::to_string(count) + ".";
    const auto it = tensors.lower_bound(key);
    if (it == tensors.end() || it->first.compare(0, key.size(), key) != 0) return count;
    ++count;
  }
}

MatrixRM TensorMap::matrix(const std::string& name, int in) const {
  const Tensor& t = at(name);
  const bool is_matrix = t.shape.size() == 2 || (t.shape.size() == 3 && t.shape[2] == 1);
  if (!is_matrix || (in > 0 && t.shape[1] != in)) {
    fail(ErrorCode::kModelMissing, "weights '{}': parameter '{}' has shape [{}], expected [out, {}]", source, name,
         fmt::join(t.shape, ", "), in > 0 ? std::to_string(in) : std::string("in"));
  }
  return Eigen::Map<const MatrixRM>(t.values.data(), t.shape[0], t.shape[1]);
}

Eigen::RowVectorXf TensorMap::vector(const std::string& name, int size) const {
  const Tensor& t = at(name);
  if (t.shape.size() != 1 || (size > 0 && t.shape[0] != size)) {
    fail(ErrorCode::kModelMissing, "weights '{}': parameter '{}' has shape [{}], expected [{}]", source, name,
         fmt::join(t.shape, ", "), size > 0 ? std::to_string(size) : std::string("n"));
  }
  return Eigen::Map<const Eigen::RowVectorXf>(t.values.data(), t.shape[0]);
}

Linear TensorMap::linear(const std::string& prefix, int in) const {
  Linear layer{matrix(prefix + ".weight", in), {}};
  layer.bias = vector(prefix + ".bias", static_cast<int>(layer.weight.rows()));
  return layer;
}

float TensorMap::scalar(const std::string& name) const {
  const Tensor& t = at(name);
  if (t.values.size() != 1) {
    fail(ErrorCode::kModelMissing, "weights '{}': parameter '{}' has {} values, expected a scalar", source, name,
         t.values.size());
  }
  return t.values[0];
}

}  // namespace hylivo::glue
