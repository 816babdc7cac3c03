#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include <fmt/format.h>

#include <hylivo/bench/drift_windows.hpp>
#include <hylivo/bench/plan.hpp>
#include <hylivo/bench/report.hpp>
#include <hylivo/eval/json.hpp>
#include <hylivo/common/frame_stats.hpp>

namespace hylivo::bench {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

template <class T>
void add_unique(std::vector<T>& v, const T& x) {
  if (std::find(v.begin(), v.end(), x) == v.end()) v.push_back(x);
}

const RunRecord* find_run(const std::vector<RunRecord>& runs, const std::string& seq, const std::string& cfg) {
  for (const auto& r : runs) {
    if (r.sequence == seq && r.configuration == cfg) return &r;
  }
  return nullptr;
}

std::vector<double> present(const std::vector<double>& v) {
  std::vector<double> out;
  for (const double x : v) {
    if (!std::isnan(x)) out.push_back(x);
  }
  return out;
}

double mean_of(const std::vector<double>& v) {
  if (v.empty()) return kNaN;
  double s = 0.0;
  for (const double x : v) s += x;
  return s / static_cast<double>(v.size());
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

std::string num(double v, int digits) { return std::isnan(v) ? "" : fmt::format("{:.{}f}", v, digits); }
nlohmann::json jnum(double v) { return std::isnan(v) ? nlohmann::json(nullptr) : nlohmann::json(v); }

std::string cell_text(const RunRecord* r, double best_rmse, double best_max) {
  if (r == nullptr) return "–";
  if (r->status != "ok") return r->status;
  if (!r->ape) return "n/a";
  const auto& s = r->ape->stats;
  const auto mark = [](double v, double best) {
    const std::string t = format_metres(v);
    return v == best ? fmt::format("**{}**", t) : t;
  };
  return fmt::format("{} / {}", mark(s.rmse, best_rmse), mark(s.max, best_max));
}

/// Header and rule of a Markdown table with one column per configuration (`rule`: each column's rule cell).
std::string markdown_header(const std::string& first, const std::vector<std::string>& configurations,
                            const char* rule_cell) {
  std::string head = fmt::format("| {} |", first);
  std::string rule = "|---|";
  for (const auto& c : configurations) {
    head += fmt::format(" {} |", c);
    rule += rule_cell;
  }
  return fmt::format("{}\n{}\n", head, rule);
}

void accuracy(const std::vector<RunRecord>& runs, ReportTables& t) {
  t.accuracy_markdown = markdown_header("Sequence", t.configurations, "---|");
  t.accuracy_csv = "sequence,configuration,status,ape_rmse_m,ape_max_m,ape_mean_m,ape_median_m,ape_std_m,ape_n,"
                   "realtime_factor,reason\n";
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& seq : t.sequences) {
    double best_rmse = std::numeric_limits<double>::infinity();
    double best_max = best_rmse;
    for (const auto& c : t.configurations) {
      const RunRecord* r = find_run(runs, seq, c);
      if (r != nullptr && r->ape) {
        best_rmse = std::min(best_rmse, r->ape->stats.rmse);
        best_max = std::min(best_max, r->ape->stats.max);
      }
    }
    t.accuracy_markdown += fmt::format("| {} |", seq);
    for (const auto& c : t.configurations) {
      const RunRecord* r = find_run(runs, seq, c);
      t.accuracy_markdown += fmt::format(" {} |", cell_text(r, best_rmse, best_max));
      if (r == nullptr) continue;
      const bool has = r->ape.has_value();
      const auto s = has ? r->ape->stats : eval::ErrorStats{};
      std::string reason = r->status == "ok" ? r->ape_error : r->reason;
      std::replace(reason.begin(), reason.end(), ',', ';');
      t.accuracy_csv += fmt::format("{},{},{},{},{},{},{},{},{},{},{}\n", seq, c, r->status, has ? num(s.rmse, 6) : "",
                                    has ? num(s.max, 6) : "", has ? num(s.mean, 6) : "", has ? num(s.median, 6) : "",
                                    has ? num(s.std, 6) : "", has ? std::to_string(s.n) : "",
                                    num(r->realtime_factor, 3), reason);
      rows.push_back({{"sequence", seq}, {"configuration", c}, {"status", r->status},
                      {"reason", r->status == "ok" ? r->ape_error : r->reason},
                      {"ape_translation_m", has ? eval::to_json(s) : nlohmann::json(nullptr)},
                      {"realtime_factor", jnum(r->realtime_factor)}, {"wall_time_s", jnum(r->wall_time_s)},
                      {"sweep", r->sweep}, {"severity_key", r->severity_key},
                      {"severity", r->severity ? nlohmann::json(*r->severity) : nlohmann::json(nullptr)},
                      {"folder", r->folder.string()}});
    }
    t.accuracy_markdown += "\n";
  }
  t.accuracy_markdown += "\nAPE translation RMSE / max (m) after SE(3) Umeyama alignment; best per sequence in bold.\n";
  t.json["accuracy"] = rows;
}

void stages(const std::vector<RunRecord>& runs, ReportTables& t) {
  t.stages_markdown = markdown_header("Stage (ms, mean per step that ran it)", t.configurations, "---:|");
  t.stages_csv = "configuration,stage,mean_ms,median_ms,p90_ms,max_ms,count\n";
  nlohmann::json j = nlohmann::json::object();
  for (const auto& stage : stage_columns()) {
    std::string line = fmt::format("| {} |", stage);
    bool any = false;
    for (const auto& c : t.configurations) {
      std::vector<double> all;
      for (const auto& r : runs) {
        if (r.configuration != c || r.status != "ok") continue;
        const auto v = present(r.frames.numeric(stage));
        all.insert(all.end(), v.begin(), v.end());
      }
      const double m = mean_of(all);
      line += fmt::format(" {} |", num(m, 3));
      if (all.empty()) continue;
      any = true;
      t.stages_csv += fmt::format("{},{},{},{},{},{},{}\n", c, stage, num(m, 4), num(quantile(all, 0.5), 4),
                                  num(quantile(all, 0.9), 4), num(quantile(all, 1.0), 4), all.size());
      j[c][stage] = {{"mean_ms", m}, {"median_ms", quantile(all, 0.5)}, {"p90_ms", quantile(all, 0.9)},
                     {"max_ms", quantile(all, 1.0)}, {"count", all.size()}};
    }
    if (any) t.stages_markdown += fmt::format("{}\n", line);
  }
  t.json["stages"] = j;
}

/// Multi-seed sequences: per group × configuration, the APE RMSE median and range over the seeds.
void seeds(const std::vector<RunRecord>& runs, ReportTables& t) {
  std::vector<std::string> groups;
  for (const auto& r : runs) {
    if (!r.group.empty()) add_unique(groups, r.group);
  }
  if (groups.empty()) return;
  t.seeds_markdown = markdown_header("Sequence (seeds)", t.configurations, "---|");
  t.seeds_csv = "sequence,configuration,seeds_ok,seeds_run,ape_rmse_median_m,ape_rmse_min_m,ape_rmse_max_m\n";
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& g : groups) {
    t.seeds_markdown += fmt::format("| {} |", g);
    for (const auto& c : t.configurations) {
      std::vector<double> rmse;
      int n_runs = 0;
      for (const auto& r : runs) {
        if (r.group != g || r.configuration != c) continue;
        ++n_runs;
        if (r.ape) rmse.push_back(r.ape->stats.rmse);
      }
      if (n_runs == 0) {
        t.seeds_markdown += "  |";
        continue;
      }
      const double median = rmse.empty() ? kNaN : quantile(rmse, 0.5);
      const double lo = rmse.empty() ? kNaN : *std::min_element(rmse.begin(), rmse.end());
      const double hi = rmse.empty() ? kNaN : *std::max_element(rmse.begin(), rmse.end());
      t.seeds_markdown += rmse.empty() ? " n/a |"
                                       : fmt::format(" {} [{}–{}] ({}/{}) |", format_metres(median), format_metres(lo),
                                                     format_metres(hi), rmse.size(), n_runs);
      t.seeds_csv += fmt::format("{},{},{},{},{},{},{}\n", g, c, rmse.size(), n_runs, num(median, 6), num(lo, 6), num(hi, 6));
      rows.push_back({{"sequence", g}, {"configuration", c}, {"seeds_ok", rmse.size()}, {"seeds_run", n_runs},
                      {"ape_rmse_median_m", jnum(median)}, {"ape_rmse_min_m", jnum(lo)}, {"ape_rmse_max_m", jnum(hi)}});
    }
    t.seeds_markdown += "\n";
  }
  t.seeds_markdown += "\nAPE translation RMSE (m) over the seeds: median [min–max] (seeds with a result / seeds run).\n";
  t.json["seeds"] = rows;
}

