// An exact symmetry whose views leave the task's state distribution: turns
// the arm about z until q1 equals angle_deg (default 90), rotating the three
// xyz vectors (and so the goal) with it. The goal box is 0.4 m by 0.26 m, so a
// goal turned by a large angle usually lands outside it: realizable (SetState
// puts the goal anywhere), equivariant and reward-invariant, yet a view the
// task's reset never produces. A test plugin for verify's "in distribution".
#include <cmath>

#include "symx/plugin_sdk.h"

class TurnTo {
 public:
  static constexpr const char* kName = "turn_to";
  static constexpr const char* kDescription = "turns the arm about z until q1 = angle_deg (a test plugin)";
  static constexpr const char* kParams[] = {"angle_deg", nullptr};

  TurnTo(const symx::sdk::Params& params, int, int)
      : target_(params.GetDouble("angle_deg", 90.0) * 3.14159265358979323846 / 180.0) {}

  void TransformObs(const float* obs, float* out, int64_t rows, int dim) const {
    TransformObsWith(obs, obs, out, rows, dim);
  }
  void TransformObsWith(const float* reference, const float* obs, float* out, int64_t rows, int dim) const {
    for (int64_t r = 0; r < rows; ++r) {
      const float* o = obs + r * dim;
      float* m = out + r * dim;
      for (int i = 0; i < dim; ++i) m[i] = o[i];
      const double rot = target_ - reference[r * dim + 9];
      const double c = std::cos(rot), s = std::sin(rot);
      for (int v : {0, 3, 6}) {
        m[v] = static_cast<float>(c * o[v] - s * o[v + 1]);
        m[v + 1] = static_cast<float>(s * o[v] + c * o[v + 1]);
      }
      m[9] = static_cast<float>(o[9] + rot);
    }
  }
  void TransformAction(const float*, const float* action, float* out, int64_t rows, int, int act_dim) const {
    for (int64_t i = 0; i < rows * act_dim; ++i) out[i] = action[i];
  }

 private:
  double target_;
};

SYMX_PLUGIN(TurnTo)
