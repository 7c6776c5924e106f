#include "tests/support/test_data.h"

#include <cstdlib>
#include <string_view>

namespace attslam::testing {

std::filesystem::path SharedDataRoot() {
  if (const char* env = std::getenv("ATTSLAM_SHARED_DATA"); env != nullptr && *env != '\0') return env;
  if (const char* def = std::getenv("ATTSLAM_SHARED_DATA_DEFAULT"); def != nullptr && *def != '\0') return def;
  return {};
}

bool RunningInCi() {
  const char* ci = std::getenv("CI");
  return ci != nullptr && (std::string_view(ci) == "true" || std::string_view(ci) == "1");
}

}  // namespace attslam::testing
