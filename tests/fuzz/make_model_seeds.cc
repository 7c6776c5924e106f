// Writes the model harness's seed corpus (corpus/model/): the smallest valid SalNavNet files, f32 and int8, so the
// fuzzer starts from inputs that pass the container and metadata checks and reach the per-tensor ones. A 16x16
// input and width_multiplier 0.001 give every conv one output channel (max(1, round(c m)), salnavnet.cc), so
// each file is a few KB, mostly header. Not part of attslam_fuzzers; rebuild the seeds with
//   cmake --build build/fuzz --target make_model_seeds && build/fuzz/bin/make_model_seeds tests/fuzz/corpus/model
#include <cstdio>
#include <string>

#include "kernels/cnn/model_file.h"

namespace cnn = attslam::kernels::cnn;

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUTPUT_DIR\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  cnn::NetworkConfig config;
  config.height = 16, config.width = 16, config.width_multiplier = 0.001f, config.max_displacement = 1;
  const cnn::NetworkWeights weights = cnn::RandomNetworkWeights(config, 19);
  // Any positive ranges quantise; these are not a calibration, only valid values.
  cnn::ActivationRanges ranges;
  for (std::size_t i = 0; i < ranges.max_out.size(); ++i) ranges.max_out[i] = 1.0f + 0.25f * static_cast<float>(i);
  ranges.max_ema_pre = 2.0f;
  const attslam::Result<cnn::QuantizedWeights> q = cnn::QuantizeNetwork(config, weights, ranges);
  attslam::Status s = q.status();
  if (s.ok()) s = cnn::SaveModelF32(dir + "/tiny_f32.safetensors", config, weights);
  if (s.ok()) s = cnn::SaveModelQ8(dir + "/tiny_int8_calibrated.safetensors", config, *q, &ranges);
  if (s.ok()) s = cnn::SaveModelQ8(dir + "/tiny_int8.safetensors", config, *q);
  if (!s.ok()) {
    std::fprintf(stderr, "%s\n", s.ToString().c_str());
    return 1;
  }
  return 0;
}
