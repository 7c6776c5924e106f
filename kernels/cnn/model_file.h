// SalNavNet model files: safetensors (safetensors.h) with SalEMA's tensor names. Full format note:
// quantized_models/README.md.
//
// Conv i (0..26) is named after its index p in SalEMA's `salgan` nn.Sequential (conv, ReLU, pool and upsample
// layers all count): p = 0 2 5 7 10 12 14 17 19 21 24 26 28 | 30 32 34 37 39 41 44 46 48 51 53 56 58 | 60.
//   f32   salgan.{p}.weight F32 [cout, cin, k, k] (PyTorch OIHW)   salgan.{p}.bias F32 [cout]   alpha F32 [1]
//   int8  salgan.{p}.weight I8 [cout, cin, k, k] (OIHW)            salgan.{p}.bias I32 [cout] (units s_in s_w[co])
//         salgan.{p}.acc_scale F32 [cout] (s_in s_w[co])           salgan.{p}.out_scale F32 [1]
//         salgan.{p}.requant_multiplier I32 [cout], .requant_shift I32 [cout]  (u8-output convs: not 30, not 60)
//         alpha F32 [1];  optional calibration.max_out F32 [27], calibration.max_ema_pre F32 [1]
// __metadata__: format = "attslam-salnavnet", version = "1", precision = "f32" | "int8", height, width,
// width_multiplier, max_displacement (decimal strings).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "kernels/cnn/safetensors.h"
#include "kernels/cnn/salnavnet.h"
#include "kernels/cnn/salnavnet_q8.h"

namespace attslam::kernels::cnn {

inline constexpr const char* kModelFormat = "attslam-salnavnet";
inline constexpr const char* kModelVersion = "1";

// SalEMA's nn.Sequential index of each of the kNumConvs convs (see above).
std::vector<int> SalganLayerIndices();
// "salgan.{p}" of conv i.
std::string ConvTensorPrefix(int conv);

struct ModelF32 {
  NetworkConfig config;
  NetworkWeights weights;
};
struct ModelQ8 {
  NetworkConfig config;
  QuantizedWeights weights;
  std::optional<ActivationRanges> ranges;  // the calibration the weights came from, when the file has it
};

// Errors: InvalidArgument for an invalid config or weights that do not match ConvSpecs(config); IoError.
Status SaveModelF32(const std::string& path, const NetworkConfig& config, const NetworkWeights& weights);
Status SaveModelQ8(const std::string& path, const NetworkConfig& config, const QuantizedWeights& weights,
                   const ActivationRanges* ranges = nullptr);
// Errors name the file and the tensor or metadata field: ParseError for a malformed container, a missing,
// unexpected, mistyped or misshapen tensor, a bad metadata value or a value out of range (a requant shift outside
// 1..62, a non-finite scale); Unsupported for another format, version, or the other precision.
Result<ModelF32> LoadModelF32(const std::string& path);
Result<ModelQ8> LoadModelQ8(const std::string& path);

// The same on an already parsed container (`source` names it in errors).
Result<SafetensorsFile> ModelToSafetensorsF32(const NetworkConfig& config, const NetworkWeights& weights);
Result<SafetensorsFile> ModelToSafetensorsQ8(const NetworkConfig& config, const QuantizedWeights& weights,
                                             const ActivationRanges* ranges);
Result<ModelF32> ModelF32FromSafetensors(const SafetensorsFile& file, const std::string& source);
Result<ModelQ8> ModelQ8FromSafetensors(const SafetensorsFile& file, const std::string& source);
// format/version checked, precision and config parsed: what `attslam model info` needs before loading.
struct ModelHeader {
  std::string precision;  // "f32" | "int8"
  std::string version;
  NetworkConfig config;
};
Result<ModelHeader> ReadModelHeader(const SafetensorsFile& file, const std::string& source);

}  // namespace attslam::kernels::cnn
