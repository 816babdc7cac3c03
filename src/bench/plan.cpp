#include <hylivo/bench/plan.hpp>

#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <hylivo/common/error.hpp>
#include <hylivo/config/fields.hpp>

namespace hylivo::bench {
namespace {

bool valid_name(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' || c == '-' || c == '.';
  });
}

void check_sequence(const SequenceSpec& s, const std::string& where) {
  if (!valid_name(s.name)) {
    fail(ErrorCode::kConfig, "plan: {} needs a 'name' of letters, digits, '_', '-' or '.', got '{}'", where, s.name);
  }
  const bool simulated = !s.scenario.empty();
  const bool recorded = !s.bags.empty();
  if (simulated == recorded) {
    fail(ErrorCode::kConfig, "plan: sequence '{}' needs either 'scenario' (simulated) or 'bags' with 'config' and "
         "'groundtruth' (recorded)", s.name);
  }
  if (recorded && (s.config.empty() || s.groundtruth.empty())) {
    fail(ErrorCode::kConfig, "plan: recorded sequence '{}' needs 'config' and 'groundtruth'", s.name);
  }
  for (const auto* list : {&s.set, &s.run_set}) {
    for (const auto& kv : *list) {
      if (kv.find('=') == std::string::npos) {
        fail(ErrorCode::kConfig, "plan: sequence '{}': override '{}' must be key=value", s.name, kv);
      }
    }
  }
}

void check_plan(const Plan& plan) {
  if (plan.configurations.empty()) fail(ErrorCode::kConfig, "plan: 'configurations' is empty; list e.g. [sd, orb_hd]");
  const auto& known = all_configurations();
  for (const auto& c : plan.configurations) {
    if (std::find(known.begin(), known.end(), c) == known.end()) {
      const std::string best = config::closest_match(c, known);
      fail(ErrorCode::kConfig, "plan: unknown configuration '{}' (valid: {}){}", c, fmt::join(known, ", "),
           best.empty() ? "" : "; did you mean '" + best + "'?");
    }
  }
  if (plan.sequences.empty() && plan.sweeps.empty()) {
    fail(ErrorCode::kConfig, "plan: no 'sequences' and no 'sweeps'; add at least one");
  }
  for (const auto& sw : plan.sweeps) {
    if (sw.scenario.empty() || sw.key.empty() || sw.values.empty()) {
      fail(ErrorCode::kConfig, "plan: sweep '{}' needs 'scenario', 'key' and a non-empty 'values' list", sw.name);
    }
  }
  for (const auto& s : plan.sequences) {
    if (!s.seeds.empty() && s.scenario.empty()) {
      fail(ErrorCode::kConfig, "plan: sequence '{}': 'seeds' needs a simulated sequence ('scenario')", s.name);
    }
    if (std::set<int>(s.seeds.begin(), s.seeds.end()).size() != s.seeds.size()) {
      fail(ErrorCode::kConfig, "plan: sequence '{}': a seed is listed twice in 'seeds'", s.name);
    }
  }
  std::set<std::string> names;
  for (const auto& s : expand(plan)) {
    check_sequence(s.spec, "a sequence");
    if (!names.insert(s.spec.name).second) fail(ErrorCode::kConfig, "plan: sequence name '{}' is used twice", s.spec.name);
  }
}

}  // namespace

const std::vector<std::string>& all_configurations() {
  // The names of pipeline::Frontend (hylivo/pipeline/config.hpp), in the paper's order. Kept here
  // so that the benchmark does not link the estimator: it only runs `hylivo run` as a subprocess.
  static const std::vector<std::string> names = {"lio", "sd", "orb_hd", "sp_sg", "sp_lg", "xfeat_mnn", "xfeat_lg"};
  return names;
}

Plan parse_plan(const std::string& yaml_text) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    fail(ErrorCode::kConfig, "plan: not valid YAML: {}", e.what());
  }
  Plan plan = config::read_yaml<Plan>(root);
  check_plan(plan);
  return plan;
}

Plan load_plan(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) fail(ErrorCode::kFileNotFound, "plan file '{}' not found (or use --plan default)", path.string());
  std::stringstream text;
  text << in.rdbuf();
  return parse_plan(text.str());
}

Plan default_plan() {
  Plan plan;
  plan.name = "default";
  plan.configurations = all_configurations();
  for (const char* scenario : {"steady", "quad", "cave", "valley", "corridor"}) {
    SequenceSpec s;
    s.name = scenario;
    s.scenario = scenario;
    plan.sequences.push_back(s);
  }
  return plan;
}

Plan demo_plan() {
  Plan plan;
  plan.name = "demo";
  plan.configurations = all_configurations();
  SequenceSpec s;
  s.name = "steady";
  s.scenario = "steady";
  // 20 s keeps the demo at about a quarter of an hour on 2 cores: xfeat_lg
  // (LighterGlue on up to 4096 keypoints) dominates; `hylivo demo --duration` changes it.
  s.duration_s = 20.0;
  plan.sequences.push_back(s);
  return plan;
}

std::string plan_to_yaml(const Plan& plan) { return config::to_yaml(plan); }

std::vector<Sequence> expand(const Plan& plan) {
  std::vector<Sequence> out;
  for (const auto& s : plan.sequences) {
    if (s.seeds.empty()) {
      out.push_back({s, "", "", "", std::nullopt});
      continue;
    }
    for (const int seed : s.seeds) {
      Sequence seq{s, "", s.name, "", std::nullopt};
      seq.spec.name = fmt::format("{}_s{}", s.name, seed);
      seq.spec.seed = seed;
      seq.spec.seeds.clear();
      out.push_back(std::move(seq));
    }
  }
  for (const auto& sw : plan.sweeps) {
    for (const double value : sw.values) {
      Sequence seq;
      seq.spec.name = fmt::format("{}_{:g}", sw.name.empty() ? sw.scenario : sw.name, value);
      seq.spec.scenario = sw.scenario;
      seq.spec.seed = sw.seed;
      seq.spec.duration_s = sw.duration_s;
      seq.spec.set = sw.set;
      seq.spec.set.push_back(fmt::format("{}={:g}", sw.key, value));
      seq.sweep = sw.name.empty() ? sw.scenario : sw.name;
      seq.severity_key = sw.key;
      seq.severity = value;
      out.push_back(std::move(seq));
    }
  }
  return out;
}

}  // namespace hylivo::bench
