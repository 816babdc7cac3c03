#pragma once
// Image formation: ray casting per pixel and sub-exposure (motion blur by
// averaging sub-exposures along the trajectory), Lambertian shading under the
// illumination model, then the sensor: vignetting, exposure time and gain,
// shot and read noise, saturation (full well and ADC), response curve, 8 bit.
// Optional auto exposure. Deterministic: the noise of a pixel is a function of
// (seed, frame, pixel), rows are rendered into fixed slots.
#include <cstdint>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core/mat.hpp>

#include <hylivo/sim/camera_model.hpp>
#include <hylivo/sim/illumination.hpp>
#include <hylivo/sim/raycaster.hpp>
#include <hylivo/sim/texture.hpp>
#include <hylivo/sim/trajectory.hpp>

namespace hylivo::sim {

struct ExposureState {
  double exposure_s = 0.008;
  double gain = 1.0;
};

struct RenderedImage {
  cv::Mat image;              ///< CV_8UC1 or CV_8UC3 (BGR)
  double mean_signal = 0.0;   ///< mean linear signal before the response curve (0..1)
  double saturated = 0.0;     ///< fraction of saturated pixels
  int subexposures = 1;
  double blur_px = 0.0;       ///< longest blur streak: image motion over the exposure (centre, corners; median depth)
  double median_depth_m = 0.0;
};

class CameraSimulator {
 public:
  CameraSimulator(const CameraSimConfig& config, const RayCaster& caster, const Texture& texture,
                  const Illumination& light, std::uint64_t seed, const Eigen::Isometry3d& T_imu_cam);

  /// Renders the image whose exposure is centred on t_mid (seconds).
  RenderedImage render(int frame, double t_mid, const ExposureState& exposure, const Trajectory& trajectory);
  /// Auto exposure: the exposure of the next frame given this frame's statistics.
  [[nodiscard]] ExposureState next_exposure(const ExposureState& current, const RenderedImage& frame) const;

  [[nodiscard]] const CameraProjection& projection() const { return projection_; }
  [[nodiscard]] const Eigen::Isometry3d& T_imu_cam() const { return T_imu_cam_; }

 private:
  void accumulate(double t, const Eigen::Isometry3d& T_world_cam, bool first);
  void expose(int frame, const ExposureState& exposure, int n_sub, RenderedImage& out);
  [[nodiscard]] int subexposure_count(double t_mid, double exposure_s, const Trajectory& trajectory) const;
  /// Pixel motion of the image centre and corners (at the last median depth) from the exposure's start to its end.
  [[nodiscard]] double blur_extent_px(double t_mid, double exposure_s, const Trajectory& trajectory) const;

  CameraSimConfig config_;
  const RayCaster& caster_;
  const Texture& texture_;
  const Illumination& light_;
  std::uint64_t seed_;
  Eigen::Isometry3d T_imu_cam_;
  CameraProjection projection_;
  int channels_;
  std::vector<float> radiance_;   ///< sum over sub-exposures, row-major x channels
  std::vector<float> vignette_;
  std::vector<float> depth_;      ///< first sub-exposure hit distance (0: miss)
  double last_depth_m_ = 3.0;
};

}  // namespace hylivo::sim
