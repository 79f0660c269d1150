// widowx_reach as a Task (task.h): the spec, batches of WidowXReachBatch, and
// what verify needs. Its own config keys: start (fixed | random_base) and
// base_range ([low, high], q1 of random_base starts).
#pragma once

#include <memory>

#include "symx/envs/task.h"
#include "symx/envs/widowx_reach.h"

namespace symx {

class WidowXReachTask : public Task {
 public:
  explicit WidowXReachTask(WidowXReachOptions options = {});
  // From config keys; throws TaskOptionError naming the key.
  static std::shared_ptr<const WidowXReachTask> FromParams(const TaskParams& params);

  const WidowXReachOptions& options() const { return options_; }
  const TaskSpec& spec() const override { return spec_; }
  std::unique_ptr<TaskBatch> MakeBatch(int num_envs) const override;
  TaskParams Options() const override;
  std::string StartLabel() const override { return StartModeName(options_.start); }
  void SampleState(SplitMix64& rng, bool near_bounds, double* state, float* action) const override;
  bool NearBounds(const double* state) const override;
  void StateFromObservation(const float* obs, double* state) const override;
  void OutOfDistribution(const float* obs, bool starts, double* distance) const override;
  std::vector<PluginPreset> Presets() const override;

 private:
  WidowXReachOptions options_;
  TaskSpec spec_;
};

}  // namespace symx
