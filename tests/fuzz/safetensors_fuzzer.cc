// libFuzzer harness of the safetensors container (kernels/cnn/safetensors.h: ParseSafetensors, the in-memory form
// of ReadSafetensors): the 8-byte header length, the JSON header (nlohmann_json behind a SAX pre-check) and the
// tensor table. A successful parse promises tensors whose data sizes match dtype x shape and tile the data
// buffer, and SerializeSafetensors must write it back into bytes that parse to the same tensors and metadata.
#include <cstddef>
#include <cstdint>
#include <string>

#include "kernels/cnn/safetensors.h"
#include "tests/fuzz/fuzz_util.h"

namespace cnn = attslam::kernels::cnn;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const attslam::Result<cnn::SafetensorsFile> file =
      cnn::ParseSafetensors(attslam::fuzz::AsText(data, size), "fuzz.safetensors");
  if (!file.ok()) return 0;
  std::size_t total = 0;
  for (const cnn::StTensor& t : file->tensors) {
    ATTSLAM_FUZZ_CHECK(t.data.size() == static_cast<std::size_t>(t.NumElements()) * cnn::StDtypeSize(t.dtype),
                       "tensor " + t.name + ": data size does not match dtype x shape");
    total += t.data.size();
  }
  ATTSLAM_FUZZ_CHECK(total <= size, "the tensors hold more bytes than the file");

  const attslam::Result<std::string> bytes = cnn::SerializeSafetensors(*file);
  ATTSLAM_FUZZ_CHECK(bytes.ok(), bytes.status().message());
  const attslam::Result<cnn::SafetensorsFile> again = cnn::ParseSafetensors(*bytes, "again.safetensors");
  ATTSLAM_FUZZ_CHECK(again.ok(), again.status().message());
  ATTSLAM_FUZZ_CHECK(again->metadata == file->metadata, "metadata changed in the round trip");
  ATTSLAM_FUZZ_CHECK(again->tensors.size() == file->tensors.size(), "tensor count changed in the round trip");
  for (const cnn::StTensor& t : file->tensors) {
    const cnn::StTensor* u = again->Find(t.name);
    ATTSLAM_FUZZ_CHECK(u != nullptr, "tensor " + t.name + " lost in the round trip");
    ATTSLAM_FUZZ_CHECK(u->dtype == t.dtype && u->shape == t.shape && u->data == t.data,
                       "tensor " + t.name + " changed in the round trip");
  }
  return 0;
}
