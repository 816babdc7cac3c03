#include <algorithm>
#include <cmath>
#include <filesystem>

#include <hylivo/bench/report.hpp>
#include <hylivo/common/error.hpp>
#include <hylivo/io/point_cloud_file.hpp>
#include <hylivo/io/trajectory_io.hpp>

namespace hylivo::bench {
namespace {

constexpr std::size_t kMaxPoints = 1500;
/// Points of a map in the 3-D view: what WebGL draws at once without effort
/// (a 60 s steady map has ≈ 300 000).
constexpr std::size_t kMaxMapPoints = 20000;

std::size_t stride(std::size_t n) { return std::max<std::size_t>(1, (n + kMaxPoints - 1) / kMaxPoints); }

nlohmann::json series(const std::vector<double>& v, std::size_t step) {
  nlohmann::json out = nlohmann::json::array();
  for (std::size_t i = 0; i < v.size(); i += step) {
    out.push_back(std::isnan(v[i]) ? nlohmann::json(nullptr) : nlohmann::json(v[i]));
  }
  return out;
}

nlohmann::json trajectory(const RunRecord& r) {
  const auto& ape = *r.ape;
  const std::size_t step = stride(ape.errors.size());
  std::vector<double> t, gx, gy, ex, ey;
  const double t0 = to_seconds(ape.ref.front().stamp);
  for (std::size_t i = 0; i < ape.ref.size(); ++i) {
    t.push_back(to_seconds(ape.ref[i].stamp) - t0);
    gx.push_back(ape.ref[i].p_world_body.x());
    gy.push_back(ape.ref[i].p_world_body.y());
    ex.push_back(ape.est_aligned[i].p_world_body.x());
    ey.push_back(ape.est_aligned[i].p_world_body.y());
  }
  return {{"t", series(t, step)},          {"gt_x", series(gx, step)}, {"gt_y", series(gy, step)},
          {"est_x", series(ex, step)},     {"est_y", series(ey, step)}, {"err", series(ape.errors, step)},
          {"yaw_err", series(ape.yaw_errors_deg, step)}, {"rmse", ape.stats.rmse}, {"max", ape.stats.max}};
}

nlohmann::json frames(const RunRecord& r) {
  const std::vector<std::string> kinds = r.frames.text("kind");
  std::vector<std::size_t> camera;
  for (std::size_t i = 0; i < kinds.size(); ++i) {
    if (kinds[i] == "camera") camera.push_back(i);
  }
  const std::size_t step = stride(camera.size());
  const auto stamps = r.frames.numeric("stamp");
  const double t0 = stamps.empty() ? 0.0 : stamps.front();
  nlohmann::json out;
  for (const char* name : {"stamp", "SparseMapSize", "FeatureNum", "initial_matches", "inlier_matches"}) {
    const auto v = r.frames.numeric(name);
    std::vector<double> picked;
    for (std::size_t k = 0; k < camera.size(); k += step) {
      picked.push_back(std::string(name) == "stamp" ? v[camera[k]] - t0 : v[camera[k]]);
    }
    out[std::string(name) == "stamp" ? "t" : name] = series(picked, 1);
  }
  return out;
}

nlohmann::json resources(const RunRecord& r) {
  const std::size_t step = stride(r.resources.rows());
  nlohmann::json out;
  for (const char* name : {"t_s", "cpu_percent", "rss_mb", "gpu_util_percent", "gpu_mem_mb"}) {
    out[name] = series(r.resources.numeric(name), step);
  }
  return out;
}

/// Millimetres are enough for a plot and keep data.js small.
double mm(double v) { return std::round(v * 1000.0) / 1000.0; }

/// The run's map for the 3-D view: at most kMaxMapPoints points (every n-th),
/// in the ground truth's frame when there is an APE alignment, with 0xRRGGBB
/// colours (or the intensity), the estimated and the ground-truth trajectory.
nlohmann::json map_view(const RunRecord& r) {
  namespace fs = std::filesystem;
  fs::path file;
  for (const char* name : {"map.ply", "map.pcd"}) {
    if (fs::exists(r.folder / name)) file = r.folder / name;
  }
  if (file.empty()) return nullptr;
  io::PointCloud cloud;
  try {
    cloud = io::read_point_cloud(file);
  } catch (const Error& e) {
    return {{"error", e.what()}};
  }
  const eval::Sim3 align = r.ape ? r.ape->alignment : eval::Sim3{};
  const std::size_t step = std::max<std::size_t>(1, (cloud.size() + kMaxMapPoints - 1) / kMaxMapPoints);
  nlohmann::json x = nlohmann::json::array(), y = x, z = x, c = x;
  for (std::size_t i = 0; i < cloud.size(); i += step) {
    const Eigen::Vector3d p = align.apply(cloud.xyz[i].cast<double>());
    x.push_back(mm(p.x()));
    y.push_back(mm(p.y()));
    z.push_back(mm(p.z()));
    if (cloud.has_colour()) {
      const auto& rgb = cloud.rgb[i];
      c.push_back((rgb[0] << 16) | (rgb[1] << 8) | rgb[2]);
    } else if (!cloud.intensity.empty()) {
      c.push_back(std::round(cloud.intensity[i] * 100.0) / 100.0);
    }
  }
  nlohmann::json out = {{"points", cloud.size()}, {"shown", x.size()}, {"x", x}, {"y", y}, {"z", z},
                        {"colour", cloud.has_colour() ? "rgb" : (cloud.intensity.empty() ? "none" : "intensity")},
                        {"c", c}};
  const auto path = [&](const std::vector<StampedPose>& poses, bool apply) {
    const std::size_t s = stride(poses.size());
    nlohmann::json px = nlohmann::json::array(), py = px, pz = px;
    for (std::size_t i = 0; i < poses.size(); i += s) {
      const Eigen::Vector3d p = apply ? align.apply(poses[i].p_world_body) : poses[i].p_world_body;
      px.push_back(mm(p.x()));
      py.push_back(mm(p.y()));
      pz.push_back(mm(p.z()));
    }
    return nlohmann::json{{"x", px}, {"y", py}, {"z", pz}};
  };
  if (r.ape) {
    out["est"] = path(r.ape->est_aligned, false);
    out["gt"] = path(r.ape->ref, false);
  } else if (fs::exists(r.folder / "trajectory.tum")) {
    try {
      out["est"] = path(io::read_trajectory(r.folder / "trajectory.tum", io::TrajectoryFormat::kTum), false);
    } catch (const Error&) {
      // a run without a readable trajectory still shows its map
    }
  }
  return out;
}

nlohmann::json sweeps(const std::vector<RunRecord>& runs) {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& r : runs) {
    if (r.sweep.empty() || !r.severity) continue;
    auto& s = out[r.sweep];
    s["key"] = r.severity_key;
    auto& c = s["configurations"][r.configuration];
    c["severity"].push_back(*r.severity);
    c["rmse"].push_back(r.ape ? nlohmann::json(r.ape->stats.rmse) : nlohmann::json(nullptr));
    c["status"].push_back(r.status);
  }
  return out;
}

}  // namespace

nlohmann::json plot_data(const std::vector<RunRecord>& runs, const ReportTables& tables) {
  nlohmann::json data = tables.json;
  data["stage_columns"] = stage_columns();
  nlohmann::json list = nlohmann::json::array();
  for (const auto& r : runs) {
    nlohmann::json j = {{"sequence", r.sequence}, {"configuration", r.configuration}, {"status", r.status},
                        {"reason", r.status == "ok" ? r.ape_error : r.reason}};
    if (r.status == "ok") {
      if (r.ape) j["trajectory"] = trajectory(r);
      if (r.frames.rows() > 0) j["frames"] = frames(r);
      if (r.resources.rows() > 0) j["resources"] = resources(r);
      if (nlohmann::json m = map_view(r); !m.is_null()) j["map"] = std::move(m);
    }
    list.push_back(std::move(j));
  }
  data["runs"] = list;
  data["sweeps"] = sweeps(runs);
  return data;
}

}  // namespace hylivo::bench
