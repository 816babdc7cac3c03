// The estimator pipeline (DESIGN.md §1): FAST-LIVO2's frame grouping. The
// LiDAR stream is split at camera stamps; each step at time t runs
//   predict(t) → undistort the points of (previous step, t] → LIO update
//   → camera update with the LiDAR posterior as prior → outputs.
// Without a camera step (frontend lio, or no camera topic) a step is placed at
// the end of every scan.
#include <hylivo/pipeline/odometry.hpp>

#include <algorithm>
#include <deque>
#include <limits>
#include <optional>

#include <tbb/global_control.h>

#include <hylivo/common/error.hpp>
#include <hylivo/common/timer.hpp>
#include <hylivo/lio/estimator.hpp>

#include "frontends.hpp"
#include "scan_register.hpp"

namespace hylivo::pipeline {

namespace {
/// Tolerated step back of a stamp (ns); older messages beyond it are an error.
constexpr TimeNs kBackwardsTolerance = 1'000'000;  // 1 ms
/// In camera mode, a LiDAR-only step is made when no image came for this long.
constexpr TimeNs kMaxStepGap = 200'000'000;  // 0.2 s
constexpr TimeNs kNever = std::numeric_limits<TimeNs>::min();
}  // namespace

struct Odometry::Impl {
  Impl(const Config& c, OutputSink& s)
      : config(c),
        sink(s),
        threads(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(std::max(1, c.run.threads))),
        lio(c.lio, c.sensors),
        use_camera(c.frontend != Frontend::kLio && !c.sensors.topics.camera.empty()) {
    if (!(c.run.max_camera_rate_hz >= 0.0)) {
      fail(ErrorCode::kConfig, "run.max_camera_rate_hz must be >= 0 (0: every image; got {})", c.run.max_camera_rate_hz);
    }
    if (use_camera) visual = make_visual_updater(c);
    if (s.wants_scans()) scans.emplace(c.sensors.lidar.T_imu_lidar, c.lio.blind_m, c.lio.max_range_m);
  }

  void on_imu(const ImuSample& s);
  void on_scan(const LidarScan& scan);
  void on_image(const ImageFrame& image);
  void process_ready(bool at_end);
  void step(TimeNs t, const ImageFrame* image);
  void take_points_until(TimeNs t);
  void register_scan(TimeNs t, const ImageFrame* image);

