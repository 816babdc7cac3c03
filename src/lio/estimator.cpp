#include <hylivo/lio/estimator.hpp>

#include <cmath>

#include <Eigen/Eigenvalues>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <hylivo/common/error.hpp>
#include <hylivo/common/timer.hpp>
#include <hylivo/lio/manifold.hpp>

namespace hylivo::lio {

namespace {
constexpr double kDegToRad = M_PI / 180.0;
/// An update that moves the state this far from its prediction is a divergence.
constexpr double kMaxUpdateJumpM = 1.0;
constexpr double kMaxUpdateJumpRad = 0.5;
constexpr int kMaxRejectedInARow = 5;
constexpr double kMaxSpeed = 100.0;  ///< m/s

VoxelMapOptions map_options(const LioConfig& c) {
  VoxelMapOptions o;
  o.voxel_size = c.voxel_size_m;
  o.max_layer = c.max_layer;
  o.plane_min_points = c.plane_min_points;
  o.max_points_per_node = c.max_points_per_node;
  o.planarity_threshold = c.plane_threshold;
  return o;
}

void check_config(const LioConfig& c) {
  if (!(c.voxel_size_m > 0.0)) fail(ErrorCode::kConfig, "lio.voxel_size_m must be > 0 (got {})", c.voxel_size_m);
  if (c.max_iterations < 1) fail(ErrorCode::kConfig, "lio.max_iterations must be >= 1 (got {})", c.max_iterations);
  if (c.init_imu_samples < 1) {
    fail(ErrorCode::kConfig, "lio.init_imu_samples must be >= 1 (got {})", c.init_imu_samples);
  }
  if (!(c.point_variance_scale > 0.0)) {
    fail(ErrorCode::kConfig, "lio.point_variance_scale must be > 0 (got {})", c.point_variance_scale);
  }
  if (!(c.gate_min_sigma_m >= 0.0)) {
    fail(ErrorCode::kConfig, "lio.gate_min_sigma_m must be >= 0 (got {})", c.gate_min_sigma_m);
  }
  if (!(c.map_min_motion_m >= 0.0) || !(c.map_min_rotation_deg >= 0.0)) {
    fail(ErrorCode::kConfig, "lio.map_min_motion_m and lio.map_min_rotation_deg must be >= 0 (got {}, {})",
         c.map_min_motion_m, c.map_min_rotation_deg);
  }
  if (c.max_layer < 0 || c.max_layer > 4) fail(ErrorCode::kConfig, "lio.max_layer must be in 0..4 (got {})", c.max_layer);
}

bool finite_state(const State& x) {
  return x.R_world_imu.allFinite() && x.p_world_imu.allFinite() && x.v_world.allFinite() && x.bg.allFinite() &&
         x.ba.allFinite() && x.g_world.allFinite() && std::isfinite(x.inv_exposure) && x.P.allFinite();
}
}  // namespace

namespace {
/// f(i) for i in [0, n) on TBB; every element is independent, so the result
/// does not depend on the schedule.
template <class F>
void parallel_for_each(std::size_t n, const F& f) {
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1024), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) f(i);
  });
}
}  // namespace

Degeneracy degeneracy_of(const Matrix6d& info) {
  Degeneracy d;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> rot(info.topLeftCorner<3, 3>());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> pos(info.bottomRightCorner<3, 3>());
  d.eig_rot = rot.eigenvalues();
  d.eig_pos = pos.eigenvalues();
  d.weak_dir = pos.eigenvectors().col(0);
  // Fix the sign so that the figure is reproducible: largest component positive.
  int k = 0;
  d.weak_dir.cwiseAbs().maxCoeff(&k);
  if (d.weak_dir(k) < 0) d.weak_dir = -d.weak_dir;
  return d;
}

LioEstimator::LioEstimator(const LioConfig& config, const SensorConfig& sensors)
    : config_(config),
      sensors_(sensors),
      T_imu_lidar_(Se3::from_matrix(sensors.lidar.T_imu_lidar)),
      init_(config.init_imu_samples, sensors.imu.accel_unit),
      propagator_(ImuNoise::from(sensors.imu, config.exposure_noise), 1.0),
      map_(map_options(config)) {
  check_config(config);
  measurement_.set_gate_min_sigma(config.gate_min_sigma_m);
  measurement_.set_variance_scale(config.point_variance_scale);
  measurement_.set_scale_by_plane_points(config.scale_by_plane_points);
}

