#include "kernels/cnn/safetensors.h"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <set>
#include <utility>

#include "kernels/cnn/header_json.h"

namespace attslam::kernels::cnn {

static_assert(std::endian::native == std::endian::little, "safetensors data is little-endian; so is every target");

namespace {

using internal::AppendJsonString;
using internal::Json;
using internal::JsonParser;

constexpr std::uint64_t kMaxHeaderBytes = 100u << 20;  // the limit of the reference (Rust) implementation

struct DtypeInfo {
  StDtype dtype;
  std::string_view name;
  std::size_t size;
};
constexpr DtypeInfo kDtypes[] = {
    {StDtype::kBool, "BOOL", 1}, {StDtype::kU8, "U8", 1},   {StDtype::kI8, "I8", 1},     {StDtype::kI16, "I16", 2},
    {StDtype::kU16, "U16", 2},   {StDtype::kF16, "F16", 2}, {StDtype::kBF16, "BF16", 2}, {StDtype::kI32, "I32", 4},
    {StDtype::kU32, "U32", 4},   {StDtype::kF32, "F32", 4}, {StDtype::kI64, "I64", 8},   {StDtype::kU64, "U64", 8},
    {StDtype::kF64, "F64", 8},
};

// A non-negative integer literal that fits int64 (no sign, fraction or exponent).
bool ParseCount(const Json& v, std::int64_t& out) {
  if (v.type != Json::kNumber || v.str.empty() || v.str[0] == '-') return false;
  const char* end = v.str.data() + v.str.size();
  const auto r = std::from_chars(v.str.data(), end, out);
  return r.ec == std::errc() && r.ptr == end;
}

template <typename T>
StTensor MakeTensor(std::string name, StDtype dtype, std::vector<std::int64_t> shape, const T* values) {
  StTensor t;
  t.name = std::move(name), t.dtype = dtype, t.shape = std::move(shape);
  t.data.resize(static_cast<std::size_t>(t.NumElements()) * sizeof(T));
  if (!t.data.empty()) std::memcpy(t.data.data(), values, t.data.size());
  return t;
}

template <typename T>
std::vector<T> TensorAs(const StTensor& t, StDtype dtype) {
  ATTSLAM_CHECK(t.dtype == dtype && t.data.size() % sizeof(T) == 0);
  std::vector<T> v(t.data.size() / sizeof(T));
  if (!v.empty()) std::memcpy(v.data(), t.data.data(), t.data.size());
  return v;
}

}  // namespace

std::string_view StDtypeName(StDtype d) {
  for (const DtypeInfo& i : kDtypes)
    if (i.dtype == d) return i.name;
  return "?";
}

std::size_t StDtypeSize(StDtype d) {
  for (const DtypeInfo& i : kDtypes)
    if (i.dtype == d) return i.size;
  return 0;
}

std::int64_t StTensor::NumElements() const {
  std::int64_t n = 1;
  for (const std::int64_t d : shape) n *= d;
  return n;
}

const StTensor* SafetensorsFile::Find(std::string_view name) const {
  for (const StTensor& t : tensors)
    if (t.name == name) return &t;
  return nullptr;
}

StTensor MakeF32Tensor(std::string name, std::vector<std::int64_t> shape, const float* values) {
  return MakeTensor(std::move(name), StDtype::kF32, std::move(shape), values);
}
StTensor MakeI8Tensor(std::string name, std::vector<std::int64_t> shape, const std::int8_t* values) {
  return MakeTensor(std::move(name), StDtype::kI8, std::move(shape), values);
}
StTensor MakeI32Tensor(std::string name, std::vector<std::int64_t> shape, const std::int32_t* values) {
  return MakeTensor(std::move(name), StDtype::kI32, std::move(shape), values);
}
std::vector<float> TensorAsF32(const StTensor& t) {
  return TensorAs<float>(t, StDtype::kF32);
}
std::vector<std::int8_t> TensorAsI8(const StTensor& t) {
  return TensorAs<std::int8_t>(t, StDtype::kI8);
}
std::vector<std::int32_t> TensorAsI32(const StTensor& t) {
  return TensorAs<std::int32_t>(t, StDtype::kI32);
}

Result<std::string> SerializeSafetensors(const SafetensorsFile& file) {
  std::set<std::string_view> names;
  for (const StTensor& t : file.tensors) {
    if (t.name.empty() || t.name == "__metadata__") {
      return Status::InvalidArgument("safetensors: invalid tensor name \"" + t.name + "\"");
    }
    if (!names.insert(t.name).second) return Status::InvalidArgument("safetensors: duplicate tensor " + t.name);
    std::int64_t n = 1;
    for (const std::int64_t d : t.shape) {
      if (d < 0) return Status::InvalidArgument("safetensors: tensor " + t.name + " has a negative dimension");
      n *= d;
    }
    const std::size_t expect = static_cast<std::size_t>(n) * StDtypeSize(t.dtype);
    if (t.data.size() != expect) {
      return Status::InvalidArgument("safetensors: tensor " + t.name + ": dtype x shape is " + std::to_string(expect) +
                                     " bytes, data has " + std::to_string(t.data.size()));
    }
  }
  // Data order: decreasing element size (stable), so each offset is a multiple of its element size.
  std::vector<std::size_t> order(file.tensors.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return StDtypeSize(file.tensors[a].dtype) > StDtypeSize(file.tensors[b].dtype);
  });
  std::vector<std::size_t> begin(file.tensors.size());
  std::size_t offset = 0;
  for (const std::size_t i : order) begin[i] = offset, offset += file.tensors[i].data.size();

