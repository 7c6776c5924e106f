#include "runtime/apps/model_files.h"

#include <cstdlib>
#include <system_error>

#include "runtime/saliency/source_spec.h"

namespace attslam::cli {

std::filesystem::path DefaultModelDir() {
  std::error_code ec;
  if (const char* env = std::getenv("ATTSLAM_MODEL_DIR"); env != nullptr && *env != '\0') return env;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const std::filesystem::path installed = exe.parent_path().parent_path() / "share" / "attslam" / "salnavnet";
    if (std::filesystem::is_regular_file(installed / saliency::kLiteInt8ModelFile, ec)) return installed;
  }
  return std::filesystem::path(ATTSLAM_SOURCE_MODEL_DIR);
}

}  // namespace attslam::cli
