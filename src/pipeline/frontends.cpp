#include "frontends.hpp"

#include <hylivo/common/error.hpp>
#include <hylivo/hybrid/hybrid_updater.hpp>
#include <hylivo/vio/sparse_direct.hpp>

namespace hylivo::pipeline {

namespace {
const char* frontend_name(Frontend f) {
  for (const auto& [value, name] : enum_names(Frontend{})) {
    if (value == f) return name;
  }
  return "?";
}
}  // namespace

std::unique_ptr<lio::VisualUpdater> make_visual_updater(const Config& config) {
  switch (config.frontend) {
    case Frontend::kLio:
      return nullptr;
    case Frontend::kSd:
      return std::make_unique<vio::SparseDirectUpdater>(config.sensors, config.vio);
    case Frontend::kOrbHd:
    case Frontend::kSpSg:
    case Frontend::kSpLg:
    case Frontend::kXfeatMnn:
    case Frontend::kXfeatLg:
      return hybrid::make_hybrid_updater(frontend_name(config.frontend), config.sensors, config.vio,
                                         config.features, config.hybrid);
  }
  fail(ErrorCode::kConfig, "frontend '{}' is not built yet in this hylivo; use 'frontend: lio' (LiDAR-inertial only)",
       frontend_name(config.frontend));
}

}  // namespace hylivo::pipeline
