// hylivo report: tables and an HTML report made from run folders alone.
#include <filesystem>
#include <string>
#include <vector>

#include <fmt/format.h>

#include <hylivo/bench/report.hpp>

#include "command.hpp"

namespace hylivo::cli {
namespace {

struct ReportArgs {
  std::vector<std::string> dirs;
  std::string out;
  std::string align = "se3";
  double max_dt = 0.01;
  std::string title = bench::ReportOptions{}.title;
  bool no_html = false;
};

void run_report(const ReportArgs& a) {
  std::vector<std::filesystem::path> dirs(a.dirs.begin(), a.dirs.end());
  eval::ApeOptions ape;
  ape.alignment = eval::parse_alignment(a.align);
  ape.max_dt_s = a.max_dt;
  const auto runs = bench::collect_runs(dirs, ape);
  const std::filesystem::path out = a.out.empty() ? dirs.front() / "report" : std::filesystem::path(a.out);
  bench::ReportOptions options;
  options.title = a.title;
  options.html = !a.no_html;
  const bench::ReportTables t = bench::write_report(runs, out, options);
  fmt::print("{}\n{}\n{}\n{} run folders; report written to {}\n", t.accuracy_markdown, t.stages_markdown,
             t.resources_markdown, runs.size(), (out / (options.html ? "index.html" : "report.md")).string());
}

void setup_report(CLI::App& sub) {
  auto args = std::make_shared<ReportArgs>();
  sub.add_option("dirs", args->dirs, "run folders or folders containing them (e.g. a bench folder)")->required();
  sub.add_option("--out", args->out, "report folder (default: FIRST_DIR/report)");
  sub.add_option("--align", args->align, "se3, sim3, origin or none")->capture_default_str();
  sub.add_option("--max-dt", args->max_dt, "association window (s)")->capture_default_str();
  sub.add_option("--title", args->title, "report title");
  sub.add_flag("--no-html", args->no_html, "only the Markdown/CSV/JSON tables");
  sub.callback([args] { run_report(*args); });
}

const bool registered = register_command(
    {"report", "accuracy/time/resource tables and an HTML report from run folders", 85, &setup_report});

}  // namespace
}  // namespace hylivo::cli
