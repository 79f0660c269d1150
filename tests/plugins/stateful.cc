// A deliberately stateful plugin (the ABI allows state): it counts its
// transform_obs calls and folds the count into the view it returns, so the
// results depend on every call this instance has served. Shared between
// threads (or jobs), its results would depend on the schedule; each job of
// `symx run` has its own instance, so they must not.
#include <cstdint>

#include "symx/plugin_sdk.h"

class Stateful {
 public:
  static constexpr const char* kName = "stateful";
  static constexpr const char* kDescription = "counts its calls into the view (a test plugin)";
  static constexpr const char* kParams[] = {"step", nullptr};
  static constexpr uint32_t kFlags = 0;

  Stateful(const symx::sdk::Params& params, int, int) : step_(params.GetDouble("step", 0.01)) {}
  void TransformObs(const float* obs, float* out, int64_t rows, int dim) const {
    ++calls_;  // unsynchronised on purpose: an instance belongs to one thread
    for (int64_t i = 0; i < rows * dim; ++i) out[i] = obs[i];
    for (int64_t r = 0; r < rows; ++r) out[r * dim] += static_cast<float>(step_ * ((calls_ + r) % 7) - 3 * step_);
  }
  void TransformAction(const float*, const float* action, float* out, int64_t rows, int, int act_dim) const {
    for (int64_t i = 0; i < rows * act_dim; ++i) out[i] = action[i];
  }

 private:
  double step_;
  mutable int64_t calls_ = 0;
};

SYMX_PLUGIN(Stateful)
