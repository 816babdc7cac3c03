#pragma once
// Runs a child process (the hylivo binary itself, for isolation: a crash of
// one run cannot stop the benchmark) with its output in a log file.
#include <filesystem>
#include <string>
#include <vector>

namespace hylivo::bench {

struct ProcessResult {
  int exit_code = -1;     ///< exit status; -1 when killed by a signal
  int signal = 0;         ///< terminating signal (0: none)
  bool timed_out = false;
  double wall_time_s = 0.0;
  [[nodiscard]] bool ok() const { return exit_code == 0; }
};

/// Runs argv[0] with argv, stdout and stderr appended to `log`. timeout_s > 0
/// kills the child (SIGKILL to its process group) after that long.
/// Throws hylivo::Error(kIo) when the log cannot be opened or fork fails.
ProcessResult run_process(const std::vector<std::string>& argv, const std::filesystem::path& log,
                          double timeout_s = 0.0);

/// Runs argv (argv[0] looked up on PATH) with this process's terminal and waits: its exit status, 128 + the
/// signal that ended it, or 127 when it cannot be started. For tools whose output the user reads (snakemake).
int run_attached(const std::vector<std::string>& argv);

/// The first executable `name` on PATH; empty when there is none.
std::filesystem::path find_in_path(const std::string& name);

/// Path of the running executable (/proc/self/exe).
std::filesystem::path self_executable();

/// The last non-empty line of a text file (for failure reasons); "" when none.
std::string last_line(const std::filesystem::path& path);

/// Shell-quoted command line, for logs and summaries.
std::string join_command(const std::vector<std::string>& argv);

}  // namespace hylivo::bench
