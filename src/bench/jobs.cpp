#include <hylivo/bench/jobs.hpp>

#include <algorithm>
#include <fstream>

#include <fmt/format.h>

#include <hylivo/bench/report.hpp>
#include <hylivo/bench/subprocess.hpp>
#include <hylivo/common/error.hpp>
#include <hylivo/config/fields.hpp>

#include "run_steps.hpp"

namespace hylivo::bench {
namespace fs = std::filesystem;
namespace {

fs::path sequence_dir(const fs::path& out, const std::string& sequence) { return out / "sequences" / sequence; }
fs::path run_folder(const fs::path& out, const std::string& sequence, const std::string& configuration) {
  return out / "runs" / sequence / configuration;
}
fs::path report_dir(const fs::path& out) { return out / "report"; }

std::string report_title(const Plan& plan) { return "hylivo benchmark: " + plan.name; }

bool is_learned(const std::string& configuration) {
  return configuration.starts_with("sp_") || configuration.starts_with("xfeat_");
}

std::string sequence_spec(const Sequence& seq, const fs::path& out) {
  if (!seq.spec.scenario.empty()) return join_command(detail::sim_arguments(seq, sequence_dir(out, seq.spec.name)));
  return config::to_yaml(seq.spec);
}

// What bench.json records of a run besides its outcome (run_one): a change must rerun it.
std::string run_spec(const Sequence& seq, const std::string& configuration, const Plan& plan) {
  return nlohmann::json{{"configuration", configuration}, {"timeout_s", plan.timeout_s}, {"sweep", seq.sweep},
                        {"group", seq.group}, {"seed", seq.spec.seed}, {"severity_key", seq.severity_key},
                        {"severity", seq.severity ? nlohmann::json(*seq.severity) : nlohmann::json(nullptr)},
                        {"run_set", seq.spec.run_set}}
      .dump();
}

const Sequence& find_sequence(const std::vector<Sequence>& sequences, const std::string& name) {
  for (const auto& s : sequences) {
    if (s.spec.name == name) return s;
  }
  std::vector<std::string> names;
  for (const auto& s : sequences) names.push_back(s.spec.name);
  fail(ErrorCode::kUsage, "bench: the plan has no sequence '{}' (its sequences: {}); list the jobs with --list-jobs",
       name, fmt::join(names, ", "));
}

void write_text(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp);
    out << text;
    if (!out) fail(ErrorCode::kIo, "bench: cannot write '{}'; check the folder is writable", path.string());
  }
  fs::rename(tmp, path);
}

void prepare_job(const Sequence& seq, const fs::path& out, const RunnerOptions& options) {
  const fs::path dir = sequence_dir(out, seq.spec.name);
  const fs::path logs = out / "logs";
  fs::create_directories(logs);
  fs::remove(dir / "sequence.json");  // the engine asked for it again: simulate afresh
  if (!seq.spec.scenario.empty()) {
    const fs::path exe = options.executable.empty() ? self_executable() : options.executable;
    const detail::Prepared p = detail::prepare_simulated(seq, dir, logs, exe, options);
    if (!p.error.empty()) {
      fail(ErrorCode::kConfig, "sequence '{}': {} (log: {})", seq.spec.name, p.error,
           (logs / (seq.spec.name + ".sim.log")).string());
    }
    return;
  }
  const detail::Prepared p = detail::prepare_recorded(seq, dir);
  if (!p.error.empty()) fail(ErrorCode::kFileNotFound, "sequence '{}': {}", seq.spec.name, p.error);
  write_text(dir / "sequence.json", nlohmann::json{{"recorded", true}, {"bags", p.bags}, {"config", p.config},
                                                   {"groundtruth", p.groundtruth}}.dump(2) + "\n");
}

void run_job_of(const Plan& plan, const Sequence& seq, const std::string& configuration, const fs::path& out,
                const RunnerOptions& options) {
  if (std::find(plan.configurations.begin(), plan.configurations.end(), configuration) == plan.configurations.end()) {
    fail(ErrorCode::kUsage, "bench: the plan has no configuration '{}' (its configurations: {})", configuration,
         fmt::join(plan.configurations, ", "));
  }
  const fs::path dir = sequence_dir(out, seq.spec.name);
  if (!fs::exists(dir / "sequence.json")) {
    fail(ErrorCode::kFileNotFound, "bench: sequence '{}' is not prepared ({} missing); run the job sequence:{} first",
         seq.spec.name, (dir / "sequence.json").string(), seq.spec.name);
  }
  const detail::Prepared prepared =
      seq.spec.scenario.empty()
          ? detail::Prepared{seq.spec.bags, seq.spec.config, (dir / "groundtruth.tum").string(), ""}
          : detail::Prepared{{(dir / "sequence.bag").string()}, (dir / "config.yaml").string(),
                             (dir / "groundtruth.tum").string(), ""};
  const fs::path logs = out / "logs";
  fs::create_directories(logs);
  const fs::path exe = options.executable.empty() ? self_executable() : options.executable;
  const RunOutcome o = detail::run_one(seq, configuration, prepared, run_folder(out, seq.spec.name, configuration),
                                       logs, exe, plan.timeout_s);
  if (options.progress) {
    options.progress(fmt::format("{} x {}: {}{}{}", o.sequence, o.configuration, o.status,
                                 o.reason.empty() ? "" : ": " + o.reason,
                                 o.status == "ok" ? fmt::format(" ({:.1f} s)", o.wall_time_s) : ""));
  }
}

