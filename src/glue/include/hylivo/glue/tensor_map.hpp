#pragma once
// Named float tensors (a model's state dict) and checked access by name.
// Weights are kept in the official PyTorch layout: a Linear / 1x1 Conv1d
// `weight` is [out, in] row-major.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <hylivo/glue/nn.hpp>

namespace hylivo::glue {

struct Tensor {
  std::vector<int64_t> shape;
  std::vector<float> values;  ///< row-major
};

/// State dict: official parameter name -> tensor. `source` names the file in errors.
struct TensorMap {
  std::map<std::string, Tensor> tensors;
  std::string source;

  [[nodiscard]] bool contains(const std::string& name) const { return tensors.count(name) != 0; }
  /// Throws kModelMissing naming the parameter and the file when absent.
  [[nodiscard]] const Tensor& at(const std::string& name) const;
  /// Number of consecutive indices i = 0, 1, ... for which some key starts with `prefix + i + "."`.
  [[nodiscard]] int count_indexed(const std::string& prefix) const;

  /// [out, in] matrix (a trailing kernel dimension of size 1 is accepted); checks `in` when > 0.
  [[nodiscard]] MatrixRM matrix(const std::string& name, int in = -1) const;
  /// 1-D vector; checks its length when `size` > 0.
  [[nodiscard]] Eigen::RowVectorXf vector(const std::string& name, int size = -1) const;
  [[nodiscard]] Linear linear(const std::string& prefix, int in = -1) const;
  [[nodiscard]] float scalar(const std::string& name) const;
};

}  // namespace hylivo::glue
