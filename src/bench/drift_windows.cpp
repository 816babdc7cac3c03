#include <hylivo/bench/drift_windows.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include <hylivo/common/error.hpp>

namespace hylivo::bench {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double median(std::vector<double> v) {
  if (v.empty()) return kNaN;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

bool finite(double v) { return std::isfinite(v); }

/// The frames.csv columns the windows read (all NaN where a column is missing).
struct FrameColumns {
  std::vector<double> stamp, eig_min, eig_max, patches, used, rejected, outcome, initial, inliers, tau;
  std::vector<char> camera;
  explicit FrameColumns(const CsvTable& f)
      : stamp(f.numeric("stamp")),
        eig_min(f.numeric("lio_eig_pos_min")),
        eig_max(f.numeric("lio_eig_pos_max")),
        patches(f.numeric("SparseMapSize")),
        used(f.numeric("vio_patches_used")),
        rejected(f.numeric("vio_patches_rejected")),
        outcome(f.numeric("hybrid_outcome")),
        initial(f.numeric("initial_matches")),
        inliers(f.numeric("inlier_matches")),
        tau(f.numeric("inv_exposure")) {
    const std::vector<std::string> kind = f.text("kind");
    camera.resize(kind.size());
    for (std::size_t i = 0; i < kind.size(); ++i) camera[i] = kind[i] == "camera" ? 1 : 0;
  }
};

/// `last`: the window includes its end (the run's last pose).
void fill_from_frames(const FrameColumns& c, double t_first_s, bool last, DriftWindow& w) {
  std::vector<double> ratio, patches, inlier_ratio;
  double used = 0.0, rejected = 0.0;
  int camera_steps = 0, with_outcome = 0, skipped = 0;
  double tau_first = kNaN, tau_last = kNaN;
  for (std::size_t i = 0; i < c.stamp.size(); ++i) {
    const double t = c.stamp[i] - t_first_s;
    if (!(t >= w.t0_s && (t < w.t1_s || (last && t <= w.t1_s)))) continue;
    if (finite(c.eig_min[i]) && finite(c.eig_max[i]) && c.eig_max[i] > 0.0) ratio.push_back(c.eig_min[i] / c.eig_max[i]);
    if (c.camera[i] == 0) continue;
    ++camera_steps;
    if (finite(c.patches[i])) patches.push_back(c.patches[i]);
    if (finite(c.used[i]) && finite(c.rejected[i])) {
      used += c.used[i];
      rejected += c.rejected[i];
    }
    if (finite(c.outcome[i])) {
      ++with_outcome;
      if (c.outcome[i] > 1.5) ++skipped;
    }
    if (finite(c.initial[i]) && finite(c.inliers[i]) && c.initial[i] > 0.0) inlier_ratio.push_back(c.inliers[i] / c.initial[i]);
    if (finite(c.tau[i]) && c.tau[i] > 0.0) {
      if (!finite(tau_first)) tau_first = c.tau[i];
      tau_last = c.tau[i];
    }
  }
  w.lidar_eig_ratio = median(ratio);
  w.patches = median(patches);
  w.rejected_fraction = used + rejected > 0.0 ? rejected / (used + rejected) : kNaN;
  w.skipped_fraction = with_outcome > 0 ? static_cast<double>(skipped) / with_outcome : kNaN;
  w.inlier_ratio = median(inlier_ratio);
  w.log_tau_change = camera_steps > 0 && finite(tau_first) ? std::log(tau_last / tau_first) : kNaN;
}

}  // namespace

std::vector<DriftWindow> drift_windows(const eval::ApeResult& ape, const CsvTable& frames, double window_s) {
  if (!(window_s > 0.0)) fail(ErrorCode::kConfig, "drift windows: the window must be positive (got {} s)", window_s);
  const std::size_t n = std::min(ape.ref.size(), ape.est_aligned.size());
  if (n == 0) fail(ErrorCode::kBadData, "drift windows: the APE has no associated poses");
  const TimeNs first = ape.ref.front().stamp;
  const double span_s = to_seconds(ape.ref[n - 1].stamp - first);
  const auto count = std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(span_s / window_s - 1e-9)));
  const auto error_at = [&](std::size_t i) -> Eigen::Vector3d {
    return ape.est_aligned[i].p_world_body - ape.ref[i].p_world_body;
  };
  const FrameColumns columns(frames);
  const double first_s = to_seconds(first);
  std::vector<DriftWindow> out(count);
  std::size_t i = 0;  // first pose at or after the window's start
  for (std::size_t k = 0; k < count; ++k) {
    DriftWindow& w = out[k];
    w.t0_s = static_cast<double>(k) * window_s;
    w.t1_s = k + 1 == count ? span_s : static_cast<double>(k + 1) * window_s;
    std::size_t j = i;  // first pose at or after the window's end (n - 1 for the last window)
    while (j < n && (k + 1 == count || to_seconds(ape.ref[j].stamp - first) < w.t1_s)) {
      w.max_error_m = std::max(w.max_error_m, ape.errors.size() > j ? ape.errors[j] : error_at(j).norm());
      ++j;
    }
    const std::size_t end = k + 1 == count ? n - 1 : std::min(j, n - 1);
    w.drift_m = (error_at(end) - error_at(std::min(i, n - 1))).norm();
    fill_from_frames(columns, first_s, k + 1 == count, w);
    i = j;
  }
  return out;
}

std::string describe(const DriftWindow& w) {
  std::vector<std::string> parts;
  if (finite(w.lidar_eig_ratio) && w.lidar_eig_ratio < kDegenerateEigRatio) {
    parts.push_back(fmt::format("LiDAR degenerate ({:.0e})", w.lidar_eig_ratio));
  }
  if (finite(w.skipped_fraction) && w.skipped_fraction >= 0.2) {
    parts.push_back(fmt::format("{:.0f} % camera updates skipped", 100.0 * w.skipped_fraction));
  }
  if (finite(w.patches) && w.patches < 20.0) parts.push_back(fmt::format("{:.0f} patches", w.patches));
  if (finite(w.rejected_fraction) && w.rejected_fraction >= 0.3) {
    parts.push_back(fmt::format("{:.0f} % patches rejected", 100.0 * w.rejected_fraction));
  }
  if (finite(w.inlier_ratio) && w.inlier_ratio < 0.5) {
    parts.push_back(fmt::format("inlier ratio {:.2f}", w.inlier_ratio));
  }
  if (finite(w.log_tau_change) && std::abs(w.log_tau_change) >= std::log(1.5)) {
    parts.push_back(fmt::format("τ ×{:.2f}", std::exp(w.log_tau_change)));
  }
  std::string s;
  for (const auto& p : parts) s += (s.empty() ? "" : "; ") + p;
  return s;
}

nlohmann::json to_json(const DriftWindow& w) {
  const auto num = [](double v) { return finite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  return {{"t0_s", w.t0_s},
          {"t1_s", w.t1_s},
          {"drift_m", w.drift_m},
          {"max_error_m", w.max_error_m},
          {"lidar_eig_ratio", num(w.lidar_eig_ratio)},
          {"patches", num(w.patches)},
          {"rejected_fraction", num(w.rejected_fraction)},
          {"skipped_fraction", num(w.skipped_fraction)},
          {"inlier_ratio", num(w.inlier_ratio)},
          {"log_tau_change", num(w.log_tau_change)}};
}

const DriftWindow& worst_window(const std::vector<DriftWindow>& windows) {
  return *std::max_element(windows.begin(), windows.end(),
                           [](const DriftWindow& a, const DriftWindow& b) { return a.drift_m < b.drift_m; });
}

}  // namespace hylivo::bench