LioEstimator::~LioEstimator() = default;

void LioEstimator::add_imu(const ImuSample& sample) {
  if (initialized_) {
    imu_.push_back(sample);
    return;
  }
  init_.add(sample);
  last_imu_ = sample;
  if (!init_.ready()) return;
  const ImuNoise noise = ImuNoise::from(sensors_.imu, config_.exposure_noise);
  x_ = init_.initial_state(sample.stamp, noise);
  x_.inv_exposure = 1.0;
  propagator_ = ImuPropagator(noise, init_.accel_scale());
  initialized_ = true;
}

void LioEstimator::predict(TimeNs t) {
  propagator_.begin_segment(x_);
  if (t > x_.stamp) propagator_.propagate(x_, imu_, last_imu_, t);
  drop_old_imu();
}

void LioEstimator::drop_old_imu() {
  std::size_t k = 0;
  while (k < imu_.size() && imu_[k].stamp <= x_.stamp) last_imu_ = imu_[k++];
  imu_.erase(imu_.begin(), imu_.begin() + static_cast<std::ptrdiff_t>(k));
}

void LioEstimator::prepare_points(const std::vector<RawPoint>& points, FrameStats& stats) {
  Stopwatch sw;
  filter_range(points, config_.blind_m, config_.max_range_m, config_.point_stride, filtered_);
  undistort(filtered_, propagator_.poses(), T_imu_lidar_, undistorted_);
  stats.set(Column::kLioUndistortMs, sw.lap_ms());
  downsampler_.run(undistorted_, config_.downsample_leaf_m, down_lidar_);
  const double sin_bearing = std::sin(sensors_.lidar.bearing_noise_deg * kDegToRad);
  body_.resize(down_lidar_.size());
  body_cov_.resize(down_lidar_.size());
  parallel_for_each(down_lidar_.size(), [&](std::size_t i) {
    body_[i] = T_imu_lidar_ * down_lidar_[i];
    body_cov_[i] = T_imu_lidar_.R * point_covariance_sin(down_lidar_[i], sensors_.lidar.range_noise, sin_bearing) *
                   T_imu_lidar_.R.transpose();
  });
  stats.set(Column::kLioDownsampleMs, sw.lap_ms());
  stats.set(Column::kLioPointsRaw, static_cast<double>(points.size()));
  stats.set(Column::kLioPointsDown, static_cast<double>(body_.size()));
}

void LioEstimator::lidar_update(FrameStats& stats) {
  Stopwatch sw;
  IteratedUpdateOptions o;
  o.max_iterations = config_.max_iterations;
  o.converge_rot_rad = config_.converge_rot_deg * kDegToRad;
  o.converge_pos_m = config_.converge_pos_m;
  int effective = 0;
  const MeasurementModel model = [&](const State& x, NormalEquations& eq) {
    const bool ok = measurement_(x, map_, config_.sigma_num, eq);
    effective = eq.count;
    return ok;
  };
  const State prior = x_;
  const IteratedUpdateResult r = iterated_update(x_, model, o);
  stats.set(Column::kLioIterations, r.iterations);
  stats.set(Column::kLioPointsEffective, effective);
  const Degeneracy d = degeneracy_of(measurement_.information());
  stats.set(Column::kLioEigPosMin, d.eig_pos(0));
  stats.set(Column::kLioEigPosMax, d.eig_pos(2));
  stats.set(Column::kLioEigRotMin, d.eig_rot(0));
  stats.set(Column::kLioEigRotMax, d.eig_rot(2));
  stats.set(Column::kLioWeakDirX, d.weak_dir.x());
  stats.set(Column::kLioWeakDirY, d.weak_dir.y());
  stats.set(Column::kLioWeakDirZ, d.weak_dir.z());
  check_divergence(prior);
  stats.set(Column::kLioUpdateMs, sw.lap_ms());
}

