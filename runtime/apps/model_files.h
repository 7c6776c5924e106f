// Where the shipped SalNavNet model files are found: the folder of salnavnet_lite_{int8,f32}.safetensors.
#pragma once

#include <filesystem>

namespace attslam::cli {

// The first of: $ATTSLAM_MODEL_DIR; <folder of the running binary>/../share/attslam/salnavnet (an installed
// tree); the source tree's quantized_models/salnavnet this binary was built from. The last one is returned
// even when it does not exist, so that the error of the file that is missing names a real place to look.
std::filesystem::path DefaultModelDir();

}  // namespace attslam::cli
