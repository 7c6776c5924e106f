// `attslam info`: what this build is and what this machine runs: version, CPU features, the ISA each kernel
// family will use (after ATTSLAM_ISA), and where the shared test data is looked for.
#include <cstdio>

#include <nlohmann/json.hpp>

#include "kernels/common/isa.h"
#include "runtime/apps/cli.h"
#include "runtime/apps/commands.h"

namespace attslam::cli {

CommandSpec InfoCommandSpec() {
  CommandSpec s;
  s.name = "info";
  s.summary = "print the build, the CPU features and the kernel ISA this machine uses";
  s.usage = "attslam info [--json]";
  s.options = {{"json", "", "print JSON", ""}};
  return s;
}

int RunInfo(const ArgList& args) {
  const kernels::CpuFeatures& cpu = kernels::DetectCpuFeatures();
  Result<kernels::Isa> isa = kernels::IsaFromEnvironment(cpu);
  if (!isa.ok()) {
    PrintError("info", isa.status());
    return kExitFailure;
  }
  if (args.Has("json")) {
    nlohmann::json j;
    j["version"] = ATTSLAM_VERSION;
    j["cpu_features"] = kernels::DescribeCpuFeatures(cpu);
    j["isa"] = kernels::IsaName(*isa);
    j["build_type"] = ATTSLAM_BUILD_TYPE;
    std::printf("%s\n", j.dump(2).c_str());
    return kExitOk;
  }
  std::printf("attslam %s (%s build)\n", ATTSLAM_VERSION, ATTSLAM_BUILD_TYPE);
  std::printf("cpu features : %s\n", kernels::DescribeCpuFeatures(cpu).c_str());
  std::printf("kernel ISA   : %s%s\n", std::string(kernels::IsaName(*isa)).c_str(),
              std::getenv("ATTSLAM_ISA") ? " (forced by ATTSLAM_ISA)" : " (best available)");
  return kExitOk;
}

}  // namespace attslam::cli
