// What of the machine sets the last bits of symx's numbers: the CPU, the
// instruction set of symx's own kernels (symx/common/cpu_isa.h) and the BLAS
// with the kernels it picked for this CPU (OpenBLAS's differ in their order of
// accumulation: docs/performance.md). summary.json's provenance and the
// trainer's sidecars record it, so that a result from another machine that
// differs in its last digits says why.
#pragma once

#include <string>

namespace symx {

struct MachineInfo {
  std::string cpu;      // /proc/cpuinfo's first "model name" ("" where there is none)
  std::string kernels;  // "avx512", "avx2" or "baseline"
  std::string blas;     // native_kernels::BlasConfig() ("" where the BLAS says nothing)
};

// Read once per process (safe from any thread: the trainer's ensembles ask side by side).
MachineInfo ThisMachine();

// {"cpu": "...", "kernels": "...", "blas": "..."} on one line
std::string MachineJson(const MachineInfo& m);

}  // namespace symx