// τ against the simulator's exposure · gain · light, where the sequence has exposure.csv.
void exposure(const std::vector<RunRecord>& runs, ReportTables& t) {
  if (std::none_of(runs.begin(), runs.end(), [](const RunRecord& r) { return r.exposure.has_value(); })) return;
  t.exposure_markdown = markdown_header("Sequence", t.configurations, "---|");
  t.exposure_csv = "sequence,configuration,images,corr_levels,slope_levels,corr_changes_1s,slope_changes_1s,"
                   "sd_log_brightness,light_column\n";
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& seq : t.sequences) {
    std::string line = fmt::format("| {} |", seq);
    bool any = false;
    for (const auto& c : t.configurations) {
      const RunRecord* r = find_run(runs, seq, c);
      if (r == nullptr || !r->exposure) {
        line += "  |";
        continue;
      }
      any = true;
      const eval::ExposureTracking& x = r->exposure->tracking;
      line += std::isnan(x.corr_levels) ? std::string(" constant |")
                                        : fmt::format(" {} / {} |", num(x.corr_levels, 2), num(x.corr_changes, 2));
      t.exposure_csv += fmt::format("{},{},{},{},{},{},{},{},{}\n", seq, c, x.n, num(x.corr_levels, 4),
                                    num(x.slope_levels, 4), num(x.corr_changes, 4), num(x.slope_changes, 4),
                                    num(x.sd_log_b, 4), r->exposure->light_column ? 1 : 0);
      rows.push_back({{"sequence", seq},
                      {"configuration", c},
                      {"images", x.n},
                      {"corr_levels", jnum(x.corr_levels)},
                      {"slope_levels", jnum(x.slope_levels)},
                      {"corr_changes_1s", jnum(x.corr_changes)},
                      {"slope_changes_1s", jnum(x.slope_changes)},
                      {"sd_log_brightness", x.sd_log_b}});
    }
    if (any) t.exposure_markdown += line + "\n";
  }
  t.exposure_markdown +=
      "\nInverse exposure τ against the simulator's 1/(exposure · gain · light): correlation of the logs / of their "
      "changes over 1 s (1: τ follows; constant: exposure and light never changed). Cloud shadows and a headlamp light the scene "
      "unevenly, which a global τ cannot follow.\n";
  t.json["exposure"] = rows;
}

