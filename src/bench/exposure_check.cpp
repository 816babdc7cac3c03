#include <hylivo/bench/exposure_check.hpp>

#include <algorithm>
#include <cmath>
#include <unordered_map>
#include <vector>

#include <hylivo/common/error.hpp>

namespace hylivo::bench {

ExposureCheck check_exposure(const CsvTable& exposure, const CsvTable& frames) {
  if (exposure.rows() == 0 || !exposure.has("stamp_ns") || !exposure.has("exposure_s") || !exposure.has("gain")) {
    fail(ErrorCode::kBadData, "exposure table: no rows with stamp_ns, exposure_s, gain (a simulator's exposure.csv)");
  }
  if (frames.rows() == 0 || !frames.has("stamp") || !frames.has("inv_exposure")) {
    fail(ErrorCode::kBadData, "frames table: no rows with stamp and inv_exposure (a run folder's frames.csv)");
  }
  ExposureCheck out;
  out.light_column = exposure.has("light");
  const auto ns = exposure.numeric("stamp_ns"), e = exposure.numeric("exposure_s"), g = exposure.numeric("gain");
  const auto light = exposure.numeric("light");
  std::unordered_map<long long, double> b_at;  // ms → brightness factor (images are ≥ 1 ms apart)
  for (std::size_t i = 0; i < ns.size(); ++i) {
    if (!std::isfinite(ns[i])) continue;
    b_at[std::llround(ns[i] * 1e-6)] = e[i] * g[i] * (out.light_column ? light[i] : 1.0);
  }
  const auto stamp = frames.numeric("stamp"), inv = frames.numeric("inv_exposure");
  if (std::none_of(inv.begin(), inv.end(), [](double v) { return std::isfinite(v); })) {
    fail(ErrorCode::kBadData, "frames table: no inverse-exposure estimate in it (a run without camera update, "
         "e.g. frontend lio)");
  }
  std::vector<double> t, tau, b;
  for (std::size_t i = 0; i < stamp.size(); ++i) {
    if (!std::isfinite(inv[i]) || !std::isfinite(stamp[i])) continue;  // not a camera step
    const auto it = b_at.find(std::llround(stamp[i] * 1e3));
    if (it == b_at.end()) continue;
    if (!t.empty() && !(stamp[i] > t.back())) continue;
    t.push_back(stamp[i]);
    tau.push_back(inv[i]);
    b.push_back(it->second);
  }
  if (t.size() < 3) {
    fail(ErrorCode::kBadData, "exposure check: only {} images in both tables; are they of the same sequence?",
         t.size());
  }
  out.tracking = eval::exposure_tracking(t, tau, b, 1.0);
  return out;
}

}  // namespace hylivo::bench
