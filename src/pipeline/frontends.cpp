#include "frontends.hpp"

#include <hylivo/common/error.hpp>
#include <hylivo/config/fields.hpp>
#include <hylivo/hybrid/hybrid_updater.hpp>
#include <hylivo/vio/sparse_direct.hpp>

namespace hylivo::pipeline {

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
      return hybrid::make_hybrid_updater(config::enum_name(config.frontend), config.sensors, config.vio,
                                         config.features, config.hybrid, config.glue);
  }
  fail(ErrorCode::kConfig, "frontend '{}' is not built yet in this hylivo; use 'frontend: lio' (LiDAR-inertial only)",
       config::enum_name(config.frontend));
}

}  // namespace hylivo::pipeline
