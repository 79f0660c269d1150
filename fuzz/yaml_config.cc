// libFuzzer: bytes as a run config. The reader may only ever throw ConfigError:
// any other exception, a crash, a hang or a leak is a finding.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "symx/runtime/run_config.h"

namespace {

// a folder with two model files, so that `models: {a: models/*.pt}` resolves
const std::string& ConfigDir() {
  static const std::string dir = [] {
    std::string pattern = "/tmp/symx_fuzz_yaml_XXXXXX";
    if (!::mkdtemp(pattern.data())) std::abort();
    std::filesystem::create_directories(pattern + "/models");
    std::ofstream(pattern + "/models/a.pt") << "x";
    std::ofstream(pattern + "/models/b.pt") << "x";
    return pattern;
  }();
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const symx::YamlDocument doc = symx::YamlDocument::Parse(text, "fuzz.yaml");
    for (symx::ConfigUse use : {symx::ConfigUse::kRun, symx::ConfigUse::kPluginsOnly}) {
      try {
        const symx::RunConfig config = symx::ReadRunConfig(doc, "fuzz.yaml", ConfigDir(), use);
        // what a run writes must read back
        const symx::YamlDocument again = symx::YamlDocument::Parse(symx::ResolvedConfigYaml(config), "resolved.yaml");
        symx::ReadRunConfig(again, "resolved.yaml", ConfigDir(), use);
      } catch (const symx::ConfigError&) {
      }
    }
  } catch (const symx::ConfigError&) {
  }
  return 0;
}
