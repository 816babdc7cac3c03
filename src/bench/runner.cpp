#include <hylivo/bench/runner.hpp>

#include <cstdio>
#include <fstream>
#include <optional>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <hylivo/bench/subprocess.hpp>
#include <hylivo/common/error.hpp>
#include <hylivo/io/trajectory_io.hpp>

#include "run_steps.hpp"

namespace hylivo::bench {

void print_progress(const std::string& line) {
  std::fputs(line.c_str(), stdout);
  std::fputc('\n', stdout);
  std::fflush(stdout);
}
namespace fs = std::filesystem;
namespace {

constexpr int kExitModelMissing = static_cast<int>(ErrorCode::kModelMissing);

std::optional<nlohmann::json> read_json(const fs::path& p) {
  std::ifstream in(p);
  if (!in) return std::nullopt;
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception&) {
    return std::nullopt;
  }
}

void write_json(const fs::path& p, const nlohmann::json& j) {
  const fs::path tmp = p.string() + ".tmp";
  {
    std::ofstream out(tmp);
    out << j.dump(2) << '\n';
    if (!out) fail(ErrorCode::kIo, "bench: cannot write '{}'", p.string());
  }
  fs::rename(tmp, p);
}

std::string failure_reason(const ProcessResult& r, const fs::path& log) {
  if (r.timed_out) return fmt::format("timed out after {:.0f} s", r.wall_time_s);
  if (r.signal != 0) return fmt::format("crashed (signal {}: {})", r.signal, strsignal(r.signal));
  const std::string line = last_line(log);
  return line.empty() ? fmt::format("exit code {}", r.exit_code) : line;
}

}  // namespace

namespace detail {

std::vector<std::string> sim_arguments(const Sequence& seq, const fs::path& dir) {
  std::vector<std::string> args{"sim", "--scenario", seq.spec.scenario, "--seed", std::to_string(seq.spec.seed)};
  if (seq.spec.duration_s > 0.0) args.insert(args.end(), {"--duration", fmt::format("{:g}", seq.spec.duration_s)});
  for (const auto& kv : seq.spec.set) args.insert(args.end(), {"--set", kv});
  args.insert(args.end(), {"--out", dir.string()});
  return args;
}

Prepared prepare_simulated(const Sequence& seq, const fs::path& dir, const fs::path& logs, const fs::path& exe,
                           const RunnerOptions& options) {
  Prepared p{{(dir / "sequence.bag").string()}, (dir / "config.yaml").string(), (dir / "groundtruth.tum").string(), ""};
  if (fs::exists(dir / "sequence.json")) return p;
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::vector<std::string> argv{exe.string()};
  const auto args = sim_arguments(seq, dir);
  argv.insert(argv.end(), args.begin(), args.end());
  const fs::path log = logs / (seq.spec.name + ".sim.log");
  fs::remove(log);
  if (options.progress) options.progress(fmt::format("simulating {}: {}", seq.spec.name, join_command(argv)));
  const ProcessResult r = run_process(argv, log);
  if (!r.ok()) {
    p.error = "simulation failed: " + failure_reason(r, log);
    return p;
  }
  for (const auto& f : {p.bags.front(), p.config, p.groundtruth}) {
    if (!fs::exists(f)) {
      p.error = fmt::format("simulation wrote no '{}'", f);
      return p;
    }
  }
  write_json(dir / "sequence.json", {{"command", join_command(argv)}, {"wall_time_s", r.wall_time_s}});
  return p;
}

Prepared prepare_recorded(const Sequence& seq, const fs::path& dir) {
  Prepared p{seq.spec.bags, seq.spec.config, (dir / "groundtruth.tum").string(), ""};
  for (const auto& f : seq.spec.bags) {
    if (!fs::exists(f)) p.error = fmt::format("bag '{}' not found", f);
  }
  if (!fs::exists(seq.spec.config)) p.error = fmt::format("config '{}' not found", seq.spec.config);
  if (!p.error.empty()) return p;
  try {
    io::TrajectoryFormat format = io::TrajectoryFormat::kTum;
    bool known = false;
    for (const auto& [value, name] : io::enum_names(io::TrajectoryFormat{})) {
      if (seq.spec.groundtruth_format == name) {
        format = value;
        known = true;
      }
    }
    if (!known) fail(ErrorCode::kConfig, "unknown groundtruth_format '{}'", seq.spec.groundtruth_format);
    const auto gt = io::read_trajectory(seq.spec.groundtruth, format);
    fs::create_directories(dir);
    io::TumWriter writer(p.groundtruth);
    for (const auto& pose : gt) writer.write(pose);
  } catch (const Error& e) {
    p.error = fmt::format("ground truth: {}", e.what());
  }
  return p;
}

bool finished_ok(const fs::path& folder) {
  const auto summary = read_json(folder / "summary.json");
  const auto bench = read_json(folder / "bench.json");
  return summary && summary->value("status", "") == "ok" && bench && bench->value("status", "") == "ok";
}

RunOutcome run_one(const Sequence& seq, const std::string& configuration, const Prepared& prepared,
                   const fs::path& folder, const fs::path& logs, const fs::path& exe, double timeout_s) {
  RunOutcome o{seq.spec.name, configuration, "failed", prepared.error, folder, false, 0.0};
  fs::remove_all(folder);
  const fs::path log = logs / (seq.spec.name + "." + configuration + ".log");
  fs::remove(log);
  std::vector<std::string> argv{exe.string(), "run", "--config", prepared.config};
  for (const auto& b : prepared.bags) argv.insert(argv.end(), {"--bag", b});
  argv.insert(argv.end(), {"--frontend", configuration, "--gt", prepared.groundtruth, "--out", folder.string()});
  for (const auto& kv : seq.spec.run_set) argv.insert(argv.end(), {"--set", kv});
  ProcessResult r;
  if (prepared.error.empty()) {
    r = run_process(argv, log, timeout_s);
    o.wall_time_s = r.wall_time_s;
    const auto summary = read_json(folder / "summary.json");
    if (r.ok() && summary && summary->value("status", "") == "ok") {
      o.status = "ok";
      o.reason.clear();
    } else if (r.exit_code == kExitModelMissing) {
      o.status = "skipped";
      o.reason = "models missing: " + last_line(log);
    } else {
      o.reason = r.ok() ? "run exited 0 without summary.json status ok" : failure_reason(r, log);
    }
  }
  fs::create_directories(folder);
  nlohmann::json j = {{"sequence", seq.spec.name}, {"configuration", configuration}, {"status", o.status},
                      {"reason", o.reason.empty() ? nlohmann::json(nullptr) : nlohmann::json(o.reason)},
                      {"exit_code", r.exit_code}, {"wall_time_s", r.wall_time_s}, {"command", join_command(argv)},
                      {"log", log.string()}, {"groundtruth", prepared.groundtruth},
                      {"sweep", seq.sweep.empty() ? nlohmann::json(nullptr) : nlohmann::json(seq.sweep)},
                      {"group", seq.group.empty() ? nlohmann::json(nullptr) : nlohmann::json(seq.group)},
                      {"seed", seq.spec.scenario.empty() ? nlohmann::json(nullptr) : nlohmann::json(seq.spec.seed)},
                      {"severity_key", seq.severity_key.empty() ? nlohmann::json(nullptr) : nlohmann::json(seq.severity_key)},
                      {"severity", seq.severity ? nlohmann::json(*seq.severity) : nlohmann::json(nullptr)}};
  write_json(folder / "bench.json", j);
  return o;
}

}  // namespace detail

