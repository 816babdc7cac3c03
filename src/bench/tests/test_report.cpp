// Report from synthetic run folders (no estimator needed), rendered in
// headless Chromium to check that every plot drew.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <thread>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <hylivo/bench/report.hpp>
#include <hylivo/common/frame_stats_csv.hpp>
#include <hylivo/io/point_cloud_file.hpp>
#include <hylivo/io/trajectory_io.hpp>

namespace hylivo::bench {
namespace {
namespace fs = std::filesystem;

/// A run folder whose estimate deviates from the ground truth by amp·sin(7t) in x.
void make_run(const fs::path& dir, const std::string& seq, const std::string& cfg, double amp,
              const nlohmann::json& bench_extra = nlohmann::json::object()) {
  fs::create_directories(dir);
  {
    io::TumWriter gt(dir / "groundtruth.tum");
    io::TumWriter est(dir / "trajectory.tum");
    for (int i = 0; i < 300; ++i) {
      const double t = 0.05 * i;
      StampedPose p;
      p.stamp = from_seconds(50.0 + t);
      p.p_world_body = {8 * std::cos(0.3 * t), 8 * std::sin(0.3 * t), 0.1 * t};
      p.q_world_body = Eigen::AngleAxisd(0.3 * t, Eigen::Vector3d::UnitZ());
      gt.write(p);
      p.p_world_body.x() += amp * std::sin(7 * t);
      est.write(p);
    }
  }
  std::string frames = frame_stats_csv_header();
  for (int i = 0; i < 60; ++i) {
    FrameStats row;
    row.stamp = from_seconds(50.0 + 0.25 * i);
    row.kind = i % 2 == 0 ? StepKind::kLidar : StepKind::kCamera;
    row.set(Column::kLioTotalMs, 4.0);
    if (row.kind == StepKind::kCamera) {
      row.set(Column::kRetrieveMs, 1.0 + amp);
      row.set(Column::kJacobianUpdateMs, 3.0);
      row.set(Column::kSparseMapSize, 100 + i);
      row.set(Column::kExposureInv, std::exp(0.2 * std::sin(0.4 * i)));
      if (cfg != "sd") {
        row.set(Column::kFeatureNum, 900);
        row.set(Column::kInitialMatches, 400);
        row.set(Column::kInlierMatches, 300 + i);
        row.set(Column::kFeatureExtractionMs, 12.0);
      }
    }
    append_frame_stats_csv(frames, row);
  }
  std::ofstream(dir / "frames.csv") << frames;
  nlohmann::json bench = {{"sequence", seq}, {"configuration", cfg}, {"status", "ok"}};
  if (seq == "steady") {  // a simulated sequence's exposure.csv: sd's τ follows 1/b, xfeat_mnn's the inverse
    const fs::path sequence = dir / "sequence";
    fs::create_directories(sequence);
    fs::copy_file(dir / "groundtruth.tum", sequence / "groundtruth.tum");
    bench["groundtruth"] = (sequence / "groundtruth.tum").string();
    std::ofstream ex(sequence / "exposure.csv");
    ex << "stamp_ns,exposure_s,gain,mean_signal,saturated,subexposures,light\n";
    for (int i = 1; i < 60; i += 2) {
      const double tau = std::exp(0.2 * std::sin(0.4 * i));
      ex << fmt::format("{},{:.9f},1,0.4,0,1,1\n", from_seconds(50.0 + 0.25 * i),
                        cfg == "sd" ? 0.01 / tau : 0.01 * tau);
    }
  }
  std::ofstream res(dir / "resources.csv");
  res << "t_s,cpu_percent,rss_mb,gpu_util_percent,gpu_mem_mb\n";
  for (int i = 0; i < 30; ++i) res << 0.1 * i << ',' << 80 + i << ',' << 200 + i << ",,\n";
  res.close();
  std::ofstream(dir / "summary.json") << nlohmann::json{{"status", "ok"}, {"frontend", cfg}, {"config_name", seq},
                                                        {"realtime_factor", 1.5}, {"wall_time_s", 10.0}}.dump();
  bench.update(bench_extra);
  std::ofstream(dir / "bench.json") << bench.dump();
}

class Report : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("hylivo_report_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    make_run(dir_ / "runs/steady/sd", "steady", "sd", 0.10);
    make_run(dir_ / "runs/steady/xfeat_mnn", "steady", "xfeat_mnn", 0.02);
    make_run(dir_ / "runs/cave/sd", "cave", "sd", 0.05);
    make_run(dir_ / "runs/cave/xfeat_mnn", "cave", "xfeat_mnn", 0.30);
    for (const double sev : {1.0, 2.0}) {
      for (const char* cfg : {"sd", "xfeat_mnn"}) {
        const std::string seq = fmt::format("dark_{:g}", sev);
        make_run(dir_ / "runs" / seq / cfg, seq, cfg, 0.05 * sev,
                 {{"sweep", "dark"}, {"severity_key", "camera.low_light"}, {"severity", sev}});
      }
    }
    int k = 0;
    for (const int seed : {1, 2, 3}) {
      for (const char* cfg : {"sd", "xfeat_mnn"}) {
        const std::string seq = fmt::format("tunnel_s{}", seed);
        make_run(dir_ / "seeded" / seq / cfg, seq, cfg, 0.02 * (++k), {{"group", "tunnel"}, {"seed", seed}});
      }
    }
    fs::create_directories(dir_ / "runs/steady/sp_lg");
    std::ofstream(dir_ / "runs/steady/sp_lg/summary.json")
        << R"({"status": "error", "exit_code": 9, "error": "model file 'lightglue.safetensors' not found"})";
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(Report, TablesFromRunFolders) {
  const auto runs = collect_runs({dir_ / "runs"});
  ASSERT_EQ(runs.size(), 9U);
  const ReportTables t = make_tables(runs);
  EXPECT_EQ(t.configurations, (std::vector<std::string>{"sd", "sp_lg", "xfeat_mnn"}));
  EXPECT_EQ(t.sequences.front(), "cave");
  // amp·sin(7t) in x only: after SE(3) alignment the RMSE is close to amp/√2.
  const RunRecord& steady_sd = *std::find_if(runs.begin(), runs.end(),
                                             [](const RunRecord& r) { return r.sequence == "steady" && r.configuration == "sd"; });
  EXPECT_NEAR(steady_sd.ape->stats.rmse, 0.1 / std::sqrt(2.0), 0.01);
  const std::regex steady_row(R"(\| steady \| [0-9.]+ / [0-9.]+ \| skipped \| \*\*[0-9.]+\*\* / \*\*[0-9.]+\*\* \|)");
  EXPECT_TRUE(std::regex_search(t.accuracy_markdown, steady_row)) << t.accuracy_markdown;
  EXPECT_NE(t.stages_markdown.find("| retrieveFromVisualSparseMap | 1.075 |  | 1.117 |"), std::string::npos)
      << t.stages_markdown;
  EXPECT_NE(t.stages_csv.find("xfeat_mnn,feature_extraction_ms,12.0000"), std::string::npos);
  EXPECT_EQ(t.stages_csv.find("sd,feature_extraction_ms"), std::string::npos);
  EXPECT_DOUBLE_EQ(t.json["resources"]["sd"]["cpu_mean_percent"].get<double>(), 94.5);
  EXPECT_DOUBLE_EQ(t.json["resources"]["sd"]["realtime_factor_mean"].get<double>(), 1.5);
  EXPECT_TRUE(t.json["resources"]["sd"]["gpu_mem_peak_mb"].is_null());
  // exposure.csv only beside steady's ground truth: one row, sd follows, xfeat_mnn runs against it.
  EXPECT_NE(t.exposure_markdown.find("| steady | 1.00 / 1.00 |  | -1.00 / -1.00 |"), std::string::npos)
      << t.exposure_markdown;
  EXPECT_EQ(t.exposure_markdown.find("| cave |"), std::string::npos);
  EXPECT_NE(t.exposure_csv.find("steady,sd,30,1.0000,1.0000"), std::string::npos) << t.exposure_csv;
  // Where the error grows: each run's worst 5 s window, and every window per sequence.
  EXPECT_TRUE(std::regex_search(t.drift_summary_markdown, std::regex(R"(\| steady \| sd \| [0-9]+–[0-9]+ \| [0-9.]+ \|)")))
      << t.drift_summary_markdown;
  EXPECT_NE(t.drift_markdown.find("### cave"), std::string::npos);
  EXPECT_NE(t.drift_csv.find("\nsteady,xfeat_mnn,0.000,5.000,"), std::string::npos) << t.drift_csv;
  EXPECT_EQ(t.drift_csv.find("sp_lg"), std::string::npos);  // failed: no APE, no windows
  const auto data = plot_data(runs, t);
  ASSERT_TRUE(data["sweeps"].contains("dark"));
  EXPECT_EQ(data["sweeps"]["dark"]["configurations"]["sd"]["severity"].size(), 2U);
}

// Millimetre-level runs (steady: 2.7 against 2.9 mm) must not all read 0.003.
TEST(ReportFormat, MetresKeepThreeSignificantDigits) {
  EXPECT_EQ(format_metres(0.0027094), "0.00271");
  EXPECT_EQ(format_metres(0.0029137), "0.00291");
  EXPECT_EQ(format_metres(0.0601), "0.0601");
  EXPECT_EQ(format_metres(0.2212), "0.221");
  EXPECT_EQ(format_metres(3.4849), "3.485");
  EXPECT_EQ(format_metres(12.1284), "12.128");
  EXPECT_EQ(format_metres(0.0), "0.000");
  EXPECT_EQ(format_metres(std::nan("")), "n/a");
}

// Multi-seed groups: median and range per configuration over the seeds; no table without groups.
TEST_F(Report, SeedsTableSummarisesEachGroup) {
  EXPECT_TRUE(make_tables(collect_runs({dir_ / "runs"})).seeds_markdown.empty());
  const auto runs = collect_runs({dir_ / "seeded"});
  ASSERT_EQ(runs.size(), 6U);
  const ReportTables t = make_tables(runs);
  // sd: amplitudes 0.02, 0.06, 0.10 → RMSE ≈ amp/√2; the median is seed 2's.
  const double sd_median = t.json["seeds"][0]["ape_rmse_median_m"].get<double>();
  EXPECT_EQ(t.json["seeds"][0]["configuration"], "sd");
  EXPECT_NEAR(sd_median, 0.06 / std::sqrt(2.0), 0.006);
  EXPECT_LT(t.json["seeds"][0]["ape_rmse_min_m"].get<double>(), sd_median);
  EXPECT_GT(t.json["seeds"][0]["ape_rmse_max_m"].get<double>(), sd_median);
  EXPECT_EQ(t.json["seeds"][1]["seeds_ok"], 3);
  const std::regex row(R"(\| tunnel \| [0-9.]+ \[[0-9.]+–[0-9.]+\] \(3/3\) \| [0-9.]+ \[[0-9.]+–[0-9.]+\] \(3/3\) \|)");
  EXPECT_TRUE(std::regex_search(t.seeds_markdown, row)) << t.seeds_markdown;
  EXPECT_NE(t.seeds_csv.find("tunnel,xfeat_mnn,3,3,"), std::string::npos) << t.seeds_csv;
  EXPECT_EQ(t.sequences.size(), 3U);  // the seeds stay separate rows of the accuracy table
}

std::string run_chromium(const fs::path& html, const fs::path& profile) {
  const std::string cmd = "chromium --headless --no-sandbox --disable-gpu --disable-background-networking "
                          "--disable-component-update --disable-sync --no-first-run --disable-extensions "
                          "--user-data-dir=" + profile.string() +
                          " --virtual-time-budget=5000 --dump-dom 'file://" + html.string() + "' 2>/dev/null";
  std::string out;
  if (std::FILE* p = ::popen(cmd.c_str(), "r")) {
    char buf[65536];
    for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
    ::pclose(p);
  }
  return out;
}

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + 1)) ++n;
  return n;
}