void LioEstimator::check_divergence(const State& prior) {
  if (!finite_state(x_)) {
    fail(ErrorCode::kDiverged,
         "LIO diverged at t={:.3f} s: the state became NaN/Inf (check the IMU noise and the LiDAR extrinsic)",
         to_seconds(x_.stamp));
  }
  const Eigen::SelfAdjointEigenSolver<StateMatrix> es(x_.P, Eigen::EigenvaluesOnly);
  if (es.eigenvalues()(0) <= 0.0) {
    // Numerical loss of definiteness: restore the prior covariance.
    x_.P = prior.P;
  }
  const StateVector jump = boxminus(x_, prior);
  if (jump.segment<3>(kPos).norm() > kMaxUpdateJumpM || jump.segment<3>(kRot).norm() > kMaxUpdateJumpRad ||
      x_.v_world.norm() > kMaxSpeed) {
    x_ = prior;  // reject the update, keep the prediction
    if (++rejected_in_a_row_ >= kMaxRejectedInARow) {
      fail(ErrorCode::kDiverged,
           "LIO diverged at t={:.3f} s: {} LiDAR updates in a row jumped by {:.2f} m / {:.2f} rad (degenerate "
           "scene or wrong extrinsic/time offset)",
           to_seconds(x_.stamp), rejected_in_a_row_, jump.segment<3>(kPos).norm(), jump.segment<3>(kRot).norm());
    }
    return;
  }
  rejected_in_a_row_ = 0;
}

void LioEstimator::update_map(FrameStats& stats) {
  Stopwatch sw;
  const Eigen::Matrix3d& R = x_.R_world_imu;
  const Eigen::Matrix3d P_rot = x_.P.block<3, 3>(kRot, kRot);
  const Eigen::Matrix3d P_pos = x_.P.block<3, 3>(kPos, kPos);
  world_with_cov_.resize(body_.size());
  parallel_for_each(body_.size(), [&](std::size_t i) {
    const Eigen::Matrix3d A = -R * hat(body_[i]);
    world_with_cov_[i].p = R * body_[i] + x_.p_world_imu;
    world_with_cov_[i].cov = R * body_cov_[i] * R.transpose() + A * P_rot * A.transpose() + P_pos;
  });
  // A scan adds to the map only once the sensor has moved: scans from one pose
  // repeat the same rings, and at rest they fill (and freeze) the map's nodes
  // with the same few lines of points; planes fitted to those tilt about the
  // lines, and the LiDAR update pulls the first moving scans onto them (the
  // onset excursion, src/lio/README.md).
  const bool moved = !map_inserted_ ||
                     (x_.p_world_imu - last_insert_p_).norm() >= config_.map_min_motion_m ||
                     log_so3(last_insert_R_.transpose() * x_.R_world_imu).norm() >=
                         config_.map_min_rotation_deg * kDegToRad;
  if (moved) {
    map_.insert(world_with_cov_);
    map_inserted_ = true;
    last_insert_p_ = x_.p_world_imu;
    last_insert_R_ = x_.R_world_imu;
  }
  if (config_.local_map && (x_.p_world_imu - map_center_).norm() > config_.local_map_recenter_m) {
    map_center_ = x_.p_world_imu;
    map_.prune(map_center_, config_.local_map_radius_m);
  }
  stats.set(Column::kMapVoxels, static_cast<double>(map_.root_voxels()));
  stats.set(Column::kLioMapUpdateMs, sw.lap_ms());
}

void LioEstimator::update(const std::vector<RawPoint>& points, FrameStats& stats) {
  Stopwatch total;
  prepare_points(points, stats);
  measurement_.set_scan(body_, body_cov_);
  if (body_.empty()) {
    world_with_cov_.clear();
    stats.set(Column::kLioPointsEffective, 0);
  } else if (!map_started_) {
    map_center_ = x_.p_world_imu;
    update_map(stats);
    map_started_ = true;
  } else {
    lidar_update(stats);
    update_map(stats);
  }
  world_.resize(world_with_cov_.size());
  for (std::size_t i = 0; i < world_with_cov_.size(); ++i) world_[i] = world_with_cov_[i].p;
  stats.set(Column::kLioTotalMs, total.elapsed_ms());
}

LidarFrameContext LioEstimator::context() const {
  LidarFrameContext c;
  c.stamp = x_.stamp;
  c.points_world = &world_;
  c.normals_world = &measurement_.normals_world();
  c.on_plane = &measurement_.on_plane();
  c.map = &map_;
  return c;
}

}  // namespace hylivo::lio
