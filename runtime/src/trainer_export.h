// A model file written by symx's trainer (models/src/a2c_export.cc), read
// without LibTorch, so that `symx run` on the trainer's models never loads it
// (LibTorch's start-up alone is ~0.75 s, docs/performance.md).
//
// A file is taken as the trainer's export only if its TorchScript code is,
// byte for byte, the text LibTorch 1.13 writes for the trainer's module (the
// program itself, so the semantics are known: the native engine reproduces it
// bit for bit, tests/native_model_test.cc), its constants are empty, and its
// data.pkl is the module's state as LibTorch pickles it: read by a small
// unpickler that knows only the opcodes and globals such a file uses. Anything
// else is "not an export" (with the reason), and the caller loads the file
// with LibTorch instead. Internal to runtime/; no LibTorch here.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace symx {

struct ExportedTensor {
  char dtype = 'f';  // 'f' float32, 'd' float64
  std::vector<int64_t> shape;
  std::vector<double> values;  // row-major; float32 values are exact in double
};

struct TrainerExport {
  std::map<std::string, ExportedTensor> buffers;  // obs_mean, obs_var, pi_w1 .. vf_b3, log_std
  bool normalize_obs = false;
  double clip_obs = 0, epsilon = 0;
};

// `entries`: a checked TorchScript archive's entries by name below its folder
// (TorchScriptFileProblem). The export, or nullopt with *why set (one line).
std::optional<TrainerExport> ReadTrainerExport(const std::map<std::string, std::string>& entries, std::string* why);

// The code text the trainer's exports carry (for tests and messages).
const std::string& TrainerExportCode();

}  // namespace symx
