#pragma once
// The extractor + matcher pairs the benchmark compares (paper Table II); their
// names are the `frontend:` names of the pipeline config.
#include <array>
#include <span>
#include <string>
#include <string_view>

namespace hylivo::features {

struct PairSpec {
  std::string_view name;       ///< frontend name, e.g. "xfeat_mnn"
  std::string_view extractor;  ///< registry name of the extractor
  std::string_view matcher;    ///< registry name of the matcher
  std::array<std::string_view, 2> models{};  ///< keys of the models it needs (models.hpp; empty: none)
};

/// orb_hd, sp_sg, sp_lg, xfeat_mnn, xfeat_lg.
std::span<const PairSpec> pair_specs();

/// Throws hylivo::Error(kConfig) naming the known pairs for an unknown name.
const PairSpec& find_pair(std::string_view name);

}  // namespace hylivo::features
