// hylivo ros: the live ROS1 node (src/ros): subscribes to the config's topics,
// runs the pipeline, publishes odometry, path, registered scan and TF, and
// writes the run folder as `hylivo run` does.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>

#include <hylivo/common/error.hpp>
#include <hylivo/common/timer.hpp>
#include <hylivo/config/fields.hpp>
#include <hylivo/pipeline/run_folder.hpp>
#include <hylivo/ros/node.hpp>

#include "command.hpp"

namespace hylivo::cli {
namespace {

struct RosArgs {
  std::string config, frontend, out = "runs/live";
  std::vector<std::string> overrides;
  ros1::NodeOptions node;
};

nlohmann::json counts_json(const ros1::NodeReport& r) {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& [topic, c] : r.topics) {
    out[topic] = {{"received", c.received}, {"decoded", c.decoded}, {"late", c.late}, {"malformed", c.malformed},
                  {"missing", c.missing}};
  }
  return out;
}

void run(const RosArgs& a) {
  pipeline::Config cfg = pipeline::load_config(a.config, a.overrides);
  if (!a.frontend.empty()) cfg.frontend = config::enum_from_name<pipeline::Frontend>(a.frontend, "--frontend");
  pipeline::RunFolder folder(a.out);
  folder.write_config(cfg);
  folder.enable_map(cfg);
  nlohmann::json summary = {{"hylivo_version", "0.1.0"},        {"git_revision", pipeline::git_revision()},
                            {"machine", pipeline::machine_info()}, {"command", "ros"},
                            {"config_name", cfg.name},            {"frontend", config::enum_name(cfg.frontend)},
                            {"bags", nlohmann::json::array()},   {"groundtruth", nullptr},
                            {"status", "running"}};
  folder.write_summary(summary);
  ros1::NodeReport report;
  const Stopwatch wall;
  const auto finish = [&](const char* status, int code, const std::string& error) {
    try {
      summary["map"] = folder.write_map();
    } catch (const Error& e) {
      report.warnings.push_back(e.what());
    }
    const double data_s = report.last_stamp > report.first_stamp ? to_seconds(report.last_stamp - report.first_stamp) : 0.0;
    summary["status"] = status;
    summary["exit_code"] = code;
    summary["error"] = error.empty() ? nlohmann::json(nullptr) : nlohmann::json(error);
    summary["wall_time_s"] = wall.elapsed_ms() * 1e-3;
    summary["data_duration_s"] = data_s;
    summary["steps"] = folder.steps();
    summary["camera_steps"] = folder.camera_steps();
    summary["timing_ms"] = folder.timing_summary();
    summary["topics"] = counts_json(report);
    summary["warnings"] = report.warnings;
    folder.write_summary(summary);
  };
  try {
    ros1::run_node(cfg, a.node, folder, report);
  } catch (const Error& e) {
    finish("error", static_cast<int>(e.code()), e.what());
    throw;
  } catch (const std::exception& e) {
    finish("error", static_cast<int>(ErrorCode::kInternal), e.what());
    throw;
  }
  finish("ok", 0, "");
  std::size_t skipped = 0;
  for (const auto& [topic, c] : report.topics) skipped += c.late + c.malformed + c.missing;
  fmt::print("hylivo ros: {} steps ({} camera); {} messages late, malformed or missing -> {}\n", folder.steps(),
             folder.camera_steps(), skipped, a.out);
}

void setup(CLI::App& app) {
  auto a = std::make_shared<RosArgs>();
  app.add_option("--config,-c", a->config, "run configuration (YAML; its sensors.topics are subscribed)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--frontend,-f", a->frontend, "override the config's frontend: lio, sd, orb_hd, sp_sg, sp_lg, xfeat_mnn, xfeat_lg");
  app.add_option("--set", a->overrides, "override a config key (repeatable)");
  app.add_option("--out,-o", a->out, "run folder to write")->capture_default_str();
  app.add_option("--world-frame", a->node.world_frame, "frame of the published poses and scans")->capture_default_str();
  app.add_option("--body-frame", a->node.body_frame, "TF child frame (the IMU)")->capture_default_str();
  app.add_option("--namespace", a->node.ns, "namespace of the published topics")->capture_default_str();
  app.add_option("--idle-exit", a->node.idle_exit_s,
                 "stop after this many seconds without messages once data came (0: run until Ctrl-C)")
      ->capture_default_str();
  app.callback([a] { run(*a); });
}

const bool registered = register_command({"ros", "live ROS1 node: subscribe, estimate, publish odometry/path/scan/TF", 22, &setup});

}  // namespace
}  // namespace hylivo::cli
