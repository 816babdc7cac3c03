#include <hylivo/features/safetensors.hpp>

#include <algorithm>
#include <bit>
#include <cstring>
#include <fstream>

#include <nlohmann/json.hpp>

#include <hylivo/common/error.hpp>

namespace hylivo::features {

static_assert(std::endian::native == std::endian::little, "safetensors reader assumes a little-endian host");

namespace {

using Json = nlohmann::ordered_json;

std::size_t element_size(DType dtype) { return dtype == DType::kI32 ? 4U : (dtype == DType::kF32 ? 4U : 8U); }

DType parse_dtype(const Json& entry, const std::string& name, const std::string& source) {
  if (!entry.contains("dtype") || !entry["dtype"].is_string()) {
    fail(ErrorCode::kBadData, "{}: tensor '{}' has no string \"dtype\"", source, name);
  }
  const std::string d = entry["dtype"].get<std::string>();
  if (d == "F32") return DType::kF32;
  if (d == "I64") return DType::kI64;
  if (d == "I32") return DType::kI32;
  fail(ErrorCode::kUnsupported, "{}: tensor '{}' has dtype {}; only F32, I64 and I32 are supported (convert it)",
       source, name, d);
}

TensorInfo parse_entry(const std::string& name, const Json& entry, const std::string& source) {
  if (!entry.is_object()) fail(ErrorCode::kBadData, "{}: header entry '{}' is not an object", source, name);
  TensorInfo t;
  t.name = name;
  t.dtype = parse_dtype(entry, name, source);
  if (!entry.contains("shape") || !entry["shape"].is_array()) {
    fail(ErrorCode::kBadData, "{}: tensor '{}' has no \"shape\" list", source, name);
  }
  for (const Json& d : entry["shape"]) {
    if (!d.is_number_integer() || d.get<std::int64_t>() < 0) {
      fail(ErrorCode::kBadData, "{}: tensor '{}' has a shape entry that is not a non-negative integer", source, name);
    }
    t.shape.push_back(d.get<std::int64_t>());
  }
  const Json* offsets = entry.contains("data_offsets") ? &entry["data_offsets"] : nullptr;
  if (offsets == nullptr || !offsets->is_array() || offsets->size() != 2 || !(*offsets)[0].is_number_unsigned() ||
      !(*offsets)[1].is_number_unsigned()) {
    fail(ErrorCode::kBadData, "{}: tensor '{}' needs \"data_offsets\": [begin, end] of non-negative integers", source,
         name);
  }
  const auto begin = (*offsets)[0].get<std::uint64_t>();
  const auto end = (*offsets)[1].get<std::uint64_t>();
  if (end < begin) fail(ErrorCode::kBadData, "{}: tensor '{}' has data_offsets end < begin", source, name);
  t.begin = begin;
  t.bytes = end - begin;
  const auto expected = static_cast<std::uint64_t>(t.numel()) * element_size(t.dtype);
  if (expected != t.bytes) {
    fail(ErrorCode::kBadData, "{}: tensor '{}' {} {} needs {} bytes but data_offsets span {}", source, name,
         dtype_name(t.dtype), shape_string(t.shape), expected, t.bytes);
  }
  return t;
}

void check_contiguous(std::vector<const TensorInfo*> sorted, std::size_t data_bytes, const std::string& source) {
  std::sort(sorted.begin(), sorted.end(), [](const TensorInfo* a, const TensorInfo* b) {
    return a->begin != b->begin ? a->begin < b->begin : a->bytes < b->bytes;
  });
  std::size_t cursor = 0;
  for (const TensorInfo* t : sorted) {
    if (t->begin != cursor) {
      fail(ErrorCode::kBadData, "{}: tensor '{}' starts at byte {} but the previous one ends at {} (gap or overlap)",
           source, t->name, t->begin, cursor);
    }
    cursor = t->begin + t->bytes;
  }
  if (cursor != data_bytes) {
    fail(ErrorCode::kBadData, "{}: the data section has {} bytes but the tensors cover {} (truncated or trailing bytes)",
         source, data_bytes, cursor);
  }
}

}  // namespace

std::int64_t TensorInfo::numel() const {
  std::int64_t n = 1;
  for (const std::int64_t d : shape) n *= d;
  return n;
}

const char* dtype_name(DType dtype) {
  switch (dtype) {
    case DType::kF32:
      return "F32";
    case DType::kI64:
      return "I64";
    case DType::kI32:
      return "I32";
  }
  return "?";
}

std::string shape_string(const std::vector<std::int64_t>& shape) {
  std::string out = "[";
  for (std::size_t i = 0; i < shape.size(); ++i) out += fmt::format("{}{}", i == 0 ? "" : ", ", shape[i]);
  return out + "]";
}

SafeTensors SafeTensors::load(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) fail(ErrorCode::kFileNotFound, "cannot open tensor file {} (check the path)", path.string());
  const auto size = static_cast<std::size_t>(in.tellg());
  std::vector<std::byte> bytes(size);
  in.seekg(0);
  if (!in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(size))) {
    fail(ErrorCode::kBadData, "cannot read tensor file {}", path.string());
  }
  return parse(bytes, path.string());
}

