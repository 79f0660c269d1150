// The instruction sets symx's own vector kernels may use: what this CPU has,
// capped by the environment variable SYMX_CPU_ISA:
//   avx512 (or unset): no cap;  avx2: no AVX-512 code, as on a CPU without it;
//   baseline: no AVX2 either (x86-64's SSE2; the native engines then give way
//   to LibTorch's, which need AVX2 kernels to match).
// Every kernel gives the same bits in each of its forms, so the cap changes
// speed only: it lets one machine run the paths other CPUs take, and the tests
// do (tests/cpu_isa_test.cc). LibTorch's own kernels follow ATEN_CPU_CAPABILITY.
// Header-only: envs/ uses it and links nothing of common/.
#pragma once

#include <cstdlib>
#include <cstring>
#include <string>

namespace symx::cpu_isa {

enum class Level { kBaseline = 0, kAvx2 = 1, kAvx512 = 2 };

// The cap `text` (SYMX_CPU_ISA's value) asks for: kAvx512 (none) for null or
// "". False for any other text than avx512, avx2 or baseline.
inline bool ParseCap(const char* text, Level* cap) {
  if (text == nullptr || *text == '\0' || std::strcmp(text, "avx512") == 0) {
    *cap = Level::kAvx512;
  } else if (std::strcmp(text, "avx2") == 0) {
    *cap = Level::kAvx2;
  } else if (std::strcmp(text, "baseline") == 0) {
    *cap = Level::kBaseline;
  } else {
    return false;
  }
  return true;
}

// Where SYMX_CPU_ISA is set to an unknown value: false, and `message` says so
// ("SYMX_CPU_ISA: expected avx512, avx2 or baseline, got '...'"), for the
// commands and `import symx` to refuse it in one line.
inline bool CapEnvironmentIsKnown(std::string* message) {
  const char* text = std::getenv("SYMX_CPU_ISA");
  Level cap;
  if (text == nullptr || ParseCap(text, &cap)) return true;
  *message = std::string("SYMX_CPU_ISA: expected avx512, avx2 or baseline, got '") + text + "'";
  return false;
}

// The highest level the CPU has (AVX-512 counts with AVX-512F, AVX2 with AVX2;
// kernels that also need FMA check it), capped; read once per binary. An
// unknown SYMX_CPU_ISA caps nothing here: symx's commands and `import symx` refuse it
// first (CapEnvironmentIsKnown).
inline Level Usable() {
  static const Level usable = [] {
    Level cap = Level::kAvx512;
    if (!ParseCap(std::getenv("SYMX_CPU_ISA"), &cap)) cap = Level::kAvx512;
    __builtin_cpu_init();  // also when first asked from a static initialiser
    Level cpu = Level::kBaseline;
    if (__builtin_cpu_supports("avx2")) cpu = Level::kAvx2;
    if (cpu == Level::kAvx2 && __builtin_cpu_supports("avx512f")) cpu = Level::kAvx512;
    return cpu < cap ? cpu : cap;
  }();
  return usable;
}

// "avx512", "avx2" or "baseline": SYMX_CPU_ISA's spelling of a level.
inline const char* Name(Level level) {
  return level == Level::kAvx512 ? "avx512" : level == Level::kAvx2 ? "avx2" : "baseline";
}

inline bool Avx2() { return Usable() >= Level::kAvx2; }
inline bool Avx512() { return Usable() >= Level::kAvx512; }

}  // namespace symx::cpu_isa
