// A third-party symmetry plugin, built outside the symx tree against the
// installed SDK (see README "Write your own symmetry").
//
// The wrist roll q5 (obs 13) never moves the end effector, so every q5 is as
// good as 0: this transform shows the critic the same state with the wrist
// rolled back to 0. It depends on the state (it subtracts the state's own
// q5), so it also says how to apply "the transform chosen for a reference
// observation" to another observation, which `symx verify` uses.
#include <symx/plugin_sdk.h>

#include <vector>

class WristRoll {
 public:
  static constexpr const char* kName = "wrist_roll";  // the library is libsymx_wrist_roll.so
  static constexpr const char* kDescription = "rolls the wrist (obs[index]) back to 0";
  static constexpr const char* kParams[] = {"index", nullptr};

  WristRoll(const symx::sdk::Params& params, int obs_dim, int /*act_dim*/)
      : index_(params.GetInt("index", 13)) {
    symx::sdk::CheckIndices("index", {index_}, obs_dim);  // throws a clear message
  }

  // o -> o with the wrist at 0
  void TransformObs(const float* obs, float* out, int64_t rows, int dim) const {
    TransformObsWith(obs, obs, out, rows, dim);
  }

  // the roll that brings reference[r]'s wrist to 0, applied to obs[r]
  void TransformObsWith(const float* reference, const float* obs, float* out, int64_t rows,
                        int dim) const {
    for (int64_t r = 0; r < rows; ++r) {
      for (int i = 0; i < dim; ++i) out[r * dim + i] = obs[r * dim + i];
      out[r * dim + index_] = obs[r * dim + index_] - reference[r * dim + index_];
    }
  }

  // joint deltas are the same in both views
  void TransformAction(const float* /*obs*/, const float* action, float* out, int64_t rows,
                       int /*obs_dim*/, int act_dim) const {
    for (int64_t i = 0; i < rows * act_dim; ++i) out[i] = action[i];
  }

 private:
  int index_;
};

SYMX_PLUGIN(WristRoll)
