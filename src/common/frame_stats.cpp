#include <hylivo/common/frame_stats.hpp>
#include <hylivo/common/frame_stats_csv.hpp>

#include <fmt/format.h>

namespace hylivo {

std::string frame_stats_csv_header() {
  std::string out = "stamp,kind";
  for (const auto name : kColumnNames) {
    out += ',';
    out += name;
  }
  out += '\n';
  return out;
}

void append_frame_stats_csv(std::string& buffer, const FrameStats& row) {
  fmt::format_to(std::back_inserter(buffer), "{:.9f},{}", to_seconds(row.stamp),
                 row.kind == StepKind::kLidar ? "lidar" : "camera");
  for (const double v : row.values) {
    buffer += ',';
    if (!std::isnan(v)) fmt::format_to(std::back_inserter(buffer), "{:.6g}", v);
  }
  buffer += '\n';
}

}  // namespace hylivo