  Config config;
  OutputSink& sink;
  tbb::global_control threads;
  lio::LioEstimator lio;
  std::unique_ptr<lio::VisualUpdater> visual;
  bool use_camera;
  TimeNs last_imu = kNever;
  TimeNs last_scan = kNever;
  TimeNs lidar_covered = kNever;  ///< every return up to here has arrived
  TimeNs last_step = kNever;
  TimeNs last_image_used = kNever;  ///< stamp of the last image queued for a camera step
  std::deque<TimeNs> scan_ends;  ///< LIO-only step times
  std::deque<ImageFrame> images;
  bool prefetching = false;  ///< the updater extracts ahead (VisualUpdater::prefetch accepted an image)
  std::vector<lio::RawPoint> pending, keep, step_points;
  std::optional<ScanRegister> scans;  ///< only for a sink that takes registered scans
  TimeNs scan_pose_stamp = kNever;    ///< pose the next registered scan starts from
  lio::Se3 scan_pose;
};

void Odometry::Impl::on_imu(const ImuSample& s) {
  if (last_imu != kNever && s.stamp <= last_imu) {
    if (last_imu - s.stamp > kBackwardsTolerance) {
      fail(ErrorCode::kBadData,
           "IMU time goes backwards by {:.6f} s at {:.6f} s; check the bag order or the IMU time_offset_s",
           to_seconds(last_imu - s.stamp), to_seconds(s.stamp));
    }
    return;  // duplicate or jitter: drop
  }
  if (!s.gyro.allFinite() || !s.accel.allFinite()) {
    fail(ErrorCode::kBadData, "IMU sample at {:.6f} s has NaN/Inf values", to_seconds(s.stamp));
  }
  last_imu = s.stamp;
  lio.add_imu(s);
}

void Odometry::Impl::on_scan(const LidarScan& scan) {
  if (last_scan != kNever && scan.stamp + kBackwardsTolerance < last_scan) {
    fail(ErrorCode::kBadData, "LiDAR scan stamp goes backwards by {:.6f} s at {:.6f} s; check the bag order",
         to_seconds(last_scan - scan.stamp), to_seconds(scan.stamp));
  }
  last_scan = scan.stamp;
  if (!lio.initialized()) return;  // before the static initialisation: not usable
  TimeNs end = scan.stamp;
  const TimeNs floor = std::max(last_step, lio.state().stamp);
  for (const LidarPoint& p : scan.points) {
    const TimeNs t = scan.stamp + p.offset_ns;
    end = std::max(end, t);
    if (t <= floor) continue;  // before the current state: already processed
    pending.push_back({Eigen::Vector3f(p.x, p.y, p.z), t});
  }
  lidar_covered = std::max(lidar_covered, end);
  if (!use_camera && end > floor) scan_ends.push_back(end);
  if (scans) scans->add(scan, floor);
}

void Odometry::Impl::on_image(const ImageFrame& image) {
  if (!use_camera || !lio.initialized()) return;
  if (image.stamp <= std::max(last_step, lio.state().stamp)) return;  // late image: the filter is past it
  if (!images.empty() && image.stamp <= images.back().stamp) return;
  if (config.run.max_camera_rate_hz > 0.0 && last_image_used != kNever &&
      to_seconds(image.stamp - last_image_used) < 0.9 / config.run.max_camera_rate_hz) {
    return;  // thinned to run.max_camera_rate_hz (10 % jitter tolerated)
  }
  last_image_used = image.stamp;
  images.push_back(image);
  // Feature extraction starts now on the updater's thread and overlaps the
  // reading of the bag, the LiDAR update and the camera update of the images
  // before this one; update() of this image waits for it.
  if (config.run.overlap_extraction && visual->prefetch(image)) prefetching = true;
}

void Odometry::Impl::take_points_until(TimeNs t) {
  step_points.clear();
  keep.clear();
  for (const lio::RawPoint& p : pending) (p.t <= t ? step_points : keep).push_back(p);
  pending.swap(keep);
}

/// Hands the step's returns, registered with the posterior poses, to the sink.
void Odometry::Impl::register_scan(TimeNs t, const ImageFrame* image) {
  const lio::Se3 now{lio.state().R_world_imu, lio.state().p_world_imu};
  RegisteredScan scan = scans->take(scan_pose_stamp, scan_pose, t, now);
  scan.image = image;
  sink.on_scan(scan);
  scan_pose_stamp = t;
  scan_pose = now;
}

void Odometry::Impl::step(TimeNs t, const ImageFrame* image) {
  if (scans && scan_pose_stamp == kNever) {  // the first step starts from the initial state
    scan_pose_stamp = lio.state().stamp;
    scan_pose = {lio.state().R_world_imu, lio.state().p_world_imu};
  }
  FrameStats stats;
  stats.stamp = t;
  stats.kind = image != nullptr ? StepKind::kCamera : StepKind::kLidar;
  Stopwatch total;
  Stopwatch sw;
  lio.predict(t);
  const double propagate_ms = sw.lap_ms();
  stats.set(Column::kLioPropagateMs, propagate_ms);
  take_points_until(t);
  lio.update(step_points, stats);
  stats.set(Column::kLioTotalMs, stats.get(Column::kLioTotalMs) + propagate_ms);
  if (image != nullptr && visual) visual->update(*image, lio.context(), lio.state(), stats);
  stats.set(Column::kStepTotalMs, total.elapsed_ms());
  last_step = t;
  if (scans) register_scan(t, image);
  const lio::State& x = lio.state();
  StampedPose pose;
  pose.stamp = t;
  pose.q_world_body = Eigen::Quaterniond(x.R_world_imu).normalized();
  pose.p_world_body = x.p_world_imu;
  sink.on_pose(pose);
  sink.on_frame(stats);
}

void Odometry::Impl::process_ready(bool at_end) {
  if (!lio.initialized()) return;
  // At the end of the input the last IMU sample is held up to 50 ms.
  const TimeNs imu_limit = at_end ? last_imu + 50'000'000 : last_imu;
  if (!use_camera) {
    while (!scan_ends.empty() && scan_ends.front() <= imu_limit) {
      const TimeNs t = scan_ends.front();
      scan_ends.pop_front();
      if (t > lio.state().stamp) step(t, nullptr);
    }
    return;
  }
  for (;;) {
    // With extraction ahead, an image's step waits for the next image (or a
    // gap), so that the next extraction runs during this step: one camera
    // period of latency for a busy extraction thread. The steps and their
    // inputs are the same either way.
    const bool hold = prefetching && !at_end && images.size() == 1 &&
                      !(lidar_covered != kNever && lidar_covered - images.front().stamp > kMaxStepGap);
    if (!images.empty() && images.front().stamp <= imu_limit && (images.front().stamp <= lidar_covered || at_end) &&
        !hold) {
      const ImageFrame image = images.front();
      images.pop_front();
      step(image.stamp, &image);
      continue;
    }
    const TimeNs next_image = images.empty() ? std::numeric_limits<TimeNs>::max() : images.front().stamp;
    const TimeNs since = std::max(last_step, lio.state().stamp);
    if (lidar_covered != kNever && lidar_covered < next_image && lidar_covered <= imu_limit &&
        lidar_covered - since > kMaxStepGap) {
      step(lidar_covered, nullptr);  // no image for a while: keep the LiDAR going
      continue;
    }
    return;
  }
}

Odometry::Odometry(const Config& config, OutputSink& sink) : impl_(std::make_unique<Impl>(config, sink)) {}
Odometry::~Odometry() = default;

void Odometry::push(const io::SensorMessage& message) {
  std::visit(
      [this](const auto& m) {
        using T = std::decay_t<decltype(m)>;
        if constexpr (std::is_same_v<T, ImuSample>) {
          impl_->on_imu(m);
        } else if constexpr (std::is_same_v<T, LidarScan>) {
          impl_->on_scan(m);
        } else {
          impl_->on_image(m);
        }
      },
      message);
  impl_->process_ready(false);
}

void Odometry::finish() { impl_->process_ready(true); }

}  // namespace hylivo::pipeline
