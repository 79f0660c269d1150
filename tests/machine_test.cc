// ThisMachine (symx/common/machine.h): what summary.json and the sidecars
// record of the machine. OpenBLAS's openblas_get_config() writes one static
// buffer, and two ensembles asking at once tore it (mpi_train's resumed
// sidecars differed); every thread must read the same text.
#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "symx/common/cpu_isa.h"
#include "symx/common/machine.h"
#include "symx/common/native_kernels.h"

namespace symx {
namespace {

TEST(Machine, EveryThreadReadsTheSameWholeText) {
  std::vector<MachineInfo> seen(8 * 200);
  std::vector<std::thread> threads;
  for (int t = 0; t < 8; ++t) {
    threads.emplace_back([&seen, t] {
      for (int i = 0; i < 200; ++i) seen[t * 200 + i] = ThisMachine();
    });
  }
  for (std::thread& t : threads) t.join();
  const MachineInfo first = ThisMachine();
  for (const MachineInfo& m : seen) {
    ASSERT_EQ(m.cpu, first.cpu);
    ASSERT_EQ(m.kernels, first.kernels);
    ASSERT_EQ(m.blas, first.blas);
  }
  // OpenBLAS (scripts/setup.sh installs it) names itself, once, and the kernels it picked
  EXPECT_EQ(first.blas.rfind("OpenBLAS 0.3", 0), 0u) << first.blas;
  EXPECT_EQ(first.blas.find("OpenBLAS", 1), std::string::npos) << first.blas;
  EXPECT_EQ(first.blas, native_kernels::BlasConfig());
  EXPECT_EQ(first.kernels, cpu_isa::Name(cpu_isa::Usable()));
  std::ifstream cpuinfo("/proc/cpuinfo");
  std::string line, model;
  while (model.empty() && std::getline(cpuinfo, line)) {
    if (line.rfind("model name", 0) == 0) model = line.substr(line.find_first_not_of(" \t", line.find(':') + 1));
  }
  EXPECT_EQ(first.cpu, model);
  EXPECT_EQ(MachineJson(first), "{\"cpu\": \"" + model + "\", \"kernels\": \"" + first.kernels +
                                    "\", \"blas\": \"" + first.blas + "\"}");
}

}  // namespace
}  // namespace symx
