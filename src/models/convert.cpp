#include <hylivo/models/convert.hpp>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <opencv2/core.hpp>

#include <hylivo/common/error.hpp>
#include <hylivo/features/superpoint.hpp>
#include <hylivo/features/xfeat.hpp>
#include <hylivo/glue/matchers.hpp>

extern char** environ;

namespace hylivo::models {

namespace {

namespace fs = std::filesystem;
using features::ModelConversion;

constexpr std::string_view kTorchInstall =
    "sudo apt-get update && sudo apt-get install -y --no-install-recommends python3-torch";

/// Runs argv[0] (looked up in PATH); stdout and stderr go to `log` (empty: inherited). Exit status, or -1.
int run(const std::vector<std::string>& argv, const fs::path& log) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  if (!log.empty()) {
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  }
  pid_t pid = 0;
  const int spawned = posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) return -1;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return -1;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string last_line(const fs::path& file) {
  std::ifstream in(file);
  std::string line, last;
  while (std::getline(in, line)) {
    if (line.find_first_not_of(" \t\r") != std::string::npos) last = line;
  }
  return last.empty() ? "no output" : last;
}

bool torch_available(const fs::path& log) { return run({"python3", "-c", "import torch"}, log) == 0; }

// Debian's python3-torch, installed on first use as ./hylivo installs its packages.
void ensure_torch(const fs::path& log, const fs::path& checkpoint) {
  if (torch_available(log)) return;
  if (::geteuid() != 0) {
    fail(ErrorCode::kModelMissing, "converting {} needs PyTorch (Debian python3-torch); install it with: {}, then run "
         "the command again", checkpoint.filename().string(), kTorchInstall);
  }
  fmt::print(stderr, "hylivo: installing python3-torch (Debian) to convert {} ...\n", checkpoint.filename().string());
  const fs::path script = fs::path(HYLIVO_SOURCE_DIR) / "scripts" / "install-deps.sh";
  if (run({script.string(), "python3-torch"}, {}) != 0 || !torch_available(log)) {
    fail(ErrorCode::kModelMissing, "could not install python3-torch to convert {}; install it with: {}",
         checkpoint.filename().string(), kTorchInstall);
  }
}

}  // namespace

void convert_checkpoint(ModelConversion conversion, const fs::path& checkpoint, const fs::path& output) {
  const fs::path log = output.parent_path() / "convert.log";
  ensure_torch(log, checkpoint);
  const fs::path scripts = fs::path(HYLIVO_SOURCE_DIR) / "scripts";
  std::vector<std::string> argv{"python3"};
  switch (conversion) {
    case ModelConversion::kCheckpoint:
      argv.push_back((scripts / "convert_checkpoint.py").string());
      break;
    case ModelConversion::kSuperPointOnnx:
      argv.push_back((scripts / "export_superpoint_onnx.py").string());
      break;
    case ModelConversion::kNone:
      fail(ErrorCode::kInternal, "convert_checkpoint called for a model that needs no conversion");
  }
  argv.push_back(checkpoint.string());
  argv.push_back(output.string());
  if (run(argv, log) != 0 || !fs::is_regular_file(output)) {
    fail(ErrorCode::kModelMissing, "converting {} failed: {}", checkpoint.filename().string(), last_line(log));
  }
}

void validate_model(const features::ModelSpec& spec, const fs::path& file) {
  try {
    const features::FeaturesConfig config;
    const cv::Mat blank = cv::Mat::zeros(480, 640, CV_8U);
    features::Features f;
    if (spec.key == "superpoint") {
      features::SuperPointExtractor(file, config).extract(blank, f);
    } else if (spec.key == "xfeat") {
      features::XFeatExtractor(file, config).extract(blank, f);
    } else if (spec.key == "lighterglue" || spec.key == "superpoint_lightglue") {
      const int descriptors = spec.key == "lighterglue" ? 64 : 256;
      const glue::LightGlueWeights w = glue::load_lightglue(file.string());
      if (w.input_dim != descriptors) {
        fail(ErrorCode::kModelMissing, "it takes {}-d descriptors, {} gives {}", w.input_dim, spec.key, descriptors);
      }
    } else if (spec.key == "superglue_outdoor" || spec.key == "superglue_indoor") {
      (void)glue::load_superglue(file.string());
    } else {
      fail(ErrorCode::kInternal, "no validation for model '{}'", spec.key);
    }
  } catch (const Error& e) {
    fail(ErrorCode::kModelMissing, "{} is not a usable {} model: {}; nothing was installed", file.filename().string(),
         spec.key, e.what());
  }
}

}  // namespace hylivo::models