  std::string header = "{";
  bool first = true;
  if (!file.metadata.empty()) {
    header += "\"__metadata__\":{";
    for (const auto& [k, v] : file.metadata) {
      if (!first) header += ',';
      first = false;
      AppendJsonString(header, k);
      header += ':';
      AppendJsonString(header, v);
    }
    header += '}';
    first = false;
  }
  for (std::size_t i = 0; i < file.tensors.size(); ++i) {
    const StTensor& t = file.tensors[i];
    if (!first) header += ',';
    first = false;
    AppendJsonString(header, t.name);
    header += ":{\"dtype\":\"" + std::string(StDtypeName(t.dtype)) + "\",\"shape\":[";
    for (std::size_t d = 0; d < t.shape.size(); ++d) header += (d ? "," : "") + std::to_string(t.shape[d]);
    header += "],\"data_offsets\":[" + std::to_string(begin[i]) + "," + std::to_string(begin[i] + t.data.size()) + "]}";
  }
  header += '}';
  header.append((8 - header.size() % 8) % 8, ' ');

  std::string out;
  out.reserve(8 + header.size() + offset);
  const std::uint64_t n = header.size();
  for (int b = 0; b < 8; ++b) out += static_cast<char>((n >> (8 * b)) & 0xff);
  out += header;
  for (const std::size_t i : order) {
    const auto& d = file.tensors[i].data;
    out.append(reinterpret_cast<const char*>(d.data()), d.size());
  }
  return out;
}

