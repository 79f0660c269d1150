// The paper's reflection about the xz-plane, as a plugin: negates chosen
// observation indices, and chosen action indices on the way back.
// Both index lists are required: the layout is the task's. widowx_reach's
// presets (envs/src/widowx_task.cc) hold the paper's: observation 1, 4, 7 (the
// y of the three vectors) and 9 (q1), action 0 (`preset: reflection`); the
// full mirror adds observation 13 and action 4 (q5).
#include <vector>

#include "symx/plugin_sdk.h"

namespace {

class Reflection {
 public:
  static constexpr const char* kName = "reflection";
  static constexpr const char* kDescription =
      "negates observation indices (obs_negate) and, on the way back, action indices "
      "(action_negate)";
  static constexpr const char* kParams[] = {"obs_negate", "action_negate", nullptr};
  static constexpr uint32_t kFlags = SYMX_PLUGIN_INVOLUTION;

  Reflection(const symx::sdk::Params& params, int obs_dim, int act_dim)
      : obs_sign_(obs_dim, 1.0f), act_sign_(act_dim, 1.0f) {
    const std::vector<int> obs = params.RequireInts("obs_negate");
    const std::vector<int> act = params.RequireInts("action_negate");
    symx::sdk::CheckIndices("obs_negate", obs, obs_dim);
    symx::sdk::CheckIndices("action_negate", act, act_dim);
    for (int i : obs) obs_sign_[i] = -1.0f;
    for (int i : act) act_sign_[i] = -1.0f;
  }

  void TransformObs(const float* obs, float* out, int64_t rows, int dim) const {
    Negate(obs, out, rows, dim, obs_sign_);
  }
  void TransformAction(const float*, const float* action, float* out, int64_t rows, int,
                       int act_dim) const {
    Negate(action, out, rows, act_dim, act_sign_);
  }

 private:
  static void Negate(const float* in, float* out, int64_t rows, int dim,
                     const std::vector<float>& sign) {
    for (int64_t r = 0; r < rows; ++r) {
      for (int i = 0; i < dim; ++i) out[r * dim + i] = sign[i] * in[r * dim + i];
    }
  }
  std::vector<float> obs_sign_, act_sign_;
};

}  // namespace

SYMX_PLUGIN(Reflection)
