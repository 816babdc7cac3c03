#pragma once
// Subcommand registry of the hylivo CLI. Each cmd_*.cpp registers itself:
//
//   namespace { const bool registered = hylivo::cli::register_command(
//       {"info", "show topics, types, counts, rates of bags", 10, &setup_info}); }
//
// where setup_info(CLI::App& sub) adds options and a callback to `sub`. A
// callback reports failure by throwing hylivo::Error; main() turns it into one
// line on stderr and the error's exit code.
#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace hylivo::cli {

struct CommandSpec {
  std::string name;
  std::string summary;
  int order = 100;  ///< position in --help
  std::function<void(CLI::App&)> setup;
};

bool register_command(CommandSpec spec);
std::vector<CommandSpec>& commands();

/// Exit code a command asks for without an error (e.g. eval thresholds); 0 by default.
int& exit_code();

/// "skipped sp_sg: models superpoint, superglue_outdoor missing; get them with: hylivo models fetch superpoint
/// superglue_outdoor" (missing_models.cpp); `reason` where the configuration's models are all found.
std::string skipped_configuration_line(const std::string& configuration, const std::string& reason);

}  // namespace hylivo::cli