// Where each run accumulates its error: 5 s windows (drift_windows.hpp).
void drift(const std::vector<RunRecord>& runs, ReportTables& t) {
  constexpr double kWindowS = 5.0;
  std::map<const RunRecord*, std::vector<DriftWindow>> windows;
  for (const auto& r : runs) {
    if (r.status == "ok" && r.ape && !r.ape->ref.empty()) windows[&r] = drift_windows(*r.ape, r.frames, kWindowS);
  }
  if (windows.empty()) return;
  t.drift_csv = "sequence,configuration,t0_s,t1_s,drift_m,max_error_m,lidar_eig_ratio,patches,rejected_fraction,"
                "skipped_fraction,inlier_ratio,log_tau_change\n";
  t.drift_summary_markdown = "| Sequence | Configuration | worst window (s) | error gained there (mm) | share | "
                             "what frames.csv shows there |\n|---|---|---|---:|---:|---|\n";
  nlohmann::json rows = nlohmann::json::array();
  std::string tables;
  for (const auto& seq : t.sequences) {
    struct RunWindows {
      std::string configuration;
      const std::vector<DriftWindow>* windows;
      const DriftWindow* worst;
    };
    std::vector<RunWindows> columns;
    for (const auto& c : t.configurations) {
      const auto found = windows.find(find_run(runs, seq, c));
      if (found == windows.end()) continue;
      columns.push_back({c, &found->second, &worst_window(found->second)});
    }
    if (columns.empty()) continue;
    std::size_t rows_n = 0;
    for (const auto& [c, w, worst] : columns) rows_n = std::max(rows_n, w->size());
    std::string head = "| window (s) | LiDAR λmin/λmax |";
    std::string rule = "|---|---:|";
    for (const auto& [c, w, worst] : columns) {
      head += fmt::format(" {} |", c);
      rule += "---:|";
    }
    tables += fmt::format("### {}\n\n{}\n{}\n", seq, head, rule);
    for (std::size_t k = 0; k < rows_n; ++k) {
      double ratio = kNaN;
      std::string window;
      for (const auto& [c, w, worst] : columns) {
        if (k < w->size()) {
          window = fmt::format("{:.0f}–{:.0f}", (*w)[k].t0_s, (*w)[k].t1_s);
          if (std::isnan(ratio)) ratio = (*w)[k].lidar_eig_ratio;
        }
      }
      std::string line = fmt::format("| {} | {} |", window, std::isnan(ratio) ? "" : fmt::format("{:.0e}", ratio));
      for (const auto& [c, w, worst] : columns) {
        if (k >= w->size()) {
          line += "  |";
          continue;
        }
        const DriftWindow& d = (*w)[k];
        const std::string v = fmt::format("{:.1f}", 1e3 * d.drift_m);
        line += &d == worst ? fmt::format(" **{}** |", v) : fmt::format(" {} |", v);
      }
      tables += line + "\n";
    }
    tables += "\n";
    for (const auto& [c, w, worst_ptr] : columns) {
      double total = 0.0;
      for (const DriftWindow& d : *w) {
        total += d.drift_m;
        t.drift_csv += fmt::format("{},{},{:.3f},{:.3f},{:.6f},{:.6f},{},{},{},{},{},{}\n", seq, c, d.t0_s, d.t1_s,
                                   d.drift_m, d.max_error_m, num(d.lidar_eig_ratio, 8), num(d.patches, 1),
                                   num(d.rejected_fraction, 4), num(d.skipped_fraction, 4), num(d.inlier_ratio, 4),
                                   num(d.log_tau_change, 4));
        nlohmann::json row = to_json(d);
        row["sequence"] = seq;
        row["configuration"] = c;
        rows.push_back(std::move(row));
      }
      const DriftWindow& worst = *worst_ptr;
      const std::string what = describe(worst);
      t.drift_summary_markdown += fmt::format("| {} | {} | {:.0f}–{:.0f} | {:.1f} | {} | {} |\n", seq, c, worst.t0_s,
                                              worst.t1_s, 1e3 * worst.drift_m,
                                              total > 0.0 ? fmt::format("{:.0f} %", 100.0 * worst.drift_m / total) : "",
                                              what.empty() ? "–" : what);
    }
  }
  const std::string note =
      "\nError gained in a window: |e(end) − e(start)|, e = SE(3)-aligned estimate − truth (mm); share: of the "
      "sum over the run's windows. LiDAR λmin/λmax: the weakest over the strongest direction of the LiDAR's "
      "position information (< 1e-3: degenerate). The last column names what stands out in frames.csv there: "
      "LiDAR degeneracy, skipped camera updates (hybrid_outcome ≥ 2), < 20 patches, ≥ 30 % patches rejected, "
      "RANSAC inlier ratio < 0.5, inverse exposure changed by ≥ 1.5×.\n";
  t.drift_summary_markdown += note;
  t.drift_markdown = t.drift_summary_markdown + "\nPer window (mm; the worst of each run in bold):\n\n" + tables;
  t.json["drift"] = rows;
}

