// libFuzzer: bytes as the data.pkl of a trainer's export, beside the trainer's
// code and the storages of a shipped WidowX model. ReadTrainerExport
// (runtime/src/trainer_export.cc, the unpickler `symx run` reads models with)
// may only say yes or no: a crash, a leak or a hang is a finding. The zip
// level is fuzzed by model_load; its CRC checks stop most mutations before
// they reach the pickle, hence this target.
#include <cstdint>
#include <map>
#include <string>

#include "trainer_export.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::map<std::string, std::string> base = [] {
    std::map<std::string, std::string> e;
    e["code/__torch__.py"] = symx::TrainerExportCode();
    e["constants.pkl"] = std::string("\x80\x02).", 4);
    e["version"] = "4\n";
    // the storages of a shipped WidowX model (models/exp1, models/random), zeros
    const int sizes[] = {120, 120, 3840, 256, 16384, 256, 1536, 24, 24, 3840, 256, 16384, 256, 256, 4};
    for (int k = 0; k < static_cast<int>(sizeof(sizes) / sizeof(sizes[0])); ++k) {
      e["data/" + std::to_string(k)] = std::string(static_cast<std::size_t>(sizes[k]), '\0');
    }
    return e;
  }();
  std::map<std::string, std::string> entries = base;
  entries["data.pkl"] = std::string(reinterpret_cast<const char*>(data), size);
  std::string why;
  (void)symx::ReadTrainerExport(entries, &why);
  return 0;
}
