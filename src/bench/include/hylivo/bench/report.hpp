#pragma once
// The benchmark report, made from run folders only:
//   accuracy.{md,csv}   APE translation RMSE and max per sequence × configuration (best in bold)
//   stages.{md,csv}     mean time per stage (the paper's stage names) per configuration
//   resources.{md,csv}  CPU / memory / GPU means and peaks, real-time factor, per configuration
//   seeds.{md,csv}      multi-seed sequences: APE RMSE median and range over the seeds (plans with `seeds`)
//   exposure.{md,csv}   simulated sequences: how the inverse exposure follows exposure · gain · light
//   drift.{md,csv}      where each run fails: error accumulated per 5 s window, with what frames.csv says there
//   report.md           all tables;  report.json  everything, machine-readable
//   index.html          interactive plots (Plotly, copied next to it: works offline)
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <hylivo/bench/run_record.hpp>

namespace hylivo::bench {

/// frames.csv columns timed per configuration, in report order.
const std::vector<std::string>& stage_columns();

struct ReportTables {
  std::vector<std::string> sequences;       ///< accuracy rows (sweep sequences included)
  std::vector<std::string> configurations;  ///< accuracy columns
  std::string accuracy_markdown, accuracy_csv;
  std::string stages_markdown, stages_csv;
  std::string resources_markdown, resources_csv;
  std::string seeds_markdown, seeds_csv;  ///< empty without multi-seed sequences
  std::string exposure_markdown, exposure_csv;  ///< empty without simulated exposure.csv
  std::string drift_markdown, drift_csv;        ///< error accumulated per 5 s window; empty without APE
  std::string drift_summary_markdown;           ///< each run's worst window (report.md)
  nlohmann::json json;
};

ReportTables make_tables(const std::vector<RunRecord>& runs);

/// A length in metres for the tables: three significant digits, at least three decimals
/// (0.00271, 0.0601, 0.221, 3.485), so millimetre-level runs stay apart.
std::string format_metres(double v);

/// The data the HTML page plots (downsampled series per run, sweeps, tables).
nlohmann::json plot_data(const std::vector<RunRecord>& runs, const ReportTables& tables);

/// The Plotly bundle to copy into a report: $HYLIVO_PLOTLY_JS, else Debian's
/// python3-plotly (/usr/share/python3-plotly/plotly.js), else
/// node_modules/plotly.js-dist-min. Throws hylivo::Error(kFileNotFound) saying how to install it.
std::filesystem::path find_plotly_js();

struct ReportOptions {
  std::string title = "hylivo benchmark report";
  bool html = true;
};

/// Writes every file above into out_dir (created); returns the tables.
/// Throws hylivo::Error(kIo) when out_dir cannot be written.
ReportTables write_report(const std::vector<RunRecord>& runs, const std::filesystem::path& out_dir,
                          const ReportOptions& options = {});

}  // namespace hylivo::bench
