#pragma once
// The camera step chosen by `frontend:` (DESIGN.md §5-6). One switch, extended
// by each visual module when it lands.
#include <memory>

#include <hylivo/lio/visual_updater.hpp>
#include <hylivo/pipeline/config.hpp>

namespace hylivo::pipeline {

/// nullptr for Frontend::kLio (LiDAR-inertial only). Throws hylivo::Error
/// (kConfig) for a front-end that is not part of this build, kModelMissing when
/// its weights are missing.
std::unique_ptr<lio::VisualUpdater> make_visual_updater(const Config& config);

}  // namespace hylivo::pipeline
