#pragma once
// Strict reader of .safetensors files (model weights and reference tensors):
//   8 bytes little-endian u64 N | N bytes JSON header | data section.
// Header entries: name -> {"dtype": F32|I64|I32, "shape": [...], "data_offsets": [b, e]};
// optional "__metadata__" (string -> string). Checks: header size within the
// file, known dtypes, byte sizes equal shape x element size, tensors back to back
// without gaps or overlap, no trailing bytes. Violations throw hylivo::Error.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <span>
#include <string>
#include <vector>

namespace hylivo::features {

enum class DType { kF32, kI64, kI32 };

struct TensorInfo {
  std::string name;
  DType dtype = DType::kF32;
  std::vector<std::int64_t> shape;  ///< empty: scalar
  std::size_t begin = 0;            ///< byte offset in the data section
  std::size_t bytes = 0;
  [[nodiscard]] std::int64_t numel() const;
};

class SafeTensors {
 public:
  /// Reads the whole file. kFileNotFound if it cannot be opened, kBadData if malformed,
  /// kUnsupported for a dtype other than F32/I64/I32.
  static SafeTensors load(const std::filesystem::path& path);
  /// Parses an in-memory file; `source` names it in error messages.
  static SafeTensors parse(std::span<const std::byte> file, const std::string& source);

  [[nodiscard]] bool contains(const std::string& name) const;
  /// kBadData naming the file and the tensor if absent.
  [[nodiscard]] const TensorInfo& info(const std::string& name) const;
  /// Tensor names in header order (without __metadata__).
  [[nodiscard]] const std::vector<std::string>& names() const { return order_; }
  [[nodiscard]] const std::map<std::string, std::string>& metadata() const { return metadata_; }

  /// Typed views into the data (valid while this object lives); kBadData on a dtype mismatch.
  [[nodiscard]] std::span<const float> f32(const std::string& name) const;
  [[nodiscard]] std::span<const std::int64_t> i64(const std::string& name) const;
  [[nodiscard]] std::span<const std::int32_t> i32(const std::string& name) const;

  /// Checks the shape exactly (kBadData with expected vs actual) and returns the F32 data.
  [[nodiscard]] std::span<const float> f32(const std::string& name, const std::vector<std::int64_t>& shape) const;

  [[nodiscard]] const std::string& source() const { return source_; }

 private:
  [[nodiscard]] const void* data_of(const TensorInfo& t, DType expected) const;

  std::string source_;
  std::map<std::string, TensorInfo> tensors_;
  std::vector<std::string> order_;
  std::map<std::string, std::string> metadata_;
  std::map<std::string, std::size_t> slot_;  ///< tensor -> first word in data_
  std::vector<std::uint64_t> data_;           ///< tensor data, each 8-byte aligned
};

/// "F32", "I64", "I32".
const char* dtype_name(DType dtype);
/// "[1, 65, 60, 80]".
std::string shape_string(const std::vector<std::int64_t>& shape);

}  // namespace hylivo::features