std::vector<double> pooled(const std::vector<RunRecord>& runs, const std::string& cfg, const std::string& column) {
  std::vector<double> all;
  for (const auto& r : runs) {
    if (r.configuration != cfg || r.status != "ok") continue;
    const auto v = present(r.resources.numeric(column));
    all.insert(all.end(), v.begin(), v.end());
  }
  return all;
}

void resources(const std::vector<RunRecord>& runs, ReportTables& t) {
  t.resources_markdown = "| Configuration | runs ok | CPU mean % | CPU p90 % | CPU peak % | RSS mean MB | RSS peak MB "
                         "| GPU util mean % | GPU mem peak MB | real-time factor |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  t.resources_csv = "configuration,runs_ok,cpu_mean_percent,cpu_p90_percent,cpu_peak_percent,rss_mean_mb,rss_peak_mb,"
                    "gpu_util_mean_percent,gpu_mem_peak_mb,realtime_factor_mean\n";
  nlohmann::json j = nlohmann::json::object();
  for (const auto& c : t.configurations) {
    const auto cpu = pooled(runs, c, "cpu_percent");
    const auto rss = pooled(runs, c, "rss_mb");
    const auto gpu = pooled(runs, c, "gpu_util_percent");
    const auto gmem = pooled(runs, c, "gpu_mem_mb");
    std::vector<double> rtf;
    std::size_t ok = 0;
    for (const auto& r : runs) {
      if (r.configuration != c || r.status != "ok") continue;
      ++ok;
      if (!std::isnan(r.realtime_factor)) rtf.push_back(r.realtime_factor);
    }
    const double v[] = {mean_of(cpu), quantile(cpu, 0.9), quantile(cpu, 1.0), mean_of(rss), quantile(rss, 1.0),
                        mean_of(gpu), quantile(gmem, 1.0), mean_of(rtf)};
    t.resources_markdown += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n", c, ok, num(v[0], 1),
                                        num(v[1], 1), num(v[2], 1), num(v[3], 1), num(v[4], 1),
                                        gpu.empty() ? "n/a" : num(v[5], 1), gmem.empty() ? "n/a" : num(v[6], 1),
                                        num(v[7], 2));
    t.resources_csv += fmt::format("{},{},{},{},{},{},{},{},{},{}\n", c, ok, num(v[0], 2), num(v[1], 2), num(v[2], 2),
                                   num(v[3], 2), num(v[4], 2), num(v[5], 2), num(v[6], 2), num(v[7], 3));
    j[c] = {{"runs_ok", ok},           {"cpu_mean_percent", jnum(v[0])}, {"cpu_p90_percent", jnum(v[1])},
            {"cpu_peak_percent", jnum(v[2])}, {"rss_mean_mb", jnum(v[3])}, {"rss_peak_mb", jnum(v[4])},
            {"gpu_util_mean_percent", jnum(v[5])}, {"gpu_mem_peak_mb", jnum(v[6])},
            {"realtime_factor_mean", jnum(v[7])}};
  }
  t.resources_markdown += "\nCPU 100 % = one core; samples at ≈10 Hz pooled over the configuration's runs.\n";
  t.json["resources"] = j;
}

}  // namespace

