#include <hylivo/io/point_cloud_file.hpp>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include <hylivo/common/error.hpp>

namespace hylivo::io {

namespace {

/// One scalar property of a binary record: name, byte offset, type.
struct Field {
  std::string name;
  std::size_t offset = 0;
  char kind = 'F';  ///< F float, U unsigned, I signed
  std::size_t size = 4;
};

double read_scalar(const char* p, const Field& f) {
  switch (f.kind) {
    case 'F': {
      if (f.size == 8) {
        double v;
        std::memcpy(&v, p, 8);
        return v;
      }
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case 'U': {
      std::uint64_t v = 0;
      std::memcpy(&v, p, f.size);  // little-endian host (x86-64, arm64)
      return static_cast<double>(v);
    }
    default: {
      std::int64_t v = 0;
      std::memcpy(&v, p, f.size);
      const int shift = static_cast<int>(64 - 8 * f.size);
      return static_cast<double>((v << shift) >> shift);  // sign-extend
    }
  }
}

void check_sizes(const PointCloud& c) {
  const auto ok = [&](std::size_t n) { return n == 0 || n == c.size(); };
  if (!ok(c.rgb.size()) || !ok(c.intensity.size()) || !ok(c.weight.size()) || !ok(c.views.size())) {
    fail(ErrorCode::kInternal, "point cloud attributes of the wrong size ({} points)", c.size());
  }
}

std::string ply_header(const PointCloud& c) {
  std::string h = fmt::format(
      "ply\nformat binary_little_endian 1.0\ncomment hylivo map (world frame, metres)\nelement vertex {}\n"
      "property float x\nproperty float y\nproperty float z\n",
      c.size());
  if (c.has_colour()) h += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  if (!c.intensity.empty()) h += "property float intensity\n";
  if (!c.weight.empty()) h += "property uint weight\n";
  if (!c.views.empty()) h += "property ushort views\n";
  return h + "end_header\n";
}

std::string pcd_header(const PointCloud& c) {
  std::string fields = "x y z", sizes = "4 4 4", types = "F F F", counts = "1 1 1";
  const auto add = [&](const char* name, const char* size, const char* type) {
    fields += std::string(" ") + name;
    sizes += std::string(" ") + size;
    types += std::string(" ") + type;
    counts += " 1";
  };
  if (c.has_colour()) add("rgb", "4", "U");
  if (!c.intensity.empty()) add("intensity", "4", "F");
  if (!c.weight.empty()) add("weight", "4", "U");
  if (!c.views.empty()) add("views", "2", "U");
  return fmt::format(
      "# .PCD v0.7 - Point Cloud Data file format (hylivo map, world frame, metres)\nVERSION 0.7\nFIELDS {}\n"
      "SIZE {}\nTYPE {}\nCOUNT {}\nWIDTH {}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {}\nDATA binary\n",
      fields, sizes, types, counts, c.size(), c.size());
}

/// One record per point in the header's field order (PLY and PCD share it;
/// PCD packs the colour as one uint32 0x00RRGGBB).
void append_record(std::string& out, const PointCloud& c, std::size_t i, PointCloudFormat format) {
  const auto put = [&](const void* p, std::size_t n) { out.append(static_cast<const char*>(p), n); };
  put(c.xyz[i].data(), 12);
  if (c.has_colour()) {
    const auto& rgb = c.rgb[i];
    if (format == PointCloudFormat::kPly) {
      put(rgb.data(), 3);
    } else {
      const std::uint32_t packed = (std::uint32_t{rgb[0]} << 16) | (std::uint32_t{rgb[1]} << 8) | rgb[2];
      put(&packed, 4);
    }
  }
  if (!c.intensity.empty()) put(&c.intensity[i], 4);
  if (!c.weight.empty()) put(&c.weight[i], 4);
  if (!c.views.empty()) put(&c.views[i], 2);
}

struct Header {
  PointCloudFormat format = PointCloudFormat::kPly;
  std::size_t points = 0;
  std::size_t record = 0;  ///< bytes per point
  std::vector<Field> fields;
  [[nodiscard]] const Field* find(const std::string& name) const {
    for (const Field& f : fields) {
      if (f.name == name) return &f;
    }
    return nullptr;
  }
};

Field ply_field(const std::string& type, const std::string& name, std::size_t offset, const std::string& path) {
  static const std::vector<std::pair<std::vector<std::string>, std::pair<char, std::size_t>>> kTypes = {
      {{"float", "float32"}, {'F', 4}}, {{"double", "float64"}, {'F', 8}}, {{"uchar", "uint8"}, {'U', 1}},
      {{"char", "int8"}, {'I', 1}},     {{"ushort", "uint16"}, {'U', 2}}, {{"short", "int16"}, {'I', 2}},
      {{"uint", "uint32"}, {'U', 4}},   {{"int", "int32"}, {'I', 4}}};
  for (const auto& [names, kind] : kTypes) {
    if (std::find(names.begin(), names.end(), type) != names.end()) return {name, offset, kind.first, kind.second};
  }
  fail(ErrorCode::kBadData, "'{}': unknown PLY property type '{}' of '{}'", path, type, name);
}

Header parse_ply_header(std::istream& in, const std::string& path) {
  Header h;
  h.format = PointCloudFormat::kPly;
  bool in_vertex = false, seen_vertex = false;
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    std::string key;
    words >> key;
    if (key == "end_header") {
      if (!seen_vertex) fail(ErrorCode::kBadData, "'{}': PLY file without a vertex element", path);
      return h;
    }
    if (key == "format") {
      std::string fmt_name;
      words >> fmt_name;
      if (fmt_name != "binary_little_endian") {
        fail(ErrorCode::kBadData, "'{}': PLY format '{}' is not read; convert it to binary_little_endian", path,
             fmt_name);
      }
    } else if (key == "element") {
      std::string name;
      std::size_t n = 0;
      words >> name >> n;
      if (seen_vertex) break;  // elements after the vertices are not needed
      in_vertex = name == "vertex";
      if (!in_vertex) fail(ErrorCode::kBadData, "'{}': PLY element '{}' before the vertices is not read", path, name);
      seen_vertex = true;
      h.points = n;
    } else if (key == "property" && in_vertex) {
      std::string type, name;
      words >> type >> name;
      if (type == "list") fail(ErrorCode::kBadData, "'{}': PLY list property in the vertex element", path);
      h.fields.push_back(ply_field(type, name, h.record, path));
      h.record += h.fields.back().size;
    }
  }
  fail(ErrorCode::kBadData, "'{}': PLY header without end_header (truncated file?)", path);
}

Header parse_pcd_header(std::istream& in, const std::string& path) {
  Header h;
  h.format = PointCloudFormat::kPcd;
  std::vector<std::string> names;
  std::vector<std::size_t> sizes, counts;
  std::vector<char> types;
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::istringstream words(line);
    std::string key;
    words >> key;
    if (key == "FIELDS") {
      for (std::string w; words >> w;) names.push_back(w);
    } else if (key == "SIZE") {
      for (std::size_t v; words >> v;) sizes.push_back(v);
    } else if (key == "TYPE") {
      for (char v; words >> v;) types.push_back(v);
    } else if (key == "COUNT") {
      for (std::size_t v; words >> v;) counts.push_back(v);
    } else if (key == "POINTS") {
      words >> h.points;
    } else if (key == "DATA") {
      std::string mode;
      words >> mode;
      if (mode != "binary") {
        fail(ErrorCode::kBadData, "'{}': PCD data '{}' is not read; save it as binary", path, mode);
      }
      if (counts.empty()) counts.assign(names.size(), 1);
      if (sizes.size() != names.size() || types.size() != names.size() || counts.size() != names.size()) {
        fail(ErrorCode::kBadData, "'{}': PCD FIELDS, SIZE, TYPE and COUNT differ in length", path);
      }
      for (std::size_t i = 0; i < names.size(); ++i) {
        h.fields.push_back({names[i], h.record, types[i], sizes[i]});
        h.record += sizes[i] * counts[i];
      }
      return h;
    }
  }
  fail(ErrorCode::kBadData, "'{}': PCD header without a DATA line (truncated file?)", path);
}

}  // namespace

