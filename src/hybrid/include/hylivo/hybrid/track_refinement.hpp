#pragma once
// Sub-pixel refinement of a tracked keypoint by photometric alignment with the previous image.
//
// A matched keypoint is a detection of the current image; under small image motion (a few pixels per
// frame) detectors and descriptor matchers favour a detection at the previous pixel position, so the
// tracks lag the true motion (XFeat + MNN: 0.34 px at 1 px of motion, measured on the simulator's tunnel;
// ORB + Hamming: 0.1-0.2 px) and a feature-metric update integrates that lag into drift along a weak axis.
// Aligning a small square patch of the previous image around the previous position to the current image
// (translation, gain and offset; Gauss-Newton on bilinear samples, started at the detection) follows the
// image content itself.
#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

namespace hylivo::hybrid {

struct TrackRefinementOptions {
  int half_window = 4;         ///< the patch is (2 half_window + 1)^2 pixels
  int max_iterations = 8;
  double max_shift_px = 2.0;   ///< a result farther than this from the detection is not taken
  double min_zncc = 0.7;       ///< nor one whose aligned patches correlate less than this
  /// nor one where the patch's RMS intensity gradient along its weakest direction is below this (DN/px):
  /// a patch without texture in some direction does not fix the position along it
  double min_gradient_dn = 3.0;
};

/// Refines `position` (in `current`, started at the detection) of the content around `previous_position`
/// in `previous`; both images 8-bit single-channel of one size. Returns false, leaving `position`
/// unchanged, when the patch leaves an image, the alignment does not converge or fails a check.
bool refine_track(const cv::Mat& previous, const cv::Mat& current, const Eigen::Vector2d& previous_position,
                  Eigen::Vector2d& position, const TrackRefinementOptions& options = {});

}  // namespace hylivo::hybrid
