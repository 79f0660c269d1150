// The training config's scalar top-level fields, described once
// (config_schema.h): the reader (train_config.cc) and the table of
// docs/models.md (`symx train --schema`). `task:` and its keys, `seeds`,
// `output` and `hyperparameters` (hyperparameters.h) have their own readers.
#pragma once

#include <cstdint>

#include "symx/common/config_schema.h"
#include "train_config.h"

namespace symx {

template <typename Archive>
void VisitTrainFields(Archive& a, TrainConfig& c) {
  a.Field("steps", c.steps, Within<int64_t>(1, int64_t{1} << 40, "a positive number of environment steps per model"),
          "environment steps per model (all its n_envs together)");
  a.Field("ensemble", c.ensemble, Within<int>(1, 10000, "a positive ensemble size"),
          "models trained together, one batched step for all");
  a.Field("threads", c.threads, Within<int>(1, 256, "a thread count from 1 to 256"),
          "worker threads, one ensemble each");
  a.Field("log", c.log, AnyValue(), "write a2c_seedNNN.csv, the training log");
  a.Field("figures", c.figures, AnyValue(), "draw learning_curves.png from the logs (needs log)");
  a.Field("overwrite", c.overwrite, AnyValue(), "replace finished models of the same run key");
  a.Field("eval_episodes", c.eval_episodes, Within<int>(0, 100000, "a number of evaluation episodes >= 0"),
          "episodes of the final deterministic evaluation (the sidecar's numbers)");
  a.Field("numerics", c.numerics, OneOf({"exact", "fast"}, "exact or fast"),
          "the tanh: LibTorch's bits, or Eigen's (<= 5 ulp off; needs the native engine; docs/performance.md)");
}

}  // namespace symx