Result<SafetensorsFile> ParseSafetensors(std::string_view bytes, std::string_view source) {
  const std::string src(source);
  auto err = [&](const std::string& what) { return Status::ParseError(src + ": " + what); };
  if (bytes.size() < 8) {
    return err("truncated: " + std::to_string(bytes.size()) + " bytes, expected at least the 8-byte header length");
  }
  std::uint64_t n = 0;
  for (int b = 0; b < 8; ++b) n |= static_cast<std::uint64_t>(static_cast<unsigned char>(bytes[b])) << (8 * b);
  if (n > kMaxHeaderBytes) return err("header length " + std::to_string(n) + " exceeds the 100 MiB limit");
  if (n > bytes.size() - 8) {
    return err("truncated: header length " + std::to_string(n) + " runs past the end of the file (" +
               std::to_string(bytes.size() - 8) + " bytes after the length)");
  }
  const std::string_view header = bytes.substr(8, n);
  const std::string_view data = bytes.substr(8 + n);
  Json root;
  std::string jerr;
  if (!JsonParser(header).ParseDocument(root, jerr)) return err("bad JSON header: " + jerr);
  if (root.type != Json::kObject) return err("bad header: expected a JSON object");

  SafetensorsFile file;
  std::set<std::string> names;
  struct Span {
    std::int64_t begin, end;
    std::size_t tensor;
  };
  std::vector<Span> spans;
  std::vector<StTensor> tensors;
  for (const auto& [name, v] : root.members) {
    if (!names.insert(name).second) return err("duplicate tensor \"" + name + "\" in the header");
    if (name == "__metadata__") {
      if (v.type != Json::kObject) return err("__metadata__: expected an object of strings");
      for (const auto& [k, mv] : v.members) {
        if (mv.type != Json::kString) return err("__metadata__." + k + ": expected a string value");
        if (!file.metadata.emplace(k, mv.str).second) return err("__metadata__: duplicate key \"" + k + "\"");
      }
      continue;
    }
    const std::string where = "tensor " + name + ": ";
    if (v.type != Json::kObject) return err(where + "expected an object");
    const Json *dtype = nullptr, *shape = nullptr, *offsets = nullptr;
    for (const auto& [k, f] : v.members) {
      const Json** slot = k == "dtype" ? &dtype : k == "shape" ? &shape : k == "data_offsets" ? &offsets : nullptr;
      if (slot == nullptr) return err(where + "unknown field \"" + k + "\"");
      if (*slot != nullptr) return err(where + "duplicate field \"" + k + "\"");
      *slot = &f;
    }
    if (dtype == nullptr || shape == nullptr || offsets == nullptr) {
      return err(where + "missing field \"" +
                 std::string(dtype == nullptr   ? "dtype"
                             : shape == nullptr ? "shape"
                                                : "data_offsets") +
                 "\"");
    }
    StTensor t;
    t.name = name;
    const DtypeInfo* info = nullptr;
    if (dtype->type == Json::kString) {
      for (const DtypeInfo& i : kDtypes)
        if (i.name == dtype->str) info = &i;
    }
    if (info == nullptr)
      return err(where + "dtype: unknown dtype " + (dtype->type == Json::kString ? dtype->str : "(not a string)"));
    t.dtype = info->dtype;
    if (shape->type != Json::kArray) return err(where + "shape: expected an array of non-negative integers");
    // bytes = prod(shape) * size without overflow: a product past the data size is "huge" (a zero dim still wins).
    constexpr std::uint64_t kHuge = std::numeric_limits<std::uint64_t>::max();
    std::uint64_t elems = 1;
    bool zero = false, huge = false;
    for (const Json& d : shape->items) {
      std::int64_t dim = 0;
      if (!ParseCount(d, dim)) return err(where + "shape: expected non-negative integers, found " + d.str);
      t.shape.push_back(dim);
      const auto u = static_cast<std::uint64_t>(dim);
      if (u == 0) {
        zero = true;
      } else if (!huge && elems > data.size() / u) {
        huge = true;
      } else if (!huge) {
        elems *= u;
      }
    }
    const std::uint64_t bytes_needed = zero ? 0 : huge ? kHuge : elems * info->size;
    std::int64_t b = 0, e = 0;
    if (offsets->type != Json::kArray || offsets->items.size() != 2 || !ParseCount(offsets->items[0], b) ||
        !ParseCount(offsets->items[1], e) || e < b) {
      return err(where + "data_offsets: expected [begin, end] with 0 <= begin <= end");
    }
    if (static_cast<std::uint64_t>(e) > data.size()) {
      return err(where + "data_offsets [" + std::to_string(b) + ", " + std::to_string(e) +
                 "] run past the data buffer (" + std::to_string(data.size()) + " bytes; truncated file?)");
    }
    if (static_cast<std::uint64_t>(e - b) != bytes_needed) {
      return err(where + "dtype " + std::string(info->name) + " x shape needs " +
                 (bytes_needed == kHuge ? std::string("more") : std::to_string(bytes_needed)) +
                 " bytes, data_offsets span " + std::to_string(e - b));
    }
    spans.push_back({b, e, tensors.size()});
    tensors.push_back(std::move(t));
  }
  // The spans must tile [0, data.size()): sorted by begin, each starts where the previous ended.
  std::sort(spans.begin(), spans.end(),
            [](const Span& a, const Span& b) { return a.begin != b.begin ? a.begin < b.begin : a.end < b.end; });
  std::int64_t at = 0;
  for (std::size_t i = 0; i < spans.size(); ++i) {
    const Span& s = spans[i];
    const std::string& nm = tensors[s.tensor].name;
    if (s.begin < at) {
      return err("tensor " + nm + ": data_offsets [" + std::to_string(s.begin) + ", " + std::to_string(s.end) +
                 "] overlap tensor " + tensors[spans[i - 1].tensor].name);
    }
    if (s.begin > at) {
      return err("tensor " + nm + ": data_offsets begin at " + std::to_string(s.begin) + ", expected " +
                 std::to_string(at) + " (bytes " + std::to_string(at) + ".." + std::to_string(s.begin) +
                 " of the data buffer belong to no tensor)");
    }
    at = s.end;
  }
  if (static_cast<std::uint64_t>(at) != data.size()) {
    return err("the tensors cover " + std::to_string(at) + " bytes of the data buffer, the file has " +
               std::to_string(data.size()) + " (trailing bytes belong to no tensor)");
  }
  for (const Span& s : spans) {
    StTensor& t = tensors[s.tensor];
    t.data.assign(data.begin() + s.begin, data.begin() + s.end);
    file.tensors.push_back(std::move(t));
  }
  return file;
}

Status WriteSafetensors(const std::string& path, const SafetensorsFile& file) {
  Result<std::string> bytes = SerializeSafetensors(file);
  if (!bytes.ok()) return bytes.status().WithContext(path);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return Status::IoError(path + ": cannot open for writing");
  out.write(bytes->data(), static_cast<std::streamsize>(bytes->size()));
  out.close();
  if (!out) return Status::IoError(path + ": write failed");
  return Status::Ok();
}

Result<SafetensorsFile> ReadSafetensors(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::NotFound(path + ": cannot open model file");
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0) return Status::IoError(path + ": cannot determine the file size");
  in.seekg(0, std::ios::beg);
  std::string bytes(static_cast<std::size_t>(size), '\0');
  if (!in.read(bytes.data(), size)) return Status::IoError(path + ": read failed");
  return ParseSafetensors(bytes, path);
}

}  // namespace attslam::kernels::cnn
