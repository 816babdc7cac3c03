#pragma once
// Drives a LioEstimator directly from a synthetic world in LIO-only mode (one
// step per scan end): for tests and the benchmark that need the filter state.
#include <functional>
#include <vector>

#include <hylivo/lio/estimator.hpp>
#include <hylivo/lio/testing/synthetic_world.hpp>

namespace hylivo::lio::testing {

/// Called after each step with the estimator and that step's statistics.
using StepCallback = std::function<void(const LioEstimator&, const FrameStats&)>;

/// Plays `duration_s` of `world` through `lio`; returns the number of steps.
int drive_lio(SyntheticWorld& world, double duration_s, LioEstimator& lio, const StepCallback& on_step);

}  // namespace hylivo::lio::testing
