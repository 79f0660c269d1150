// An action map that mixes components and reads the observation (the docs
// allow state-dependent maps): action for T(obs) -> a[i] - w * a[i+1 mod n],
// w = obs[weight_index]. The view adds `shift` to obs[shift_index], so a
// critic rising in that index prefers it. Not a symmetry of anything: the
// policy tests use it to check clipping in the view's frame.
#include <cstdint>

#include "symx/plugin_sdk.h"

class Mixer {
 public:
  static constexpr const char* kName = "mixer";
  static constexpr const char* kDescription = "mixes action components by an observation entry (a test plugin)";
  static constexpr const char* kParams[] = {"weight_index", "shift_index", "shift", nullptr};
  static constexpr uint32_t kFlags = 0;

  Mixer(const symx::sdk::Params& params, int obs_dim, int)
      : weight_index_(params.GetInt("weight_index", 2)),
        shift_index_(params.GetInt("shift_index", 0)),
        shift_(static_cast<float>(params.GetDouble("shift", 1.0))) {
    symx::sdk::CheckIndices("weight_index", {weight_index_}, obs_dim);
    symx::sdk::CheckIndices("shift_index", {shift_index_}, obs_dim);
  }
  void TransformObs(const float* obs, float* out, int64_t rows, int dim) const {
    for (int64_t i = 0; i < rows * dim; ++i) out[i] = obs[i];
    for (int64_t r = 0; r < rows; ++r) out[r * dim + shift_index_] += shift_;
  }
  void TransformAction(const float* obs, const float* action, float* out, int64_t rows, int obs_dim,
                       int act_dim) const {
    for (int64_t r = 0; r < rows; ++r) {
      const float w = obs[r * obs_dim + weight_index_];
      const float* a = action + r * act_dim;
      for (int i = 0; i < act_dim; ++i) out[r * act_dim + i] = a[i] - w * a[(i + 1) % act_dim];
    }
  }

 private:
  int weight_index_, shift_index_;
  float shift_;
};

SYMX_PLUGIN(Mixer)
