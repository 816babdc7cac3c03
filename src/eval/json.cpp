#include <hylivo/eval/json.hpp>

namespace hylivo::eval {

nlohmann::json to_json(const ErrorStats& s) {
  return {{"rmse", s.rmse}, {"mean", s.mean}, {"median", s.median}, {"std", s.std},
          {"min", s.min},   {"max", s.max},   {"n", s.n}};
}

nlohmann::json to_json(const Sim3& T) {
  nlohmann::json R = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) R.push_back({T.R(r, 0), T.R(r, 1), T.R(r, 2)});
  return {{"rotation", R}, {"translation", {T.t.x(), T.t.y(), T.t.z()}}, {"scale", T.s}};
}

nlohmann::json to_json(const ResourceSummary& s) {
  nlohmann::json j = {{"peak_rss_mb", s.peak_rss_mb},
                      {"mean_rss_mb", s.mean_rss_mb},
                      {"mean_cpu_percent", s.mean_cpu_percent},
                      {"peak_cpu_percent", s.peak_cpu_percent},
                      {"gpu_available", s.gpu_available},
                      {"samples", s.samples},
                      {"peak_gpu_mem_mb", nullptr},
                      {"mean_gpu_util_percent", nullptr}};
  if (s.gpu_available) {
    j["peak_gpu_mem_mb"] = s.peak_gpu_mem_mb;
    j["mean_gpu_util_percent"] = s.mean_gpu_util_percent;
  }
  return j;
}

}  // namespace hylivo::eval
