#include <hylivo/io/trajectory_io.hpp>

#include <cmath>
#include <cstdlib>
#include <sstream>

#include <fmt/format.h>

#include <hylivo/common/error.hpp>

namespace hylivo::io {
namespace {

/// Splits on commas and/or whitespace.
std::vector<std::string> split_fields(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (const char c : line) {
    if (c == ',' || c == ' ' || c == '\t' || c == '\r') {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else {
      cur.push_back(c);
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

bool parse_double(const std::string& s, double& out) {
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return end != s.c_str() && *end == '\0';
}

bool parse_int(const std::string& s, long long& out) {
  char* end = nullptr;
  out = std::strtoll(s.c_str(), &end, 10);
  return end != s.c_str() && *end == '\0';
}

struct Context {
  const std::filesystem::path& path;
  std::size_t line_no;
};

[[noreturn]] void bad_line(const Context& ctx, const std::string& what) {
  fail(ErrorCode::kBadData, "{}:{}: {}; fix or remove this line", ctx.path.string(), ctx.line_no, what);
}

/// Exact decimal seconds -> ns (a double cannot hold ns at epoch times).
bool parse_seconds(const std::string& s, TimeNs& out) {
  const auto dot = s.find('.');
  const std::string whole = s.substr(0, dot);
  const std::string frac = dot == std::string::npos ? "" : s.substr(dot + 1);
  long long sec = 0;
  const bool negative = !whole.empty() && whole[0] == '-';
  if (!(whole.empty() || whole == "-" || parse_int(whole, sec))) return false;
  if (frac.find_first_not_of("0123456789") != std::string::npos) return false;
  TimeNs ns = 0;
  TimeNs scale = kNsPerSec / 10;
  for (std::size_t i = 0; i < frac.size() && i < 9; ++i, scale /= 10) ns += (frac[i] - '0') * scale;
  if (frac.size() > 9 && frac[9] >= '5') ++ns;
  const TimeNs magnitude = (negative ? -sec : sec) * kNsPerSec + ns;
  out = negative ? -magnitude : magnitude;
  return !(whole.empty() && frac.empty());
}

TimeNs parse_stamp(const std::vector<std::string>& f, TrajectoryFormat format, const Context& ctx) {
  if (format == TrajectoryFormat::kTum) {
    TimeNs t = 0;
    if (parse_seconds(f[0], t)) return t;
    double s = 0;  // exponent notation
    if (!parse_double(f[0], s) || !std::isfinite(s)) bad_line(ctx, fmt::format("bad time stamp '{}'", f[0]));
    return from_seconds(s);
  }
  if (format == TrajectoryFormat::kNewerCollege) {
    long long sec = 0;
    long long nsec = 0;
    if (!parse_int(f[0], sec) || !parse_int(f[1], nsec) || nsec < 0 || nsec >= kNsPerSec) {
      bad_line(ctx, fmt::format("bad sec/nsec '{}, {}'", f[0], f[1]));
    }
    return static_cast<TimeNs>(sec) * kNsPerSec + static_cast<TimeNs>(nsec);
  }
  long long ns = 0;
  if (!parse_int(f[0], ns)) {
    double d = 0;  // some exports write the ns stamp in floating-point notation
    if (!parse_double(f[0], d) || !std::isfinite(d)) bad_line(ctx, fmt::format("bad ns time stamp '{}'", f[0]));
    ns = static_cast<long long>(std::llround(d));
  }
  return static_cast<TimeNs>(ns);
}

StampedPose parse_pose(const std::vector<std::string>& f, TrajectoryFormat format, const Context& ctx) {
  const std::size_t first = format == TrajectoryFormat::kNewerCollege ? 2 : 1;
  if (f.size() != first + 7) {
    bad_line(ctx, fmt::format("expected {} values, got {}", first + 7, f.size()));
  }
  std::array<double, 7> v{};
  for (std::size_t i = 0; i < 7; ++i) {
    if (!parse_double(f[first + i], v[i])) bad_line(ctx, fmt::format("'{}' is not a number", f[first + i]));
    if (!std::isfinite(v[i])) bad_line(ctx, fmt::format("non-finite value '{}'", f[first + i]));
  }
  StampedPose pose;
  pose.stamp = parse_stamp(f, format, ctx);
  pose.p_world_body = Eigen::Vector3d(v[0], v[1], v[2]);
  Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
  if (q.norm() < 1e-6) bad_line(ctx, "zero quaternion");
  pose.q_world_body = q.normalized();
  return pose;
}

bool is_header_line(const std::vector<std::string>& f) {
  double d = 0;
  return !f.empty() && !parse_double(f[0], d);
}

}  // namespace

std::vector<StampedPose> read_trajectory(const std::filesystem::path& path, TrajectoryFormat format) {
  std::ifstream in(path);
  if (!std::filesystem::exists(path) || !in) {
    fail(ErrorCode::kFileNotFound, "trajectory file '{}' not found; check the path", path.string());
  }
  std::vector<StampedPose> poses;
  std::string line;
  Context ctx{path, 0};
  bool header_allowed = format != TrajectoryFormat::kTum;
  while (std::getline(in, line)) {
    ++ctx.line_no;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    const auto f = split_fields(line);
    if (f.empty()) continue;
    if (header_allowed && is_header_line(f)) {
      header_allowed = false;
      continue;
    }
    header_allowed = false;
    StampedPose pose = parse_pose(f, format, ctx);
    if (!poses.empty() && pose.stamp <= poses.back().stamp) {
      bad_line(ctx, fmt::format("time goes backwards or repeats ({:.9f} s after {:.9f} s)", to_seconds(pose.stamp),
                                to_seconds(poses.back().stamp)));
    }
    poses.push_back(pose);
  }
  if (poses.empty()) {
    fail(ErrorCode::kBadData, "trajectory file '{}' holds no poses; is it the right file and format ({})?",
         path.string(), format == TrajectoryFormat::kTum ? "tum" : format == TrajectoryFormat::kNewerCollege
                                                                       ? "newer_college"
                                                                       : "subt_mrs");
  }
  return poses;
}

std::string format_tum_line(const StampedPose& pose) {
  const TimeNs magnitude = pose.stamp < 0 ? -pose.stamp : pose.stamp;
  const char* sign = pose.stamp < 0 ? "-" : "";
  const auto& p = pose.p_world_body;
  const auto& q = pose.q_world_body;
  return fmt::format("{}{}.{:09d} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g}", sign, magnitude / kNsPerSec, magnitude % kNsPerSec, p.x(), p.y(), p.z(),
                     q.x(), q.y(), q.z(), q.w());
}

TumWriter::TumWriter(const std::filesystem::path& path) : path_(path), out_(path, std::ios::trunc) {
  if (!out_) fail(ErrorCode::kIo, "cannot write trajectory file '{}'; check the folder exists and is writable", path.string());
}

void TumWriter::write(const StampedPose& pose) {
  out_ << format_tum_line(pose) << '\n';
  out_.flush();
  if (!out_) fail(ErrorCode::kIo, "writing '{}' failed (disk full?)", path_.string());
  ++count_;
}

}  // namespace hylivo::io
