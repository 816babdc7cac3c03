// hylivo run: one configuration over one sequence (one or more bags played in
// sequence) into a run folder (docs/run_folder.md).
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>

#include <hylivo/common/error.hpp>
#include <hylivo/common/timer.hpp>
#include <hylivo/config/fields.hpp>
#include <hylivo/eval/resource_sampler.hpp>
#include <hylivo/io/sensor_stream.hpp>
#include <hylivo/io/trajectory_io.hpp>
#include <hylivo/pipeline/odometry.hpp>
#include <hylivo/pipeline/run_folder.hpp>

#include "command.hpp"

namespace hylivo::cli {
namespace {

struct RunOptionsCli {
  std::string config;
  std::vector<std::string> bags;
  std::string frontend;
  std::string gt;
  std::string gt_format = "tum";
  std::string out;
  std::vector<std::string> overrides;
  bool quiet = false;
};

TimeNs message_stamp(const io::SensorMessage& m) {
  return std::visit([](const auto& v) { return v.stamp; }, m);
}

/// Progress on a terminal (one rewritten line), plain lines otherwise.
class Progress {
 public:
  Progress(TimeNs start, TimeNs end, bool quiet)
      : start_(start), end_(end), tty_(::isatty(STDERR_FILENO) != 0), quiet_(quiet) {}
  void update(TimeNs now, double wall_s) {
    if (quiet_) return;
    const double done = to_seconds(now - start_);
    const double every = tty_ ? 0.25 : 10.0;
    if (wall_s - last_wall_ < every && (tty_ || done - last_done_ < every)) return;
    last_wall_ = wall_s;
    last_done_ = done;
    print(done, wall_s);
  }
  void finish(TimeNs now, double wall_s) {
    if (quiet_) return;
    print(to_seconds(now - start_), wall_s);
    if (tty_) std::fputc('\n', stderr);
  }