TEST_F(Report, HtmlRendersEveryPlotInHeadlessChromium) {
  const auto runs = collect_runs({dir_ / "runs"});
  write_report(runs, dir_ / "report");
  for (const char* f : {"index.html", "plotly.js", "data.js", "accuracy.md", "accuracy.csv", "report.json",
                        "stages.csv", "resources.csv", "drift.md", "drift.csv", "report.md"}) {
    EXPECT_TRUE(fs::exists(dir_ / "report" / f)) << f;
  }
  ASSERT_EQ(std::system("command -v chromium >/dev/null 2>&1"), 0)
      << "chromium is needed for this test (Debian package 'chromium', listed in deps/debian-packages.txt)";
  const std::string dom = run_chromium(dir_ / "report/index.html", dir_ / "chromium-profile");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(dom, m, std::regex(R"re(id="hy-status" data-total="(\d+)" data-rendered="(\d+)")re")))
      << dom.substr(0, 2000);
  const int total = std::stoi(m[1]);
  // accuracy bars, stages, CPU + RSS boxes, RTF, one sweep, and per sequence (5) trajectory, position and
  // yaw error, SparseMapSize, CPU, RSS; FeatureNum and matches where a hybrid front-end ran.
  EXPECT_GE(total, 6 + 5 * 6);
  EXPECT_EQ(std::stoi(m[2]), total);
  EXPECT_EQ(count(dom, "data-rendered=\"yes\""), static_cast<std::size_t>(total));
  EXPECT_EQ(count(dom, "class=\"hy-plot"), static_cast<std::size_t>(total));
  EXPECT_GE(count(dom, "class=\"main-svg\""), static_cast<std::size_t>(total));
  EXPECT_EQ(dom.find("data-error=\""), std::string::npos);
}

