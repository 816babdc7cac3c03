#include <hylivo/bench/csv_table.hpp>

#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>

#include <hylivo/common/error.hpp>

namespace hylivo::bench {
namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    cells.push_back(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (!cells.empty() && !cells.back().empty() && cells.back().back() == '\r') cells.back().pop_back();
  return cells;
}

}  // namespace

CsvTable CsvTable::read(const std::filesystem::path& path) {
  CsvTable t;
  std::ifstream in(path);
  if (!in) return t;
  std::string line;
  if (!std::getline(in, line)) return t;
  t.names_ = split(line);
  std::size_t number = 1;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty()) continue;
    auto cells = split(line);
    if (cells.size() != t.names_.size()) {
      // The last line of a run that was killed may be cut short: ignore it.
      if (in.peek() == std::char_traits<char>::eof()) break;
      fail(ErrorCode::kBadData, "{}: line {} has {} cells, the header has {}", path.string(), number, cells.size(),
           t.names_.size());
    }
    t.rows_.push_back(std::move(cells));
  }
  return t;
}

int CsvTable::index(const std::string& column) const {
  for (std::size_t i = 0; i < names_.size(); ++i) {
    if (names_[i] == column) return static_cast<int>(i);
  }
  return -1;
}

bool CsvTable::has(const std::string& column) const { return index(column) >= 0; }

std::vector<double> CsvTable::numeric(const std::string& column) const {
  const int i = index(column);
  std::vector<double> out(rows_.size(), std::numeric_limits<double>::quiet_NaN());
  if (i < 0) return out;
  for (std::size_t r = 0; r < rows_.size(); ++r) {
    const std::string& cell = rows_[r][static_cast<std::size_t>(i)];
    double v = 0.0;
    const auto res = std::from_chars(cell.data(), cell.data() + cell.size(), v);
    if (res.ec == std::errc() && res.ptr == cell.data() + cell.size() && std::isfinite(v)) out[r] = v;
  }
  return out;
}

std::vector<std::string> CsvTable::text(const std::string& column) const {
  const int i = index(column);
  std::vector<std::string> out(rows_.size());
  if (i < 0) return out;
  for (std::size_t r = 0; r < rows_.size(); ++r) out[r] = rows_[r][static_cast<std::size_t>(i)];
  return out;
}

}  // namespace hylivo::bench
