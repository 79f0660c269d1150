// The errors both engines of ActorCriticModel raise alike (model.cc for the
// native engine, torchscript_model.cc for LibTorch's): one line, "path: what".
// Internal to runtime/; no LibTorch here.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>

#include "symx/runtime/model.h"

namespace symx {

[[noreturn]] inline void FailModel(const std::string& path, const std::string& what) {
  throw ModelError(path + ": " + what);
}

// NaN or Inf in an output is the model's error (a plain loop: far cheaper
// than a tensor reduction on these small outputs).
inline void CheckFiniteOutputs(const std::string& path, const char* name, const float* values, int64_t n) {
  for (int64_t i = 0; i < n; ++i) {
    if (!std::isfinite(values[i])) FailModel(path, std::string(name) + "() returned NaN or Inf");
  }
}

}  // namespace symx
