// Which saliency source a run uses: the value of `attslam run --saliency` and of Saliency.source in a settings file.
//
//   none           the baseline, plain ORB-SLAM: no map, every weight 1
//   salnavnet      SalNavNet int8, the shipped lite model (salnavnet_lite_int8.safetensors): Attention-SLAM's default
//   salnavnet-f32  the same model in f32 (the reference the int8 one is checked against)
//   centre         the centre-bias map (center_bias.h), the classic baseline of saliency benchmarks
//   spectral       OpenCV contrib's spectral residual
//   maps:DIR       precomputed maps, one <timestamp_ns>.png per frame (map_directory.h)
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

#include "kernels/common/isa.h"
#include "kernels/common/status.h"
#include "runtime/saliency/saliency_source.h"

namespace attslam::saliency {

enum class SaliencyKind { kNone, kSalNavNet, kSalNavNetF32, kCentre, kSpectral, kMaps };

struct SaliencySpec {
  SaliencyKind kind = SaliencyKind::kNone;
  std::filesystem::path maps_dir;  // kMaps only

  // InvalidArgument naming the accepted values for anything else (an empty maps: folder included).
  static Result<SaliencySpec> Parse(std::string_view text);
  std::string ToString() const;  // the text Parse accepts
};

// The file names of the shipped lite model in a model folder (quantized_models/salnavnet).
inline constexpr std::string_view kLiteInt8ModelFile = "salnavnet_lite_int8.safetensors";
inline constexpr std::string_view kLiteF32ModelFile = "salnavnet_lite_f32.safetensors";

// The source a spec names, or nullptr for kNone. SalNavNet loads `model_dir`/<lite file>, with `isa`'s int8
// kernels; a missing or wrong model file is an error naming the file.
Result<std::unique_ptr<SaliencySource>> MakeSaliencySource(const SaliencySpec& spec,
                                                           const std::filesystem::path& model_dir,
                                                           kernels::Isa isa = kernels::BestIsa());

}  // namespace attslam::saliency
