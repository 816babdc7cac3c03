#pragma once
// Reading and writing config structs from/to YAML through one field list.
//
// A config struct declares its fields once, next to its definition:
//
//   struct LioConfig { double voxel_size = 0.5; MapConfig map; };
//   template <class V> void fields(V& v, LioConfig& c) {
//     v("voxel_size", c.voxel_size, "root voxel edge (m)");
//     v("map", c.map, "");                       // nested struct: has its own fields()
//   }
//
// Supported field types: bool, integers, float/double, std::string, enums with
// an `enum_names(E)` function found by ADL (see hylivo/common/calibration.hpp),
// std::vector of those, fixed-size Eigen matrices (a flat row-major list, or a
// list of rows), and nested structs with fields().
//
// read_yaml() starts from the struct's in-class defaults, overrides the keys
// present, and throws hylivo::Error(kConfig) for an unknown key (naming the
// closest valid key), a value of the wrong type, or an unknown enum name.
#include <concepts>
#include <set>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include <Eigen/Core>
#include <yaml-cpp/yaml.h>

#include <hylivo/common/error.hpp>

namespace hylivo::config {

/// Levenshtein-closest candidate (empty if none is reasonably close).
std::string closest_match(std::string_view key, const std::vector<std::string>& candidates);

namespace detail {

struct KeyCollector {
  std::vector<std::string> keys;
  template <class T>
  void operator()(const char* key, T& /*field*/, const char* /*doc*/ = "") {
    keys.emplace_back(key);
  }
};

template <class T>
concept HasEnumNames = std::is_enum_v<T> && requires(T e) { enum_names(e); };

template <class T>
concept HasFields = std::is_class_v<T> && requires(KeyCollector& v, T& t) { fields(v, t); };

template <class T>
struct IsVector : std::false_type {};
template <class T, class A>
struct IsVector<std::vector<T, A>> : std::true_type {};

template <class T>
concept EigenFixed = requires {
  T::RowsAtCompileTime;
  T::ColsAtCompileTime;
} && (T::RowsAtCompileTime > 0) && (T::ColsAtCompileTime > 0);

[[noreturn]] void type_error(const std::string& path, const YAML::Node& node, std::string_view expected);

template <class E>
std::string enum_choices() {
  std::string out;
  for (const auto& [value, name] : enum_names(E{})) {
    if (!out.empty()) out += ", ";
    out += name;
  }
  return out;
}

}  // namespace detail

template <class T>
void read_value(const YAML::Node& node, T& out, const std::string& path);

class Reader {
 public:
  Reader(const YAML::Node& node, std::string path) : node_(node), path_(std::move(path)) {}

  template <class T>
  void operator()(const char* key, T& field, const char* /*doc*/ = "") {
    seen_.insert(key);
    const YAML::Node child = node_[key];
    if (!child.IsDefined() || child.IsNull()) return;
    read_value(child, field, path_.empty() ? std::string(key) : path_ + "." + key);
  }

  /// Throws for keys in the YAML map that no field consumed.
  void finish() const;

