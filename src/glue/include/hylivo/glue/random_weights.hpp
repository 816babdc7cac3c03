#pragma once
// Seeded random state dicts with the official parameter names and shapes, for
// benchmarks and shape tests of full-size models whose trained weights are not
// available (values ~ U(-1/sqrt(in), 1/sqrt(in)) like PyTorch's default init).
#include <cstdint>

#include <hylivo/glue/tensor_map.hpp>

namespace hylivo::glue {

struct LightGlueShape {
  int input_dim = 256;
  int dim = 256;
  int heads = 4;
  int layers = 9;
};

struct SuperGlueShape {
  int dim = 256;
  int layer_pairs = 9;  ///< self + cross pairs
};

TensorMap random_lightglue_tensors(const LightGlueShape& shape, std::uint32_t seed);
TensorMap random_superglue_tensors(const SuperGlueShape& shape, std::uint32_t seed);

}  // namespace hylivo::glue
