#pragma once
// A small reader for the CSV files of a run folder (frames.csv, resources.csv):
// one header line, comma-separated cells, no quoting; empty cell = not measured.
#include <filesystem>
#include <string>
#include <vector>

namespace hylivo::bench {

class CsvTable {
 public:
  CsvTable() = default;
  /// Throws hylivo::Error(kBadData) for a row with a different number of cells
  /// (naming file and line); a missing file gives an empty table.
  static CsvTable read(const std::filesystem::path& path);

  [[nodiscard]] bool has(const std::string& column) const;
  [[nodiscard]] std::size_t rows() const { return rows_.size(); }
  [[nodiscard]] const std::vector<std::string>& names() const { return names_; }
  /// Cells as numbers (NaN where empty or not a number); all NaN for an unknown column.
  [[nodiscard]] std::vector<double> numeric(const std::string& column) const;
  [[nodiscard]] std::vector<std::string> text(const std::string& column) const;

 private:
  [[nodiscard]] int index(const std::string& column) const;
  std::vector<std::string> names_;
  std::vector<std::vector<std::string>> rows_;
};

}  // namespace hylivo::bench