/// A map as large as a 60 s steady run's (300 000 coloured points): a wall
/// around make_run's circular path and a floor.
io::PointCloud large_map() {
  io::PointCloud c;
  for (int i = 0; i < 300000; ++i) {
    const double a = 0.0001 * i;  // metres along the wall / rows of the floor
    if (i % 2 == 0) {
      c.xyz.emplace_back(10 * std::cos(a * 0.2), 10 * std::sin(a * 0.2), std::fmod(a * 37.0, 4.0));
      c.rgb.push_back({200, static_cast<std::uint8_t>(i % 256), 40});
    } else {
      c.xyz.emplace_back(std::fmod(a * 53.0, 20.0) - 10, std::fmod(a * 0.7, 20.0) - 10, -0.5);
      c.rgb.push_back({60, 60, static_cast<std::uint8_t>(i % 256)});
    }
  }
  return c;
}

std::string run_chromium_webgl(const fs::path& html, const fs::path& profile) {
  // WebGL on the CPU (SwiftShader), as on a machine without a GPU.
  const std::string cmd = "chromium --headless --no-sandbox --use-angle=swiftshader --enable-unsafe-swiftshader "
                          "--disable-background-networking --disable-component-update --disable-sync --no-first-run "
                          "--disable-extensions --user-data-dir=" + profile.string() +
                          " --virtual-time-budget=20000 --dump-dom 'file://" + html.string() + "' 2>/dev/null";
  std::string out;
  if (std::FILE* p = ::popen(cmd.c_str(), "r")) {
    char buf[65536];
    for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
    ::pclose(p);
  }
  return out;
}

