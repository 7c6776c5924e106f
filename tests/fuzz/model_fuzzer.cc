// libFuzzer harness of the SalNavNet model files (kernels/cnn/model_file.h): the safetensors container
// (ParseSafetensors) and on it the metadata (ReadModelHeader) and the f32 and int8 tensor sets
// (ModelF32FromSafetensors / ModelQ8FromSafetensors, what LoadModelF32 / LoadModelQ8 do after reading the file).
// A successful load promises weights that match ConvSpecs(config), which the Model*ToSafetensors writers check, and
// for int8 the requant shifts 1..62 and multipliers >= 0 the kernels rely on (qu8_conv.h).
#include <cstddef>
#include <cstdint>
#include <string>

#include "kernels/cnn/model_file.h"
#include "tests/fuzz/fuzz_util.h"

namespace cnn = attslam::kernels::cnn;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string source = "fuzz.safetensors";
  const attslam::Result<cnn::SafetensorsFile> file = cnn::ParseSafetensors(attslam::fuzz::AsText(data, size), source);
  if (!file.ok()) return 0;
  const attslam::Result<cnn::ModelHeader> header = cnn::ReadModelHeader(*file, source);
  if (!header.ok()) return 0;
  ATTSLAM_FUZZ_CHECK(header->config.Validate().ok(), header->config.Validate().message());

  if (const attslam::Result<cnn::ModelF32> m = cnn::ModelF32FromSafetensors(*file, source); m.ok()) {
    const attslam::Result<cnn::SafetensorsFile> back = cnn::ModelToSafetensorsF32(m->config, m->weights);
    ATTSLAM_FUZZ_CHECK(back.ok(), back.status().message());
  }
  if (const attslam::Result<cnn::ModelQ8> m = cnn::ModelQ8FromSafetensors(*file, source); m.ok()) {
    for (const cnn::QConvWeights& c : m->weights.convs) {
      for (const auto& rq : c.requant) {
        ATTSLAM_FUZZ_CHECK(rq.shift >= 1 && rq.shift <= 62 && rq.multiplier >= 0, "requant out of range");
      }
    }
    const attslam::Result<cnn::SafetensorsFile> back =
        cnn::ModelToSafetensorsQ8(m->config, m->weights, m->ranges ? &*m->ranges : nullptr);
    ATTSLAM_FUZZ_CHECK(back.ok(), back.status().message());
  }
  return 0;
}
