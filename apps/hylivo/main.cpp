// hylivo command line: one binary, one subcommand per task. Errors thrown as
// hylivo::Error become one line "hylivo <cmd>: error: ..." and their exit code.
#include <algorithm>
#include <cstdio>
#include <exception>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <hylivo/common/error.hpp>

#include "command.hpp"

namespace hylivo::cli {

std::vector<CommandSpec>& commands() {
  static std::vector<CommandSpec> registry;
  return registry;
}

bool register_command(CommandSpec spec) {
  commands().push_back(std::move(spec));
  return true;
}

int& exit_code() {
  static int code = 0;
  return code;
}

}  // namespace hylivo::cli

int main(int argc, char** argv) {
  using namespace hylivo;
  CLI::App app{"hylivo: LiDAR-inertial-visual odometry with hybrid visual front-ends, and its benchmark"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "hylivo 0.1.0");
  app.footer(
      "Quick start:\n  ./hylivo demo     simulate the default sequence, run every configuration, report\n"
      "  ./hylivo test     build and run the whole test suite (ctest)\n"
      "Run './hylivo COMMAND --help' for a command's options.");
  auto& specs = cli::commands();
  std::sort(specs.begin(), specs.end(), [](const auto& a, const auto& b) { return a.order < b.order; });
  for (const auto& spec : specs) {
    CLI::App* sub = app.add_subcommand(spec.name, spec.summary);
    spec.setup(*sub);
  }
  // `test` is run by the ./hylivo launcher (it calls ctest); listed here for --help.
  app.add_subcommand("test", "build and run the whole test suite (handled by the ./hylivo launcher)")
      ->callback([] {
        fmt::print(stderr, "hylivo test: run it through the launcher: ./hylivo test\n");
        cli::exit_code() = static_cast<int>(ErrorCode::kUsage);
      });
  std::string active = "hylivo";
  try {
    try {
      app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
      return app.exit(e);
    }
  } catch (const Error& e) {
    for (const auto* sub : app.get_subcommands()) active = "hylivo " + sub->get_name();
    fmt::print(stderr, "{}: error: {}\n", active, e.what());
    return static_cast<int>(e.code());
  } catch (const std::exception& e) {
    for (const auto* sub : app.get_subcommands()) active = "hylivo " + sub->get_name();
    fmt::print(stderr, "{}: internal error: {} (please report this with the command line)\n", active, e.what());
    return static_cast<int>(ErrorCode::kInternal);
  }
  return cli::exit_code();
}