void write_point_cloud(const std::filesystem::path& path, const PointCloud& cloud, PointCloudFormat format) {
  check_sizes(cloud);
  std::string data = format == PointCloudFormat::kPly ? ply_header(cloud) : pcd_header(cloud);
  data.reserve(data.size() + cloud.size() * 32);
  for (std::size_t i = 0; i < cloud.size(); ++i) append_record(data, cloud, i, format);
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out.write(data.data(), static_cast<std::streamsize>(data.size()));
    if (!out) fail(ErrorCode::kIo, "cannot write '{}'; check that the folder exists and is writable", tmp.string());
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) fail(ErrorCode::kIo, "cannot write '{}': {}", path.string(), ec.message());
}

PointCloud read_point_cloud(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(ErrorCode::kFileNotFound, "point cloud '{}' not found", path.string());
  std::string first;
  std::getline(in, first);
  const bool pcd = first.rfind("# .PCD", 0) == 0 || first.rfind("VERSION", 0) == 0;
  if (!pcd && first.rfind("ply", 0) != 0) {
    fail(ErrorCode::kBadData, "'{}' is neither a PLY nor a PCD file", path.string());
  }
  if (pcd) in.seekg(0);
  const Header h = pcd ? parse_pcd_header(in, path.string()) : parse_ply_header(in, path.string());
  const Field* x = h.find("x");
  const Field* y = h.find("y");
  const Field* z = h.find("z");
  if (x == nullptr || y == nullptr || z == nullptr) {
    fail(ErrorCode::kBadData, "'{}' has no x, y, z fields", path.string());
  }
  const auto start = static_cast<std::uintmax_t>(in.tellg());
  const std::uintmax_t available = std::filesystem::file_size(path) - std::min(start, std::filesystem::file_size(path));
  if (h.record == 0 || h.points > available / h.record) {
    fail(ErrorCode::kBadData, "'{}' is truncated: the header announces {} points of {} bytes, the file holds {} bytes",
         path.string(), h.points, h.record, available);
  }
  std::string body(h.points * h.record, '\0');
  in.read(body.data(), static_cast<std::streamsize>(body.size()));
  const Field* red = h.find("red");
  const Field* green = h.find("green");
  const Field* blue = h.find("blue");
  const Field* packed = h.find("rgb") != nullptr ? h.find("rgb") : h.find("rgba");
  const bool colour = (red != nullptr && green != nullptr && blue != nullptr) || packed != nullptr;
  const Field* intensity = h.find("intensity");
  const Field* weight = h.find("weight");
  const Field* views = h.find("views");
  PointCloud c;
  c.xyz.resize(h.points);
  if (colour) c.rgb.resize(h.points);
  if (intensity != nullptr) c.intensity.resize(h.points);
  if (weight != nullptr) c.weight.resize(h.points);
  if (views != nullptr) c.views.resize(h.points);
  for (std::size_t i = 0; i < h.points; ++i) {
    const char* r = body.data() + i * h.record;
    c.xyz[i] = {static_cast<float>(read_scalar(r + x->offset, *x)), static_cast<float>(read_scalar(r + y->offset, *y)),
                static_cast<float>(read_scalar(r + z->offset, *z))};
    if (colour && packed != nullptr) {
      std::uint32_t v;
      std::memcpy(&v, r + packed->offset, 4);
      c.rgb[i] = {static_cast<std::uint8_t>(v >> 16), static_cast<std::uint8_t>(v >> 8), static_cast<std::uint8_t>(v)};
    } else if (colour) {
      c.rgb[i] = {static_cast<std::uint8_t>(read_scalar(r + red->offset, *red)),
                  static_cast<std::uint8_t>(read_scalar(r + green->offset, *green)),
                  static_cast<std::uint8_t>(read_scalar(r + blue->offset, *blue))};
    }
    if (intensity != nullptr) c.intensity[i] = static_cast<float>(read_scalar(r + intensity->offset, *intensity));
    if (weight != nullptr) c.weight[i] = static_cast<std::uint32_t>(read_scalar(r + weight->offset, *weight));
    if (views != nullptr) c.views[i] = static_cast<std::uint16_t>(read_scalar(r + views->offset, *views));
  }
  return c;
}

PointCloudFormat point_cloud_format_of(const std::filesystem::path& path) {
  const std::string ext = path.extension().string();
  if (ext == ".ply" || ext == ".PLY") return PointCloudFormat::kPly;
  if (ext == ".pcd" || ext == ".PCD") return PointCloudFormat::kPcd;
  fail(ErrorCode::kUsage, "'{}': name the file .ply or .pcd, or pass --format ply|pcd", path.string());
}

}  // namespace hylivo::io
