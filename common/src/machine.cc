#include "symx/common/machine.h"

#include <fstream>

#include "symx/common/cpu_isa.h"
#include "symx/common/native_kernels.h"
#include "symx/common/text_util.h"

namespace symx {
namespace {

std::string CpuModel() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) != 0) continue;
    const std::size_t colon = line.find(':');
    if (colon == std::string::npos) break;
    const std::size_t start = line.find_first_not_of(" \t", colon + 1);
    return start == std::string::npos ? std::string() : line.substr(start);
  }
  return "";
}

}  // namespace

MachineInfo ThisMachine() {
  static const MachineInfo machine{CpuModel(), cpu_isa::Name(cpu_isa::Usable()), native_kernels::BlasConfig()};
  return machine;
}

std::string MachineJson(const MachineInfo& m) {
  return "{\"cpu\": " + JsonString(m.cpu) + ", \"kernels\": " + JsonString(m.kernels) +
         ", \"blas\": " + JsonString(m.blas) + "}";
}

}  // namespace symx
