#include <hylivo/bench/report.hpp>

#include <cstdlib>
#include <fstream>

#include <hylivo/common/error.hpp>

#include "report_page.hpp"

namespace hylivo::bench {
namespace fs = std::filesystem;
namespace {

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) fail(ErrorCode::kIo, "report: cannot write '{}'; check the folder is writable", path.string());
}

std::string html_escape(const std::string& s) {
  std::string out;
  for (const char c : s) {
    switch (c) {
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '&': out += "&amp;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string page(const std::string& title) {
  std::string head = detail::kPageHead;
  const std::string t = html_escape(title);
  for (std::size_t at = head.find("@TITLE@"); at != std::string::npos; at = head.find("@TITLE@", at + t.size())) {
    head.replace(at, 7, t);
  }
  return head + detail::kPageScript + detail::kPageTail;
}

}  // namespace

fs::path find_plotly_js() {
  std::vector<fs::path> candidates;
  if (const char* env = std::getenv("HYLIVO_PLOTLY_JS"); env != nullptr && env[0] != '\0') candidates.emplace_back(env);
  candidates.emplace_back("/usr/share/python3-plotly/plotly.js");
  candidates.emplace_back(fs::path(HYLIVO_SOURCE_DIR) / "node_modules/plotly.js-dist-min/plotly.min.js");
  for (const auto& c : candidates) {
    if (fs::is_regular_file(c)) return c;
  }
  fail(ErrorCode::kFileNotFound, "report: plotly.js not found (looked in $HYLIVO_PLOTLY_JS and {}); install it with "
       "'apt-get install python3-plotly' (listed in deps/debian-packages.txt) or set HYLIVO_PLOTLY_JS",
       candidates[candidates.size() - 2].string());
}

ReportTables write_report(const std::vector<RunRecord>& runs, const fs::path& out_dir, const ReportOptions& options) {
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) fail(ErrorCode::kIo, "report: cannot create '{}': {}", out_dir.string(), ec.message());
  ReportTables t = make_tables(runs);
  write_text(out_dir / "accuracy.md", t.accuracy_markdown);
  write_text(out_dir / "accuracy.csv", t.accuracy_csv);
  write_text(out_dir / "stages.md", t.stages_markdown);
  write_text(out_dir / "stages.csv", t.stages_csv);
  write_text(out_dir / "resources.md", t.resources_markdown);
  write_text(out_dir / "resources.csv", t.resources_csv);
  if (!t.seeds_markdown.empty()) {
    write_text(out_dir / "seeds.md", t.seeds_markdown);
    write_text(out_dir / "seeds.csv", t.seeds_csv);
  }
  if (!t.exposure_markdown.empty()) {
    write_text(out_dir / "exposure.md", t.exposure_markdown);
    write_text(out_dir / "exposure.csv", t.exposure_csv);
  }
  if (!t.drift_markdown.empty()) {
    write_text(out_dir / "drift.md", t.drift_markdown);
    write_text(out_dir / "drift.csv", t.drift_csv);
  }
  write_text(out_dir / "report.md",
             "# " + options.title + "\n\n## Accuracy\n\n" + t.accuracy_markdown +
                 (t.seeds_markdown.empty() ? "" : "\n## Over seeds\n\n" + t.seeds_markdown) +
                 (t.exposure_markdown.empty() ? "" : "\n## Inverse exposure\n\n" + t.exposure_markdown) +
                 (t.drift_summary_markdown.empty() ? "" : "\n## Where the error grows\n\n" + t.drift_summary_markdown) +
                 "\n## Time per stage\n\n" + t.stages_markdown + "\n## Resources\n\n" + t.resources_markdown);
  write_text(out_dir / "report.json", t.json.dump(2) + "\n");
  if (options.html) {
    const fs::path plotly = find_plotly_js();
    fs::copy_file(plotly, out_dir / "plotly.js", fs::copy_options::overwrite_existing, ec);
    if (ec) fail(ErrorCode::kIo, "report: cannot copy '{}' into '{}': {}", plotly.string(), out_dir.string(), ec.message());
    write_text(out_dir / "data.js", "window.HYLIVO_REPORT = " + plot_data(runs, t).dump() + ";\n");
    write_text(out_dir / "index.html", page(options.title));
  }
  return t;
}

}  // namespace hylivo::bench
