#include "kernels/cnn/safetensors.h"

#include <algorithm>
#include <bit>
#include <cstring>
#include <fstream>
#include <limits>
#include <set>
#include <utility>

#include <nlohmann/json.hpp>

namespace attslam::kernels::cnn {

static_assert(std::endian::native == std::endian::little, "safetensors data is little-endian; so is every target");

namespace {

// ordered_json keeps the members in file order, so the writer emits "dtype", "shape", "data_offsets" in the
// order of the reference implementation and the reader reports the first bad tensor of the file.
using Json = nlohmann::ordered_json;

constexpr std::uint64_t kMaxHeaderBytes = 100u << 20;  // the limit of the reference (Rust) implementation
constexpr int kMaxJsonDepth = 32;                      // safetensors headers nest 3 deep

// A SAX pass over the header before the DOM parse, for what nlohmann's DOM parser accepts silently: a key twice in
// one object (the DOM keeps the last; the format allows each tensor, field and metadata key once) and nesting
// deep enough that the recursive dump() of an error message could exhaust the stack. It also turns a syntax error
// into a message with its position. Builds nothing.
class HeaderChecker final : public nlohmann::json_sax<Json> {
 public:
  const std::string& error() const { return error_; }

  bool null() override { return true; }
  bool boolean(bool) override { return true; }
  bool number_integer(number_integer_t) override { return true; }
  bool number_unsigned(number_unsigned_t) override { return true; }
  bool number_float(number_float_t, const string_t&) override { return true; }
  bool string(string_t&) override { return true; }
  bool binary(binary_t&) override { return true; }
  bool start_object(std::size_t) override {
    if (++depth_ > kMaxJsonDepth) return Fail("bad JSON header: nested deeper than " + std::to_string(kMaxJsonDepth));
    objects_.push_back({last_key_, {}});
    return true;
  }
  bool key(string_t& k) override {
    Object& o = objects_.back();
    if (!o.keys.insert(k).second) {
      const std::string q = "\"" + k + "\"";
      return Fail(objects_.size() == 1        ? "duplicate tensor " + q + " in the header"
                  : o.owner == "__metadata__" ? "__metadata__: duplicate key " + q
                  : objects_.size() == 2      ? "tensor " + o.owner + ": duplicate field " + q
                                              : "duplicate key " + q + " in " + o.owner);
    }
    last_key_ = k;
    return true;
  }
  bool end_object() override {
    objects_.pop_back();
    --depth_;
    return true;
  }
  bool start_array(std::size_t) override {
    if (++depth_ > kMaxJsonDepth) return Fail("bad JSON header: nested deeper than " + std::to_string(kMaxJsonDepth));
    return true;
  }
  bool end_array() override {
    --depth_;
    return true;
  }
  // what() says where: "[json.exception.parse_error.101] parse error at line 1, column 21: syntax error ...".
  bool parse_error(std::size_t, const std::string&, const Json::exception& e) override {
    return Fail(std::string("bad JSON header: ") + e.what());
  }

 private:
  struct Object {
    std::string owner;  // the key this object is the value of ("" for the root)
    std::set<std::string> keys;
  };
  bool Fail(std::string what) {
    error_ = std::move(what);
    return false;
  }

  int depth_ = 0;
  std::string last_key_;
  std::vector<Object> objects_;
  std::string error_;
};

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

// A non-negative integer that fits int64. nlohmann stores "3" as unsigned, "-3" and "-0" as signed, "3.0", "3e0"
// and integers past uint64 as floating point: only the first is a count, as the format wants.
bool ParseCount(const Json& v, std::int64_t& out) {
  if (!v.is_number_unsigned()) return false;
  const std::uint64_t u = v.get<std::uint64_t>();
  if (u > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) return false;
  out = static_cast<std::int64_t>(u);
  return true;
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

  Json root = Json::object();
  if (!file.metadata.empty()) root["__metadata__"] = file.metadata;  // std::map: sorted keys, as before
  for (std::size_t i = 0; i < file.tensors.size(); ++i) {
    const StTensor& t = file.tensors[i];
    root[t.name] = {{"dtype", StDtypeName(t.dtype)},
                    {"shape", t.shape},
                    {"data_offsets", Json::array({begin[i], begin[i] + t.data.size()})}};
  }
  std::string header;
  try {
    header = root.dump();                // compact: {"__metadata__":{"k":"v"},"a":{"dtype":"F32","shape":[2],...}}
  } catch (const Json::type_error& e) {  // 316: a name or metadata string that is not UTF-8
    return Status::InvalidArgument(std::string("safetensors: the header must be UTF-8: ") + e.what());
  }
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
  HeaderChecker checker;
  if (!Json::sax_parse(header, &checker)) return err(checker.error());
  const Json root = Json::parse(header);  // cannot throw: the checker parsed the same text
  if (!root.is_object()) return err("bad header: expected a JSON object");

  SafetensorsFile file;
  struct Span {
    std::int64_t begin, end;
    std::size_t tensor;
  };
  std::vector<Span> spans;
  std::vector<StTensor> tensors;
  for (const auto& [name, v] : root.items()) {
    if (name == "__metadata__") {
      if (!v.is_object()) return err("__metadata__: expected an object of strings");
      for (const auto& [k, mv] : v.items()) {
        if (!mv.is_string()) return err("__metadata__." + k + ": expected a string value");
        file.metadata.emplace(k, mv.get<std::string>());
      }
      continue;
    }
    // SerializeSafetensors refuses an empty name, so a file with one could be read but not written back.
    if (name.empty()) return err("tensor \"\": expected a non-empty tensor name");
    const std::string where = "tensor " + name + ": ";
    if (!v.is_object()) return err(where + "expected an object");
    for (const auto& [k, f] : v.items()) {
      if (k != "dtype" && k != "shape" && k != "data_offsets") return err(where + "unknown field \"" + k + "\"");
    }
    const auto dtype = v.find("dtype"), shape = v.find("shape"), offsets = v.find("data_offsets");
    if (dtype == v.end() || shape == v.end() || offsets == v.end()) {
      return err(where + "missing field \"" +
                 std::string(dtype == v.end()   ? "dtype"
                             : shape == v.end() ? "shape"
                                                : "data_offsets") +
                 "\"");
    }
    StTensor t;
    t.name = name;
    const DtypeInfo* info = nullptr;
    if (dtype->is_string()) {
      for (const DtypeInfo& i : kDtypes)
        if (i.name == dtype->get_ref<const std::string&>()) info = &i;
    }
    if (info == nullptr) {
      return err(where + "dtype: unknown dtype " +
                 (dtype->is_string() ? dtype->get<std::string>() : "(not a string: " + dtype->dump() + ")"));
    }
    t.dtype = info->dtype;
    if (!shape->is_array()) return err(where + "shape: expected an array of non-negative integers");
    // bytes = prod(shape) * size without overflow: a product past the data size is "huge" (a zero dim still wins).
    constexpr std::uint64_t kHuge = std::numeric_limits<std::uint64_t>::max();
    std::uint64_t elems = 1;
    bool zero = false, huge = false;
    for (const Json& d : *shape) {
      std::int64_t dim = 0;
      if (!ParseCount(d, dim)) return err(where + "shape: expected non-negative integers, found " + d.dump());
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
    if (!offsets->is_array() || offsets->size() != 2 || !ParseCount((*offsets)[0], b) ||
        !ParseCount((*offsets)[1], e) || e < b) {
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
