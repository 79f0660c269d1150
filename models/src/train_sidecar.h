// The JSON sidecar of a trained model (a2c_seedNNN.json) and the resume key
// it carries (fields in docs/models.md).
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

#include "symx/common/machine.h"

#include "train_config.h"

namespace symx {

// a2c_seedNNN: the name of a seed's files without extension
std::string ModelStem(uint64_t seed);

// What must match for an existing model to count as done (resume): a hash of
// the settings that change what a seed trains into; `steps` per model.
std::string RunKey(const TrainConfig& c, int64_t steps);

// Whether the sidecar `json` records a model trained with `run_key`: its
// top-level "run_key" field, read by a strict JSON reader (a truncated or
// hand-edited file does not count, and neither does the key elsewhere).
bool SidecarHasRunKey(const std::filesystem::path& json, const std::string& run_key);

// One trained model's results, as the sidecar reports them.
struct SidecarResults {
  uint64_t seed = 0;
  int64_t steps = 0;  // per model
  size_t episodes = 0;
  double train_success = 0.0, train_return = 0.0;  // last kLogWindow training episodes
  double eval_success = 0.0, eval_return = 0.0;
  int ensemble_size = 0;
  double ensemble_wall_time_s = 0.0;
  std::string engine;   // "native", or "libtorch (why)": A2CEnsemble::engine()
  MachineInfo machine;  // where it was trained (symx/common/machine.h)
};

// The sidecar's text.
std::string SidecarJson(const TrainConfig& c, const std::string& run_key, const SidecarResults& r);

}  // namespace symx
