// The run config's scalar fields, each described once (config_schema.h): the
// description drives the reader (run_config.cc), the resolved config's writer,
// the job fingerprint (run_plan.cc: the env fields only, since statistics,
// threads and figures change no episode) and the tables of docs/configs.md
// (`symx run --schema`). Sections with structure of their own (the task,
// models, plugins, policies) keep their own readers beside these.
#pragma once

#include <limits>

#include "symx/common/config_schema.h"
#include "symx/runtime/run_config.h"

namespace symx {

constexpr int kIntMax = std::numeric_limits<int>::max();

// env: beside the task section. The limits on work (kMaxEpisodes, kMaxBatch)
// are checked after reading, with an estimate of the memory they would need.
template <typename Archive>
void VisitEnvFields(Archive& a, EnvConfig& e) {
  a.Field("episodes", e.episodes, Within<int>(1, kIntMax, "at least 1 episode (at most 1000000 per job)"),
          "episodes per model and policy");
  a.Field("seed", e.seed, AnyValue{"any unsigned 64-bit integer"},
          "episode k uses stream (seed, k) under every policy: paired comparisons");
  a.Field("batch", e.batch, Within<int>(0, kIntMax, "0 (all episodes at once) or a positive batch size"),
          "episodes stepped in lockstep, at most 100000 at once");
}

template <typename Archive>
void VisitStatisticsFields(Archive& a, stats::BootstrapOptions& s) {
  a.Field("resamples", s.resamples, Within<int>(1, kMaxResamples, "1 to 100000 bootstrap resamples"),
          "bootstrap resamples of the summary's intervals");
  a.Field("seed", s.seed, AnyValue{"any unsigned 64-bit integer"}, "the bootstrap's seed");
  a.Field("confidence", s.confidence, Between<double>(0.0, 1.0, "a confidence level between 0 and 1 (e.g. 0.95)"),
          "level of the percentile intervals");
}

// the top level's scalars (baseline and output are checked against the policies and the file system)
template <typename Archive>
void VisitRunFields(Archive& a, RunConfig& c) {
  a.Field("threads", c.threads, Within<int>(1, kMaxThreads, "1 to 256 worker threads"),
          "worker threads (jobs = model x policy), like -j");
  a.Field("figures", c.figures, AnyValue(), "draw fig2..fig5 PNGs with matplotlib after the run");
  a.Field("numerics", c.numerics, OneOf({"exact", "fast"}, "exact or fast"),
          "the native engine's tanh: LibTorch's bits, or Eigen's (<= 5 ulp off, ~2x faster; docs/performance.md)");
}

}  // namespace symx
