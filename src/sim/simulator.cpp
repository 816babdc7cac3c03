#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <hylivo/config/fields.hpp>
#include <hylivo/io/bag_writer.hpp>
#include <hylivo/io/trajectory_io.hpp>
#include <hylivo/sim/degeneracy.hpp>
#include <hylivo/sim/imu_sim.hpp>
#include <hylivo/sim/simulator.hpp>
#include <hylivo/sim/world.hpp>

namespace hylivo::sim {
namespace {

/// kTruth: a ground-truth row only, at a sensor stamp off the IMU grid.
enum class EventKind { kImu = 0, kLidar = 1, kImage = 2, kTruth = 3 };
struct Event {
  TimeNs receive = 0;
  EventKind kind = EventKind::kImu;
  int index = 0;
  double t_s = 0.0;  ///< sequence time of a kTruth row
};

std::vector<Event> schedule(const SimConfig& c) {
  std::vector<Event> ev;
  const double T = c.duration_s;
  for (int k = 0; k / c.imu.rate_hz <= T + 1e-9; ++k) ev.push_back({to_stamp(k / c.imu.rate_hz), EventKind::kImu, k});
  // The ground truth also holds a row at every image stamp and at every scan's
  // last return, where the estimators place their poses: evo's association
  // takes the nearest stamp, and the IMU grid lies up to 2.5 ms off an image
  // (1.3 ms at the default offset: 1.3 mm at 1 m/s, as much as the LIO error).
  const double last_firing = last_firing_offset_s(c.lidar);
  for (int j = 0; (j + 1) / c.lidar.rate_hz <= T + 1e-9; ++j) {
    ev.push_back({to_stamp((j + 1) / c.lidar.rate_hz), EventKind::kLidar, j});  // published at scan end
    const TimeNs last = to_stamp(j / c.lidar.rate_hz) + static_cast<TimeNs>(std::llround(last_firing * 1e9));
    ev.push_back({last, EventKind::kTruth, 0, j / c.lidar.rate_hz + last_firing});
  }
  if (c.camera.enabled) {
    for (int i = 0; c.camera.offset_s + i / c.camera.rate_hz + c.camera.max_exposure_s <= T; ++i) {
      const double t = c.camera.offset_s + i / c.camera.rate_hz;
      ev.push_back({to_stamp(t), EventKind::kImage, i});
      ev.push_back({to_stamp(t), EventKind::kTruth, 0, t});
    }
  }
  std::stable_sort(ev.begin(), ev.end(), [](const Event& a, const Event& b) {
    return a.receive != b.receive ? a.receive < b.receive : a.kind < b.kind;
  });
  return ev;
}

void check_rates(const SimConfig& c) {
  if (c.imu.rate_hz <= 0 || c.lidar.rate_hz <= 0 || c.camera.rate_hz <= 0) {
    fail(ErrorCode::kConfig, "sim: imu.rate_hz, lidar.rate_hz and camera.rate_hz must be > 0");
  }
  if (c.camera.offset_s < 0) fail(ErrorCode::kConfig, "sim: camera.offset_s must be >= 0 (got {})", c.camera.offset_s);
}

std::ofstream open_out(const std::filesystem::path& p) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  if (!out) fail(ErrorCode::kIo, "sim: cannot write '{}'; check the output folder is writable", p.string());
  return out;
}

StampedPose to_stamped(const Eigen::Isometry3d& T, TimeNs stamp) {
  StampedPose p;
  p.stamp = stamp;
  p.q_world_body = Eigen::Quaterniond(T.linear());
  p.q_world_body.normalize();
  if (p.q_world_body.w() < 0) p.q_world_body.coeffs() = -p.q_world_body.coeffs();
  p.p_world_body = T.translation();
  return p;
}

/// All outputs of one run, written as the events come.
class SequenceWriter {
 public:
  SequenceWriter(World& world, const std::filesystem::path& dir)
      : world_(world), cfg_(world.config()), bag_(dir / "sequence.bag", cfg_.compression),
        gt_(dir / "groundtruth.tum"), imu_(cfg_.imu, cfg_.seed), degeneracy_(open_out(dir / "degeneracy.csv")),
        exposure_csv_(open_out(dir / "exposure.csv")) {
    degeneracy_ << "stamp_ns,points,pos_eig_min,pos_eig_mid,pos_eig_max,rot_eig_min,rot_eig_mid,rot_eig_max,"
                   "pos_ratio,weak_x,weak_y,weak_z\n";
    exposure_csv_ << "stamp_ns,exposure_s,gain,mean_signal,saturated,subexposures,light,blur_px\n";
    exposure_.exposure_s = cfg_.camera.exposure_s;
    exposure_.gain = cfg_.camera.gain;
  }