void report_job(const Plan& plan, const fs::path& out, const RunnerOptions& options) {
  write_text(out / "plan.yaml", plan_to_yaml(plan));
  ReportOptions report;
  report.title = report_title(plan);
  const ReportTables t = write_report(collect_runs({out / "runs"}), report_dir(out), report);
  if (options.progress) options.progress(t.accuracy_markdown + "report: " + (report_dir(out) / "index.html").string());
}

}  // namespace

JobResources run_resources(const std::string& configuration) {
  if (is_learned(configuration)) return {2, 1000};
  if (configuration == "orb_hd") return {2, 600};
  return {1, 500};
}

JobResources sequence_resources(const Sequence& sequence) {
  if (sequence.spec.scenario.empty()) return {1, 500};
  return {2, 1000};
}

JobResources report_resources() { return {1, 1000}; }

nlohmann::json list_jobs(const Plan& plan, const fs::path& out) {
  nlohmann::json sequences = nlohmann::json::array();
  nlohmann::json runs = nlohmann::json::array();
  nlohmann::json report_inputs = nlohmann::json::array();
  for (const auto& seq : expand(plan)) {
    const std::string& name = seq.spec.name;
    const fs::path marker = sequence_dir(out, name) / "sequence.json";
    nlohmann::json inputs = nlohmann::json::array();
    if (seq.spec.scenario.empty()) {
      for (const auto& b : seq.spec.bags) inputs.push_back(b);
      inputs.push_back(seq.spec.config);
      inputs.push_back(seq.spec.groundtruth);
    }
    const JobResources sr = sequence_resources(seq);
    sequences.push_back({{"id", "sequence:" + name}, {"name", name},
                         {"kind", seq.spec.scenario.empty() ? "recorded" : "simulated"},
                         {"output", marker.string()}, {"inputs", inputs}, {"spec", sequence_spec(seq, out)},
                         {"threads", sr.threads}, {"mem_mb", sr.mem_mb}});
    for (const auto& configuration : plan.configurations) {
      const JobResources rr = run_resources(configuration);
      const fs::path bench_json = run_folder(out, name, configuration) / "bench.json";
      runs.push_back({{"id", fmt::format("run:{}:{}", name, configuration)}, {"sequence", name},
                      {"configuration", configuration}, {"input", marker.string()}, {"output", bench_json.string()},
                      {"log", (out / "logs" / (name + "." + configuration + ".log")).string()},
                      {"spec", run_spec(seq, configuration, plan)}, {"threads", rr.threads},
                      {"mem_mb", rr.mem_mb}});
      report_inputs.push_back(bench_json.string());
    }
  }
  const JobResources rep = report_resources();
  return {{"plan", plan.name}, {"out", out.string()}, {"sequences", sequences}, {"runs", runs},
          {"report", {{"id", "report"}, {"inputs", report_inputs},
                      {"output", (report_dir(out) / "report.json").string()}, {"spec", report_title(plan)},
                      {"threads", rep.threads}, {"mem_mb", rep.mem_mb}}}};
}

void run_job(const Plan& plan, const fs::path& out, const std::string& id, const RunnerOptions& options) {
  try {
    if (id == "report") return report_job(plan, out, options);
    const auto sequences = expand(plan);
    if (id.starts_with("sequence:")) return prepare_job(find_sequence(sequences, id.substr(9)), out, options);
    if (id.starts_with("run:")) {
      const std::string rest = id.substr(4);
      const std::size_t colon = rest.rfind(':');
      if (colon != std::string::npos) {
        return run_job_of(plan, find_sequence(sequences, rest.substr(0, colon)), rest.substr(colon + 1), out, options);
      }
    }
  } catch (const fs::filesystem_error& e) {
    fail(ErrorCode::kIo, "bench: job {}: {}", id, e.what());
  }
  fail(ErrorCode::kUsage, "bench: unknown job '{}' (sequence:<seq>, run:<seq>:<configuration> or report; "
       "list them with --list-jobs)", id);
}

std::vector<fs::path> unfinished_runs(const Plan& plan, const fs::path& out) {
  std::vector<fs::path> folders;
  for (const auto& seq : expand(plan)) {
    for (const auto& configuration : plan.configurations) {
      const fs::path folder = run_folder(out, seq.spec.name, configuration);
      if (fs::exists(folder / "bench.json") && !detail::finished_ok(folder)) folders.push_back(folder);
    }
  }
  return folders;
}

}  // namespace hylivo::bench
