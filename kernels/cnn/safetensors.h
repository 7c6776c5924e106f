// safetensors reader and writer (https://github.com/huggingface/safetensors), the container of SalNavNet models.
//
// File layout:  [N: u64 little-endian] [N bytes of UTF-8 JSON header] [data buffer]
//   header = {"NAME": {"dtype": "F32", "shape": [d0, d1, ...], "data_offsets": [begin, end]}, ...,
//             "__metadata__": {"key": "value", ...}}            (metadata optional, string -> string)
//   offsets are relative to the data buffer; bytes(tensor) = prod(shape) * sizeof(dtype); the tensors, sorted by
//   begin, tile the buffer exactly (no gap, no overlap, the last end is the buffer size); tensor bytes are
//   little-endian, row-major.
// The writer pads the header with spaces to a multiple of 8 bytes and lays the data out by decreasing element size,
// so every tensor starts at a multiple of its element size (what mmap-based readers such as safetensors.torch
// want). The reader checks everything above and names the file and the tensor or field in every error.
//
// The header is read and written with nlohmann_json (header-only, so the aarch64 cross build has it too); the
// reader adds what a DOM parse does not check: no key twice in one object, nesting at most 32 deep.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "kernels/common/status.h"

namespace attslam::kernels::cnn {

enum class StDtype { kBool, kU8, kI8, kI16, kU16, kF16, kBF16, kI32, kU32, kF32, kI64, kU64, kF64 };
std::string_view StDtypeName(StDtype d);  // "F32", "I8", ...
std::size_t StDtypeSize(StDtype d);       // bytes per element

struct StTensor {
  std::string name;
  StDtype dtype = StDtype::kF32;
  std::vector<std::int64_t> shape;  // empty for a scalar (one element)
  std::vector<std::uint8_t> data;   // little-endian, row-major

  std::int64_t NumElements() const;
};

struct SafetensorsFile {
  std::vector<StTensor> tensors;  // reader: in order of data offset
  std::map<std::string, std::string> metadata;

  const StTensor* Find(std::string_view name) const;  // nullptr if absent
};

// A tensor from host values (the host is little-endian: static_assert in the .cc).
StTensor MakeF32Tensor(std::string name, std::vector<std::int64_t> shape, const float* values);
StTensor MakeI8Tensor(std::string name, std::vector<std::int64_t> shape, const std::int8_t* values);
StTensor MakeI32Tensor(std::string name, std::vector<std::int64_t> shape, const std::int32_t* values);
// The values of a tensor of that dtype (ATTSLAM_CHECK on a dtype mismatch: check dtype first).
std::vector<float> TensorAsF32(const StTensor& t);
std::vector<std::int8_t> TensorAsI8(const StTensor& t);
std::vector<std::int32_t> TensorAsI32(const StTensor& t);

// The serialised file. Errors (InvalidArgument) for duplicate or empty names, a name "__metadata__", a negative
// dimension or a data size that does not match dtype x shape.
Result<std::string> SerializeSafetensors(const SafetensorsFile& file);
// Parses a whole file's bytes; `source` (the path) prefixes every error message.
Result<SafetensorsFile> ParseSafetensors(std::string_view bytes, std::string_view source);

Status WriteSafetensors(const std::string& path, const SafetensorsFile& file);
Result<SafetensorsFile> ReadSafetensors(const std::string& path);

}  // namespace attslam::kernels::cnn