  void handle(const Event& e, SimulationSummary& sum) {
    switch (e.kind) {
      case EventKind::kImu: write_imu(e.index, e.receive, sum); break;
      case EventKind::kLidar: write_lidar(e.index, sum); break;
      case EventKind::kImage: write_image(e.index, e.receive, sum); break;
      case EventKind::kTruth: write_truth(e.t_s, e.receive); break;
    }
  }
  void close() { bag_.close(); }

 private:
  void write_imu(int k, TimeNs stamp, SimulationSummary& sum) {
    const double t = k / cfg_.imu.rate_hz;
    const BodyState s = world_.trajectory().state(t);
    bag_.write_imu(cfg_.topics.imu, imu_.sample(s, stamp), "imu");
    write_truth_row(s.pose(), stamp);
    ++sum.imu_messages;
  }

  void write_truth(double t, TimeNs stamp) { write_truth_row(world_.trajectory().pose(t), stamp); }
  /// Rows in time order, one per stamp (an image on the IMU grid shares its row).
  void write_truth_row(const Eigen::Isometry3d& T_scene_imu, TimeNs stamp) {
    if (stamp <= last_truth_) return;
    last_truth_ = stamp;
    gt_.write(to_stamped(world_.T_world_scene() * T_scene_imu, stamp));
  }

  void write_lidar(int j, SimulationSummary& sum) {
    const auto t0 = std::chrono::steady_clock::now();
    const double t_start = j / cfg_.lidar.rate_hz;
    const TimeNs stamp = to_stamp(t_start);
    const auto& traj = world_.trajectory();
    const SimulatedScan scan = world_.lidar().scan(j, t_start, stamp, [&](double t) { return traj.pose(t); });
    const io::RosHeader header{static_cast<std::uint32_t>(j), stamp,
                               cfg_.lidar.kind == LidarKind::kLivox ? "livox_frame" : "lidar"};
    const TimeNs receive = to_stamp((j + 1) / cfg_.lidar.rate_hz);
    if (cfg_.lidar.kind == LidarKind::kLivox) {
      bag_.write_raw(cfg_.topics.lidar, receive, io::msg::kLivoxCustom, io::serialize_livox_custom(header, scan.scan.points));
    } else {
      bag_.write_raw(cfg_.topics.lidar, receive, io::msg::kPointCloud2,
                     io::serialize_pointcloud2(header, scan.scan.points, io::ouster_layout()));
    }
    const Eigen::Matrix3d R = traj.pose(t_start + 0.5 / cfg_.lidar.rate_hz).linear();
    const LidarInformation info = lidar_information(scan.truth, R, cfg_.lidar.range_noise_m);
    const Eigen::Vector3d weak = world_.T_world_scene().linear() * info.weakest_direction;
    degeneracy_ << fmt::format("{},{},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.5f},{:.5f},{:.5f}\n", stamp,
                               info.points, info.position_eigenvalues[0], info.position_eigenvalues[1],
                               info.position_eigenvalues[2], info.rotation_eigenvalues[0],
                               info.rotation_eigenvalues[1], info.rotation_eigenvalues[2], info.position_ratio(),
                               weak.x(), weak.y(), weak.z());
    sum.min_position_ratio = std::min(sum.min_position_ratio, info.position_ratio());
    sum.lidar_points += scan.scan.points.size();
    ++sum.lidar_messages;
    sum.lidar_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }

  void write_image(int i, TimeNs stamp, SimulationSummary& sum) {
    const auto t0 = std::chrono::steady_clock::now();
    const double t_mid = cfg_.camera.offset_s + i / cfg_.camera.rate_hz;
    CameraSimulator& cam = world_.camera();
    const std::vector<double>& steps = cfg_.camera.gain_steps;
    for (std::size_t k = 0; k + 1 < steps.size(); k += 2) {
      if (t_mid >= steps[k]) exposure_.gain = steps[k + 1];
    }
    const RenderedImage img = cam.render(i, t_mid, exposure_, world_.trajectory());
    if (cfg_.camera.compressed) {
      bag_.write_compressed_image(cfg_.topics.camera, stamp, img.image, "png", "camera");
    } else {
      bag_.write_image(cfg_.topics.camera, stamp, img.image, "camera");
    }
    exposure_csv_ << fmt::format("{},{:.9f},{:.6f},{:.6f},{:.6f},{},{:.6f},{:.2f}\n", stamp, exposure_.exposure_s,
                                 exposure_.gain, img.mean_signal, img.saturated, img.subexposures,
                                 world_.illumination().uniform_factor(t_mid), img.blur_px);
    sum.max_blur_px = std::max(sum.max_blur_px, img.blur_px);
    if (img.blur_px > SimulationSummary::kBlurredPx) ++sum.blurred_images;
    exposure_ = cam.next_exposure(exposure_, img);
    ++sum.image_messages;
    sum.camera_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }

