// hylivo sim: simulate a LiDAR-IMU-camera sequence with ground truth into a folder.
#include <string>
#include <vector>

#include <fmt/format.h>

#include <hylivo/config/fields.hpp>
#include <hylivo/sim/simulator.hpp>

#include "command.hpp"

namespace hylivo::cli {
namespace {

constexpr const char* kFooter = R"(Writes OUT/sequence.bag, groundtruth.tum (IMU pose, world frame, IMU rate),
config.yaml (a complete 'hylivo run' config), degeneracy.csv (LiDAR information
eigenvalues per scan), exposure.csv (per-image exposure and gain) and sim.yaml.
Scenarios: steady (indoor hall, control), quad (courtyard, fast handheld, HDR),
cave (tunnel with LiDAR-degenerate stretches, headlamp, low light),
valley (aerial, Livox-like LiDAR, down-looking camera, clouds, ramp),
corridor (LiDAR-degenerate corridor, ceiling lamps switching, low light),
hall (indoor hall with pillars and shelves), tunnel (smooth walls, weak along the axis).

Difficulty knobs for --set (severity 0 = off; see docs/sim.md):
  illumination.ramp / .switches / .low_light / .overexposure / .clouds  (0..1)
  illumination.headlamp, .ambient, .sun, .lights   camera.auto_exposure, .read_noise_e,
  camera.max_subexposures (motion blur), camera.response_gamma, camera.vignetting
  motion.speed_mps, motion.shake, motion.turns    lidar.range_noise_m, lidar.dropout
Print every key with its default and meaning: hylivo sim --scenario NAME --print-config)";

struct SimArgs {
  sim::ScenarioOptions options;
  std::string compression;  ///< empty: the scenario's (lz4)
  std::string out;
  bool print_config = false;
};

void run_sim(SimArgs a) {
  if (!a.compression.empty()) a.options.overrides.push_back("compression=" + a.compression);
  if (a.print_config) {
    fmt::print("{}", config::to_yaml(sim::resolve_config(a.options)));
    return;
  }
  if (a.out.empty()) fail(ErrorCode::kUsage, "sim: --out DIR is required (the folder to write the sequence into)");
  const sim::SimulationSummary s = sim::simulate(a.options, a.out);
  fmt::print("sim {}: {} IMU, {} LiDAR ({} points), {} images -> {}\n", a.options.scenario, s.imu_messages,
             s.lidar_messages, s.lidar_points, s.image_messages, s.out_dir.string());
  fmt::print("  {:.1f} s wall (camera {:.1f} s, LiDAR {:.1f} s), {:.1f} M rays, {:.2f} M rays/s, "
             "min LiDAR position eigenvalue ratio {:.2e}\n",
             s.wall_s, s.camera_s, s.lidar_s, s.rays * 1e-6, s.rays * 1e-6 / std::max(s.wall_s, 1e-9),
             s.min_position_ratio);
  fmt::print("  motion blur: {} of {} images over {:.0f} px, longest streak {:.1f} px (exposure.csv: blur_px)\n",
             s.blurred_images, s.image_messages, sim::SimulationSummary::kBlurredPx, s.max_blur_px);
}

void setup_sim(CLI::App& sub) {
  auto args = std::make_shared<SimArgs>();
  sub.add_option("--scenario", args->options.scenario, "steady, quad, cave, valley, corridor, corridor_shake, hall or tunnel")
      ->capture_default_str();
  sub.add_option("--seed", args->options.seed, "random seed (textures, noise)")->capture_default_str();
  sub.add_option("--duration", args->options.duration_s, "sequence length in seconds (default 60)");
  sub.add_option("--compression", args->compression, "bag chunk compression: none, bz2 or lz4 (default lz4)")
      ->check(CLI::IsMember({"none", "bz2", "lz4"}));
  sub.add_option("--set", args->options.overrides, "override a simulator key: key.sub=value (repeatable)");
  sub.add_option("--out", args->out, "output folder");
  sub.add_flag("--print-config", args->print_config, "print the effective simulator config (all keys) and exit");
  sub.footer(kFooter);
  sub.callback([args] { run_sim(*args); });
}

const bool registered = register_command({"sim", "simulate a LiDAR-IMU-camera sequence with ground truth", 40, &setup_sim});

}  // namespace
}  // namespace hylivo::cli