const std::vector<std::string>& stage_columns() {
  static const std::vector<std::string> names = {
      "retrieveFromVisualSparseMap", "computeJacobianAndUpdateEKF", "generateVisualMapPoints",
      "updateVisualMapPoints",       "updateReferencePatch",        "feature_extraction_ms",
      "feature_wait_ms",             "matching_ms",                 "geometric_validation_ms",
      "vio_total_ms",
      "lio_propagate_ms",            "lio_undistort_ms",            "lio_downsample_ms",
      "lio_update_ms",               "lio_map_update_ms",           "lio_total_ms",
      "step_total_ms"};
  return names;
}

std::string format_metres(double v) {
  if (!std::isfinite(v)) return "n/a";
  const double a = std::abs(v);
  const int decimals = a > 0.0 ? std::clamp(2 - static_cast<int>(std::floor(std::log10(a))), 3, 9) : 3;
  return fmt::format("{:.{}f}", v, decimals);
}

ReportTables make_tables(const std::vector<RunRecord>& runs) {
  ReportTables t;
  for (const auto& r : runs) add_unique(t.sequences, r.sequence);
  for (const auto& name : all_configurations()) {
    for (const auto& r : runs) {
      if (r.configuration == name) add_unique(t.configurations, name);
    }
  }
  for (const auto& r : runs) add_unique(t.configurations, r.configuration);
  t.json = {{"sequences", t.sequences}, {"configurations", t.configurations}};
  accuracy(runs, t);
  seeds(runs, t);
  exposure(runs, t);
  drift(runs, t);
  stages(runs, t);
  resources(runs, t);
  return t;
}

}  // namespace hylivo::bench