BenchResult run_plan(const Plan& plan, const fs::path& out, const RunnerOptions& options) {
  using detail::Prepared;
  const fs::path exe = options.executable.empty() ? self_executable() : options.executable;
  BenchResult result;
  result.runs_dir = out / "runs";
  const fs::path logs = out / "logs";
  try {
    fs::create_directories(result.runs_dir);
    fs::create_directories(logs);
    std::ofstream(out / "plan.yaml") << plan_to_yaml(plan);
  } catch (const fs::filesystem_error& e) {
    fail(ErrorCode::kIo, "bench: cannot write to '{}': {}", out.string(), e.what());
  }
  const auto sequences = expand(plan);
  const std::size_t total = sequences.size() * plan.configurations.size();
  for (const auto& seq : sequences) {
    const fs::path seq_dir = out / "sequences" / seq.spec.name;
    std::optional<Prepared> prepared;
    for (const auto& configuration : plan.configurations) {
      const fs::path folder = result.runs_dir / seq.spec.name / configuration;
      RunOutcome o{seq.spec.name, configuration, "ok", "", folder, true, 0.0};
      if (options.force || !detail::finished_ok(folder)) {
        if (!prepared) {
          prepared = seq.spec.scenario.empty() ? detail::prepare_recorded(seq, seq_dir)
                                               : detail::prepare_simulated(seq, seq_dir, logs, exe, options);
        }
        o = detail::run_one(seq, configuration, *prepared, folder, logs, exe, plan.timeout_s);
      }
      result.runs.push_back(o);
      if (options.progress) {
        options.progress(fmt::format("[{}/{}] {} x {}: {}{}{}", result.runs.size(), total, o.sequence,
                                     o.configuration, o.reused ? "ok (finished earlier)" : o.status,
                                     o.reason.empty() ? "" : ": " + o.reason,
                                     o.reused || o.status != "ok" ? "" : fmt::format(" ({:.1f} s)", o.wall_time_s)));
      }
    }
  }
  return result;
}

}  // namespace hylivo::bench