TEST(ReportMap, ThreeDViewDrawsTheMapInHeadlessChromium) {
  const fs::path dir = fs::temp_directory_path() / ("hylivo_report_map_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  make_run(dir / "runs/steady/sd", "steady", "sd", 0.02);
  make_run(dir / "runs/steady/lio", "steady", "lio", 0.05);
  io::write_point_cloud(dir / "runs/steady/sd/map.ply", large_map(), io::PointCloudFormat::kPly);
  io::PointCloud grey = large_map();
  grey.rgb.clear();
  grey.intensity.assign(grey.size(), 3.F);
  io::write_point_cloud(dir / "runs/steady/lio/map.pcd", grey, io::PointCloudFormat::kPcd);
  const auto runs = collect_runs({dir / "runs"});
  const ReportTables tables = make_tables(runs);
  const nlohmann::json data = plot_data(runs, tables);
  for (const auto& r : data["runs"]) {
    ASSERT_TRUE(r.contains("map")) << r["configuration"];
    EXPECT_EQ(r["map"]["points"], 300000);
    EXPECT_EQ(r["map"]["shown"], 20000);
    EXPECT_EQ(r["map"]["x"].size(), 20000U);
    EXPECT_EQ(r["map"]["colour"], r["configuration"] == "sd" ? "rgb" : "intensity");
    EXPECT_TRUE(r["map"].contains("gt"));
  }
  write_report(runs, dir / "report");
  ASSERT_EQ(std::system("command -v chromium >/dev/null 2>&1"), 0)
      << "chromium is needed for this test (Debian package 'chromium', listed in deps/debian-packages.txt)";
  const std::string dom = run_chromium_webgl(dir / "report/index.html", dir / "chromium-profile");
  EXPECT_EQ(dom.find("data-error=\""), std::string::npos) << dom.substr(0, 2000);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(dom, m, std::regex(R"re(data-maps="(\d+)")re"))) << dom.substr(0, 2000);
  EXPECT_EQ(m[1], "1");  // one 3-D view for the sequence, both runs in it
  const auto attribute = [&](const std::string& name) {
    std::smatch a;
    if (!std::regex_search(dom, a, std::regex(name + R"re(="([0-9.a-z]+)")re"))) return std::string("missing");
    return a[1].str();
  };
  const std::string expected = attribute("data-map-expected"), drawn = attribute("data-map-drawn");
  ASSERT_NE(attribute("data-map-render-ms"), "missing") << dom.substr(0, 4000);
  ASSERT_NE(attribute("data-map-ink"), "missing") << dom.substr(0, 4000);
  const int render_ms = std::stoi(attribute("data-map-render-ms"));
  const double ink = std::stod(attribute("data-map-ink"));
  std::printf("3-D view: %s of %s points drawn, rendered in %d ms, %.1f %% of the picture drawn\n", drawn.c_str(),
              expected.c_str(), render_ms, 100.0 * ink);
  EXPECT_EQ(expected, "20000");
  EXPECT_EQ(drawn, "20000");  // the first run's map, all its subsampled points
  // Target: 5 s on an idle machine; on a loaded one (CI beside other jobs) the
  // limit grows with the load per core.
  double load = 0.0;
  if (std::FILE* f = std::fopen("/proc/loadavg", "r")) {
    if (std::fscanf(f, "%lf", &load) != 1) load = 0.0;
    std::fclose(f);
  }
  const double per_core = load / std::max(1U, std::thread::hardware_concurrency());
  EXPECT_LT(render_ms, 5000.0 * std::max(1.0, per_core)) << "load per core " << per_core;
  EXPECT_GT(ink, 0.03);  // not blank
  fs::remove_all(dir);
}

}  // namespace
}  // namespace hylivo::bench
