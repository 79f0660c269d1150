// The `symx train` config (schema in docs/models.md) and its reader.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "symx/envs/task.h"
#include "symx/models/a2c.h"

namespace symx {

struct TrainConfig {
  std::string file;
  std::shared_ptr<const Task> task;  // `task:` and its own keys (runtime/task_config.h)
  std::vector<uint64_t> seeds;
  int64_t steps = 3000000;
  int ensemble = 50;
  int threads = 2;
  std::string output;  // resolved
  bool log = true;
  bool figures = true;  // learning_curves.png from the logs (needs log)
  int eval_episodes = 100;
  bool overwrite = false;
  std::string numerics = "exact";  // the tanh of the native kernels: "exact" (LibTorch's) or "fast" (Eigen's)
  A2CHyperParams hp;

  // numerics: fast (the schema has checked the word)
  bool FastTanh() const { return numerics == "fast"; }
};

// Reads and checks the config at `path`. Throws on bad input with one message
// naming the file, line and key and what was expected.
TrainConfig ParseConfig(const std::string& path);

}  // namespace symx