 private:
  YAML::Node node_;
  std::string path_;
  std::set<std::string> seen_;
};

template <class T>
void read_value(const YAML::Node& node, T& out, const std::string& path) {
  using detail::type_error;
  if constexpr (detail::HasFields<T>) {
    if (!node.IsMap()) type_error(path, node, "a mapping");
    Reader reader(node, path);
    fields(reader, out);
    reader.finish();
  } else if constexpr (detail::HasEnumNames<T>) {
    if (!node.IsScalar()) type_error(path, node, "one of: " + detail::enum_choices<T>());
    const std::string s = node.Scalar();
    for (const auto& [value, name] : enum_names(T{})) {
      if (s == name) {
        out = value;
        return;
      }
    }
    std::vector<std::string> names;
    for (const auto& [value, name] : enum_names(T{})) names.emplace_back(name);
    const std::string best = closest_match(s, names);
    fail(ErrorCode::kConfig, "config: '{}' is not a valid value for '{}' (valid: {}){}", s, path,
         detail::enum_choices<T>(), best.empty() ? "" : "; did you mean '" + best + "'?");
  } else if constexpr (detail::IsVector<T>::value) {
    if (!node.IsSequence()) type_error(path, node, "a list");
    out.clear();
    for (std::size_t i = 0; i < node.size(); ++i) {
      typename T::value_type item{};
      read_value(node[i], item, path + "[" + std::to_string(i) + "]");
      out.push_back(std::move(item));
    }
  } else if constexpr (detail::EigenFixed<T>) {
    constexpr int R = T::RowsAtCompileTime;
    constexpr int C = T::ColsAtCompileTime;
    if (!node.IsSequence()) type_error(path, node, "a list of numbers");
    std::vector<double> flat;
    for (std::size_t i = 0; i < node.size(); ++i) {
      if (node[i].IsSequence()) {
        for (std::size_t j = 0; j < node[i].size(); ++j) {
          double d = 0;
          read_value(node[i][j], d, path);
          flat.push_back(d);
        }
      } else {
        double d = 0;
        read_value(node[i], d, path);
        flat.push_back(d);
      }
    }
    if (flat.size() != static_cast<std::size_t>(R * C)) {
      fail(ErrorCode::kConfig, "config: '{}' needs {}x{} = {} numbers (row-major), got {}", path, R, C,
           R * C, flat.size());
    }
    for (int r = 0; r < R; ++r)
      for (int c = 0; c < C; ++c) out(r, c) = static_cast<typename T::Scalar>(flat[r * C + c]);
  } else if constexpr (std::is_same_v<T, bool>) {
    if (!node.IsScalar()) type_error(path, node, "true or false");
    try {
      out = node.as<bool>();
    } catch (const YAML::Exception&) {
      type_error(path, node, "true or false");
    }
  } else if constexpr (std::is_arithmetic_v<T> || std::is_same_v<T, std::string>) {
    if (!node.IsScalar()) type_error(path, node, std::is_same_v<T, std::string> ? "a string" : "a number");
    try {
      out = node.as<T>();
    } catch (const YAML::Exception&) {
      type_error(path, node, std::is_integral_v<T> ? "an integer" : "a number");
    }
  } else {
    static_assert(sizeof(T) == 0, "unsupported config field type");
  }
}

/// Reads `T` from a YAML node (defaults for absent keys).
template <class T>
T read_yaml(const YAML::Node& node, const std::string& path = "") {
  T out{};
  if (node.IsDefined() && !node.IsNull()) read_value(node, out, path);
  return out;
}

template <class T>
void write_value(YAML::Emitter& out, const T& value);

class Writer {
 public:
  explicit Writer(YAML::Emitter& out) : out_(out) {}
  template <class T>
  void operator()(const char* key, T& field, const char* doc = "") {
    out_ << YAML::Key << key;
    if (doc != nullptr && doc[0] != '\0' && !detail::HasFields<T>) {
      out_ << YAML::Value;
      write_value(out_, field);
      out_ << YAML::Comment(doc);
    } else {
      out_ << YAML::Value;
      write_value(out_, field);
    }
  }

 private:
  YAML::Emitter& out_;
};

template <class T>
void write_value(YAML::Emitter& out, const T& value) {
  if constexpr (detail::HasFields<T>) {
    out << YAML::BeginMap;
    Writer writer(out);
    fields(writer, const_cast<T&>(value));  // fields() takes T&; the writer only reads
    out << YAML::EndMap;
  } else if constexpr (detail::HasEnumNames<T>) {
    for (const auto& [v, name] : enum_names(T{})) {
      if (v == value) {
        out << name;
        return;
      }
    }
    out << "?";
  } else if constexpr (detail::IsVector<T>::value) {
    out << YAML::Flow << YAML::BeginSeq;
    for (const auto& item : value) write_value(out, item);
    out << YAML::EndSeq;
  } else if constexpr (detail::EigenFixed<T>) {
    out << YAML::Flow << YAML::BeginSeq;
    for (int r = 0; r < T::RowsAtCompileTime; ++r)
      for (int c = 0; c < T::ColsAtCompileTime; ++c) out << static_cast<double>(value(r, c));
    out << YAML::EndSeq;
  } else {
    out << value;
  }
}

/// YAML text of a config struct (all fields, with their docs as comments).
template <class T>
std::string to_yaml(const T& value) {
  YAML::Emitter out;
  out.SetDoublePrecision(10);
  write_value(out, value);
  return std::string(out.c_str()) + "\n";
}

/// The configuration name of an enum value ("?" if it has none).
template <class E>
  requires detail::HasEnumNames<E>
std::string_view enum_name(E value) {
  for (const auto& [v, name] : enum_names(E{})) {
    if (v == value) return name;
  }
  return "?";
}

/// Parses an enum from its configuration name (throws kConfig naming the valid ones).
template <class E>
  requires detail::HasEnumNames<E>
E enum_from_name(const std::string& name, const std::string& what) {
  E out{};
  read_value(YAML::Node(name), out, what);
  return out;
}

/// Loads a YAML file (throws kFileNotFound / kConfig with the file name).
YAML::Node load_file(const std::string& path);

/// Applies `key.sub=value` overrides (from --set) onto a YAML tree.
void apply_override(YAML::Node& root, const std::string& assignment);

}  // namespace hylivo::config
