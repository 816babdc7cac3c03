#pragma once
// A benchmark plan (YAML): sequences × configurations, plus optional
// robustness sweeps of one simulator parameter.
//
//   name: default
//   configurations: [lio, sd, orb_hd, sp_sg, sp_lg, xfeat_mnn, xfeat_lg]
//   sequences:
//     - {name: steady, scenario: steady, seed: 1}                  # simulated
//     - {name: cave, scenario: cave, seeds: [1, 2, 3]}             # one sequence per seed: cave_s1 ...
//     - {name: cave_raw, scenario: cave, seed: 1,
//        run_set: [vio.illumination_window_px=0]}                   # run keys for every configuration
//     - {name: campus, bags: [a.bag], config: c.yaml, groundtruth: gt.csv,
//        groundtruth_format: newer_college}                          # recorded
//   sweeps:
//     - {name: illum, scenario: steady, seed: 1, duration_s: 20,
//        key: camera.illumination_switch_factor, values: [1, 2, 4]}
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace hylivo::bench {

struct SequenceSpec {
  std::string name;
  // simulated: `hylivo sim --scenario S --seed N [--duration D] [--set k=v]...`
  std::string scenario;
  int seed = 1;
  /// Several seeds: one sequence `<name>_s<seed>` each, summarised together (median, range) in the
  /// report's seeds table — on LiDAR-degenerate sequences one seed says little.
  std::vector<int> seeds;
  double duration_s = 0.0;  ///< 0: the scenario's default
  std::vector<std::string> set;
  /// Run-config overrides key=value for every configuration on this sequence (`hylivo run --set`): e.g. the
  /// same scenario on raw images, `vio.illumination_window_px=0`, as its own row.
  std::vector<std::string> run_set;
  // recorded: bags + config + ground truth
  std::vector<std::string> bags;
  std::string config;
  std::string groundtruth;
  std::string groundtruth_format = "tum";
};
template <class V>
void fields(V& v, SequenceSpec& s) {
  v("name", s.name, "sequence name (table row; folder name)");
  v("scenario", s.scenario, "simulator scenario (simulated sequences)");
  v("seed", s.seed, "simulator seed");
  v("seeds", s.seeds, "several simulator seeds: one sequence <name>_s<seed> each, summarised together");
  v("duration_s", s.duration_s, "simulated duration (0: scenario default)");
  v("set", s.set, "simulator overrides key=value");
  v("run_set", s.run_set, "run-config overrides key=value for every configuration on this sequence (hylivo run --set)");
  v("bags", s.bags, "bag files (recorded sequences)");
  v("config", s.config, "run config (recorded sequences)");
  v("groundtruth", s.groundtruth, "ground-truth file (recorded sequences)");
  v("groundtruth_format", s.groundtruth_format, "tum, newer_college or subt_mrs");
}

struct SweepSpec {
  std::string name;
  std::string scenario;
  int seed = 1;
  double duration_s = 0.0;
  std::vector<std::string> set;  ///< fixed overrides
  std::string key;               ///< the swept simulator key
  std::vector<double> values;    ///< severities
};
template <class V>
void fields(V& v, SweepSpec& s) {
  v("name", s.name, "sweep name");
  v("scenario", s.scenario, "simulator scenario");
  v("seed", s.seed, "simulator seed");
  v("duration_s", s.duration_s, "simulated duration (0: scenario default)");
  v("set", s.set, "fixed simulator overrides key=value");
  v("key", s.key, "simulator key swept (--set key=value)");
  v("values", s.values, "severity values");
}

struct Plan {
  std::string name = "custom";
  std::vector<std::string> configurations;
  std::vector<SequenceSpec> sequences;
  std::vector<SweepSpec> sweeps;
  double timeout_s = 0.0;  ///< per run (0: none)
};
template <class V>
void fields(V& v, Plan& p) {
  v("name", p.name, "plan name");
  v("configurations", p.configurations, "lio, sd, orb_hd, sp_sg, sp_lg, xfeat_mnn, xfeat_lg");
  v("sequences", p.sequences, "");
  v("sweeps", p.sweeps, "");
  v("timeout_s", p.timeout_s, "per-run time limit in seconds (0: none)");
}

/// One sequence to prepare and run, after expanding sweeps.
struct Sequence {
  SequenceSpec spec;
  std::string sweep;                ///< empty unless produced by a sweep
  std::string group;                ///< the plan's name of a multi-seed sequence (empty otherwise)
  std::string severity_key;
  std::optional<double> severity;
};

/// Every configuration name the benchmark knows, in table order.
const std::vector<std::string>& all_configurations();

/// Reads and checks a plan (throws hylivo::Error(kConfig) naming the problem).
Plan load_plan(const std::filesystem::path& path);
/// Parses a plan from YAML text (same checks).
Plan parse_plan(const std::string& yaml_text);
/// The four simulated scenarios (steady, quad, cave, valley) × all configurations.
Plan default_plan();
/// One short simulated sequence × all configurations (hylivo demo).
Plan demo_plan();
/// `plan` as YAML (written into the bench folder).
std::string plan_to_yaml(const Plan& plan);

/// Sequences first (a sequence with `seeds` as `<name>_s<seed>`, one per seed), then each sweep value as
/// its own sequence `<sweep>_<value>`.
std::vector<Sequence> expand(const Plan& plan);

}  // namespace hylivo::bench
