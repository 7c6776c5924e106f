// `attslam info`: what this build is and what this machine runs: version, CPU features, the ISA each kernel
// family will use (after ATTSLAM_ISA), and where the shared test data is looked for.
#include <cstdio>

#include <nlohmann/json.hpp>

#include "kernels/common/isa.h"
#include "runtime/apps/cli.h"
#include "runtime/apps/commands.h"

namespace attslam::cli {

CommandText InfoCommandText() {
  return {"info", "print the build, the CPU features and the kernel ISA this machine uses", "attslam info [--json]",
          ""};
}

int RunInfo(const std::vector<std::string>& argv) {
  const CommandText text = InfoCommandText();
  CLI::App app;
  SetUpCommand(app, text);
  bool json = false;
  app.add_flag("--json", json, "print JSON");
  if (const std::optional<int> exit_code = ParseCommandLine(app, text, argv)) return *exit_code;

  const kernels::CpuFeatures& cpu = kernels::DetectCpuFeatures();
  Result<kernels::Isa> isa = kernels::IsaFromEnvironment(cpu);
  if (!isa.ok()) {
    PrintError("info", isa.status());
    return kExitFailure;
  }
  if (json) {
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