  World& world_;
  const SimConfig& cfg_;
  io::BagWriter bag_;
  io::TumWriter gt_;
  ImuSimulator imu_;
  std::ofstream degeneracy_, exposure_csv_;
  ExposureState exposure_;
  TimeNs last_truth_ = std::numeric_limits<TimeNs>::min();
};

}  // namespace

SimConfig resolve_config(const ScenarioOptions& options) {
  SimConfig base = scenario_defaults(options.scenario);
  base.seed = options.seed;
  if (options.duration_s > 0.0) base.duration_s = options.duration_s;
  if (options.overrides.empty()) return base;
  YAML::Node root = YAML::Load(config::to_yaml(base));
  for (const auto& assignment : options.overrides) config::apply_override(root, assignment);
  SimConfig out = config::read_yaml<SimConfig>(root);
  if (out.scenario != options.scenario) {
    fail(ErrorCode::kUsage, "sim: choose the scenario with --scenario, not --set scenario=...");
  }
  return out;
}

pipeline::Config run_config(const Scenario& s) {
  const SimConfig& c = s.config;
  pipeline::Config r;
  r.name = "sim_" + c.scenario;
  r.sensors.topics = c.topics;
  if (!c.camera.enabled) r.sensors.topics.camera.clear();
  auto& imu = r.sensors.imu;
  imu.gyro_noise = c.imu.gyro_noise;
  imu.accel_noise = c.imu.accel_noise;
  imu.gyro_bias_noise = c.imu.gyro_bias_walk;
  imu.accel_bias_noise = c.imu.accel_bias_walk;
  auto& lidar = r.sensors.lidar;
  lidar.T_imu_lidar = c.lidar.T_imu_lidar;
  lidar.time_field = c.lidar.kind == LidarKind::kLivox ? "offset_time" : "t";
  lidar.time_unit = PointTimeUnit::kNanoseconds;
  lidar.time_reference = PointTimeReference::kRelative;
  lidar.range_noise = std::max(c.lidar.range_noise_m, 0.005);
  auto& cam = r.sensors.camera;
  cam.model = c.camera.model;
  cam.width = c.camera.width;
  cam.height = c.camera.height;
  cam.fx = c.camera.fx, cam.fy = c.camera.fy, cam.cx = c.camera.cx, cam.cy = c.camera.cy;
  cam.distortion = c.camera.distortion;
  cam.T_cam_lidar = c.camera.T_cam_lidar;
  cam.initial_exposure_s = c.camera.exposure_s;
  // The simulator's vignetting is 1 − v·r² on the same r: calibration, as the intrinsics are.
  if (c.camera.vignetting != 0.0) cam.vignetting = {-c.camera.vignetting};
  r.lio.voxel_size_m = s.hints.voxel_size_m;
  r.lio.local_map = s.hints.local_map;
  r.lio.blind_m = s.hints.blind_m;
  r.lio.max_range_m = s.hints.max_range_m;
  return r;
}

SimulationSummary simulate(const ScenarioOptions& options, const std::filesystem::path& out_dir) {
  return simulate(resolve_config(options), out_dir);
}

SimulationSummary simulate(const SimConfig& config, const std::filesystem::path& out_dir) {
  const auto t0 = std::chrono::steady_clock::now();
  check_rates(config);
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) fail(ErrorCode::kIo, "sim: cannot create '{}': {}", out_dir.string(), ec.message());
  World world(config);
  {
    std::ofstream yaml = open_out(out_dir / "config.yaml");
    yaml << "# hylivo run config of a simulated sequence (" << config.scenario << ", seed " << config.seed << ")\n"
         << config::to_yaml(run_config(world.scenario()));  // = pipeline::config_to_yaml
    std::ofstream sim = open_out(out_dir / "sim.yaml");
    sim << "# " << world.scenario().description << "\n" << config::to_yaml(world.config());
  }
  SimulationSummary sum;
  sum.out_dir = out_dir;
  SequenceWriter writer(world, out_dir);
  for (const Event& e : schedule(config)) writer.handle(e, sum);
  writer.close();
  sum.rays = world.caster().rays_cast();
  sum.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return sum;
}

}  // namespace hylivo::sim
