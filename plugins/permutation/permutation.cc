// The most common kind of symmetry, given entirely as data: a signed
// permutation of the observation, and one of the action on the way back.
//   out_obs[i]    = obs_signs[i]    * obs[obs_permutation[i]]
//   out_action[i] = action_signs[i] * action[action_permutation[i]]
// Omitted lists mean the identity permutation and all-plus signs, so the
// paper's reflection is {obs_signs: [1,-1,1,1,-1,1,1,-1,1,-1,1,1,1,1,1],
// action_signs: [-1,1,1,1,1,1]}.
#include <string>
#include <vector>

#include "symx/plugin_sdk.h"

namespace {

class SignedPermutation {
 public:
  SignedPermutation() = default;
  SignedPermutation(const symx::sdk::Params& params, const std::string& perm_key,
                    const std::string& sign_key, int dim) {
    for (int i = 0; i < dim; ++i) perm_.push_back(i);
    perm_ = params.GetInts(perm_key, perm_);
    if (static_cast<int>(perm_.size()) != dim) {
      throw symx::sdk::ParamError("parameter '" + perm_key + "': expected " + std::to_string(dim) +
                                  " indices, got " + std::to_string(perm_.size()));
    }
    symx::sdk::CheckIndices(perm_key, perm_, dim);  // in range and each once: a bijection
    sign_ = params.GetDoubles(sign_key, std::vector<double>(dim, 1.0));
    if (static_cast<int>(sign_.size()) != dim) {
      throw symx::sdk::ParamError("parameter '" + sign_key + "': expected " + std::to_string(dim) +
                                  " signs, got " + std::to_string(sign_.size()));
    }
    for (double s : sign_) {
      if (s != 1.0 && s != -1.0) {
        throw symx::sdk::ParamError("parameter '" + sign_key + "': signs must be 1 or -1");
      }
    }
  }
  void Apply(const float* in, float* out, int64_t rows, int dim) const {
    for (int64_t r = 0; r < rows; ++r) {
      for (int i = 0; i < dim; ++i) {
        out[r * dim + i] = static_cast<float>(sign_[i]) * in[r * dim + perm_[i]];
      }
    }
  }

 private:
  std::vector<int> perm_;
  std::vector<double> sign_;
};

class Permutation {
 public:
  static constexpr const char* kName = "permutation";
  static constexpr const char* kDescription =
      "signed permutation of observation and action indices, given as data";
  static constexpr const char* kParams[] = {"obs_permutation", "obs_signs", "action_permutation",
                                            "action_signs", nullptr};

  Permutation(const symx::sdk::Params& params, int obs_dim, int act_dim)
      : obs_(params, "obs_permutation", "obs_signs", obs_dim),
        act_(params, "action_permutation", "action_signs", act_dim) {}

  void TransformObs(const float* obs, float* out, int64_t rows, int dim) const {
    obs_.Apply(obs, out, rows, dim);
  }
  void TransformAction(const float*, const float* action, float* out, int64_t rows, int,
                       int act_dim) const {
    act_.Apply(action, out, rows, act_dim);
  }

 private:
  SignedPermutation obs_, act_;
};

}  // namespace

SYMX_PLUGIN(Permutation)