SafeTensors SafeTensors::parse(std::span<const std::byte> file, const std::string& source) {
  if (file.size() < 8) fail(ErrorCode::kBadData, "{}: not a safetensors file (shorter than 8 bytes)", source);
  std::uint64_t header_bytes = 0;
  std::memcpy(&header_bytes, file.data(), 8);
  if (header_bytes > file.size() - 8) {
    fail(ErrorCode::kBadData, "{}: header length {} exceeds the file size {} (not a safetensors file or truncated)",
         source, header_bytes, file.size());
  }
  const char* header_begin = reinterpret_cast<const char*>(file.data() + 8);
  const Json header = Json::parse(header_begin, header_begin + header_bytes, nullptr, false);
  if (header.is_discarded() || !header.is_object()) {
    fail(ErrorCode::kBadData, "{}: the header is not a JSON object", source);
  }
  SafeTensors st;
  st.source_ = source;
  for (const auto& [key, value] : header.items()) {
    if (key == "__metadata__") {
      if (!value.is_object()) fail(ErrorCode::kBadData, "{}: __metadata__ is not an object", source);
      for (const auto& [mk, mv] : value.items()) {
        if (!mv.is_string()) fail(ErrorCode::kBadData, "{}: __metadata__ value '{}' is not a string", source, mk);
        st.metadata_[mk] = mv.get<std::string>();
      }
      continue;
    }
    st.tensors_.emplace(key, parse_entry(key, value, source));
    st.order_.push_back(key);
  }
  std::vector<const TensorInfo*> all;
  for (const auto& [name, t] : st.tensors_) all.push_back(&t);
  const std::size_t data_bytes = file.size() - 8 - header_bytes;
  check_contiguous(all, data_bytes, source);
  // Each tensor gets its own 8-byte aligned slot (file offsets need not be aligned for I64).
  std::size_t words = 0;
  for (const auto& [name, t] : st.tensors_) words += (t.bytes + 7) / 8;
  st.data_.assign(words, 0);
  std::size_t word = 0;
  const std::byte* data_section = file.data() + 8 + header_bytes;
  for (const auto& [name, t] : st.tensors_) {
    st.slot_[name] = word;
    if (t.bytes > 0) std::memcpy(st.data_.data() + word, data_section + t.begin, t.bytes);
    word += (t.bytes + 7) / 8;
  }
  return st;
}

bool SafeTensors::contains(const std::string& name) const { return tensors_.count(name) != 0; }

const TensorInfo& SafeTensors::info(const std::string& name) const {
  const auto it = tensors_.find(name);
  if (it == tensors_.end()) fail(ErrorCode::kBadData, "{}: no tensor named '{}'", source_, name);
  return it->second;
}

const void* SafeTensors::data_of(const TensorInfo& t, DType expected) const {
  if (t.dtype != expected) {
    fail(ErrorCode::kBadData, "{}: tensor '{}' is {}, expected {}", source_, t.name, dtype_name(t.dtype),
         dtype_name(expected));
  }
  return data_.data() + slot_.at(t.name);
}

std::span<const float> SafeTensors::f32(const std::string& name) const {
  const TensorInfo& t = info(name);
  return {static_cast<const float*>(data_of(t, DType::kF32)), static_cast<std::size_t>(t.numel())};
}

std::span<const std::int64_t> SafeTensors::i64(const std::string& name) const {
  const TensorInfo& t = info(name);
  return {static_cast<const std::int64_t*>(data_of(t, DType::kI64)), static_cast<std::size_t>(t.numel())};
}

std::span<const std::int32_t> SafeTensors::i32(const std::string& name) const {
  const TensorInfo& t = info(name);
  return {static_cast<const std::int32_t*>(data_of(t, DType::kI32)), static_cast<std::size_t>(t.numel())};
}

std::span<const float> SafeTensors::f32(const std::string& name, const std::vector<std::int64_t>& shape) const {
  const TensorInfo& t = info(name);
  if (t.shape != shape) {
    fail(ErrorCode::kBadData, "{}: tensor '{}' has shape {}, expected {}", source_, name, shape_string(t.shape),
         shape_string(shape));
  }
  return f32(name);
}

}  // namespace hylivo::features
