#include <hylivo/features/pairs.hpp>

#include <array>

#include <hylivo/common/error.hpp>

namespace hylivo::features {

namespace {
// Matcher names superglue / lightglue / lighterglue are registered by the glue module.
constexpr std::array kPairs{
    PairSpec{"orb_hd", "orb", "hamming", {}},
    PairSpec{"sp_sg", "superpoint", "superglue", {"superpoint", "superglue_outdoor"}},
    PairSpec{"sp_lg", "superpoint", "lightglue", {"superpoint", "superpoint_lightglue"}},
    PairSpec{"xfeat_mnn", "xfeat", "mnn", {"xfeat", ""}},
    PairSpec{"xfeat_lg", "xfeat", "lighterglue", {"xfeat", "lighterglue"}},
};
}  // namespace

std::span<const PairSpec> pair_specs() { return kPairs; }

const PairSpec& find_pair(std::string_view name) {
  for (const PairSpec& pair : kPairs) {
    if (pair.name == name) return pair;
  }
  std::string known;
  for (const PairSpec& pair : kPairs) {
    if (!known.empty()) known += ", ";
    known += pair.name;
  }
  fail(ErrorCode::kConfig, "unknown feature pair '{}'; known pairs: {}", name, known);
}

}  // namespace hylivo::features