 private:
  void print(double done, double wall_s) const {
    const double total = std::max(1e-9, to_seconds(end_ - start_));
    const double frac = std::clamp(done / total, 0.0, 1.0);
    const double rate = wall_s > 0 ? done / wall_s : 0.0;
    if (tty_) {
      constexpr int kWidth = 30;
      const int filled = static_cast<int>(frac * kWidth);
      fmt::print(stderr, "\r[{:<{}}] {:6.1f}/{:.1f} s data  {:5.2f}x real time", std::string(filled, '#'), kWidth,
                 done, total, rate);
    } else {
      fmt::print(stderr, "hylivo run: {:.1f}/{:.1f} s of data processed ({:.0f} %), {:.2f}x real time\n", done,
                 total, 100.0 * frac, rate);
    }
  }
  TimeNs start_, end_;
  bool tty_, quiet_;
  double last_wall_ = -1e9, last_done_ = -1e9;
};

std::string now_iso8601() {
  const std::time_t t = std::time(nullptr);
  std::array<char, 32> buf{};
  std::strftime(buf.data(), buf.size(), "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf.data();
}

pipeline::Config effective_config(const RunOptionsCli& o) {
  pipeline::Config cfg = pipeline::load_config(o.config, o.overrides);
  if (!o.frontend.empty()) {
    cfg.frontend = config::enum_from_name<pipeline::Frontend>(o.frontend, "--frontend");
  }
  return cfg;
}

void run(const RunOptionsCli& o) {
  if (o.bags.empty()) fail(ErrorCode::kUsage, "no input: pass --bag BAG (repeat for bags played in sequence)");
  const pipeline::Config cfg = effective_config(o);
  pipeline::RunFolder folder(o.out);
  folder.write_config(cfg);
  folder.enable_map(cfg);

  nlohmann::json summary;
  summary["hylivo_version"] = "0.1.0";
  summary["git_revision"] = pipeline::git_revision();
  summary["machine"] = pipeline::machine_info();
  summary["command"] = "run";
  summary["config_name"] = cfg.name;
  summary["frontend"] = std::string(config::enum_name(cfg.frontend));
  summary["bags"] = o.bags;
  summary["groundtruth"] = o.gt.empty() ? nlohmann::json(nullptr) : nlohmann::json(o.gt);
  summary["status"] = "running";
  summary["started_at"] = now_iso8601();
  folder.write_summary(summary);

  if (!o.gt.empty()) {
    const auto format = config::enum_from_name<io::TrajectoryFormat>(o.gt_format, "--gt-format");
    const auto gt = io::read_trajectory(o.gt, format);
    io::TumWriter writer(folder.dir() / "groundtruth.tum");
    for (const auto& p : gt) writer.write(p);
  }

  eval::ResourceSampler sampler(folder.dir() / "resources.csv");
  sampler.start();
  const Stopwatch wall;
  TimeNs first = 0, last = 0;
  std::vector<std::string> warnings;
  const auto finish_summary = [&](const char* status, int exit_code, const std::string& error) {
    // The map of what was estimated, also when the run failed part-way.
    try {
      summary["map"] = folder.write_map();
      if (summary["map"].is_object()) {
        for (const auto& w : summary["map"]["warnings"]) warnings.push_back(w.get<std::string>());
      }
    } catch (const Error& e) {
      summary["map"] = nullptr;
      warnings.push_back(e.what());
    }
    const eval::ResourceSummary res = sampler.stop();
    const double wall_s = wall.elapsed_ms() * 1e-3;
    const double data_s = last > first ? to_seconds(last - first) : 0.0;
    summary["status"] = status;
    summary["exit_code"] = exit_code;
    summary["error"] = error.empty() ? nlohmann::json(nullptr) : nlohmann::json(error);
    summary["wall_time_s"] = wall_s;
    summary["data_duration_s"] = data_s;
    summary["realtime_factor"] = wall_s > 0 ? data_s / wall_s : 0.0;
    summary["steps"] = folder.steps();
    summary["camera_steps"] = folder.camera_steps();
    summary["timing_ms"] = folder.timing_summary();
    summary["resources"] = {{"peak_rss_mb", res.peak_rss_mb},
                            {"mean_rss_mb", res.mean_rss_mb},
                            {"mean_cpu_percent", res.mean_cpu_percent},
                            {"peak_cpu_percent", res.peak_cpu_percent},
                            {"gpu_available", res.gpu_available},
                            {"peak_gpu_mem_mb", res.peak_gpu_mem_mb},
                            {"mean_gpu_util_percent", res.mean_gpu_util_percent},
                            {"samples", res.samples}};
    summary["warnings"] = warnings;
    folder.write_summary(summary);
  };

  try {
    io::StreamOptions stream_options;
    stream_options.start_skip_s = cfg.run.start_skip_s;
    stream_options.duration_s = cfg.run.duration_s;
    stream_options.camera = cfg.frontend != pipeline::Frontend::kLio && !cfg.sensors.topics.camera.empty();
    stream_options.reader.threads = cfg.run.reader_threads;
    stream_options.reader.window_bytes = static_cast<std::size_t>(std::max(cfg.run.reader_window_mb, 1)) << 20;
    io::SensorStream stream(std::vector<std::filesystem::path>(o.bags.begin(), o.bags.end()), cfg.sensors,
                            stream_options);
    pipeline::Odometry odometry(cfg, folder);
    Progress progress(stream.start_time(), stream.end_time(), o.quiet);
    first = stream.start_time();
    io::SensorMessage message;
    while (stream.next(message)) {
      last = std::max(last, message_stamp(message));
      odometry.push(message);
      progress.update(last, wall.elapsed_ms() * 1e-3);
    }
    odometry.finish();
    progress.finish(last, wall.elapsed_ms() * 1e-3);
    warnings = stream.warnings();
    for (const auto& w : warnings) fmt::print(stderr, "hylivo run: warning: {}\n", w);
  } catch (const Error& e) {
    finish_summary("error", static_cast<int>(e.code()), e.what());
    throw;
  } catch (const std::exception& e) {
    finish_summary("error", static_cast<int>(ErrorCode::kInternal), e.what());
    throw;
  }
  finish_summary("ok", 0, "");
  if (!o.quiet) {
    fmt::print("hylivo run: {} steps ({} camera), {:.1f} s of data in {:.1f} s ({:.2f}x real time) -> {}\n",
               folder.steps(), folder.camera_steps(), summary["data_duration_s"].get<double>(),
               summary["wall_time_s"].get<double>(), summary["realtime_factor"].get<double>(), o.out);
    if (summary["map"].is_object()) {
      const auto& m = summary["map"];
      fmt::print("hylivo run: map {} points ({} coloured, {} m voxels) -> {}/{} in {:.2f} s\n",
                 m["points"].get<std::size_t>(), m["coloured_points"].get<std::size_t>(), m["voxel_m"].get<double>(),
                 o.out, m["file"].get<std::string>(), m["write_s"].get<double>());
    }
  }
}

void setup(CLI::App& app) {
  auto o = std::make_shared<RunOptionsCli>();
  app.add_option("--config,-c", o->config, "run configuration (YAML; see config/)")->required()->check(CLI::ExistingFile);
  app.add_option("--bag,-b", o->bags, "input bag; repeat for bags played in sequence")->required();
  app.add_option("--frontend,-f", o->frontend, "override the config's frontend: lio, sd, orb_hd, sp_sg, sp_lg, xfeat_mnn, xfeat_lg");
  app.add_option("--gt", o->gt, "ground truth to copy into the run folder (for report)");
  app.add_option("--gt-format", o->gt_format, "tum, newer_college or subt_mrs");
  app.add_option("--set", o->overrides, "override a config key: --set lio.voxel_size_m=1.0 (repeatable)");
  app.add_option("--out,-o", o->out, "run folder to write")->required();
  app.add_flag("--quiet,-q", o->quiet, "no progress output");
  app.callback([o] { run(*o); });
}

const bool registered = register_command({"run", "run one configuration on bags into a run folder", 20, &setup});

}  // namespace
}  // namespace hylivo::cli
