// The paper's rotation about z, as a plugin. vectors (start indices of xyz
// vectors) and angle_index are required: the layout is the task's
// (widowx_reach's `preset: rotation`: vectors 0 3 6, angle_index 9). By
// default the angle is the state's own base angle: theta = obs[angle_index] (q1), every xyz vector is
// rotated by -theta and q1 becomes 0. With angle_deg the rotation is by a
// fixed angle phi instead (vectors rotated by phi, q1 -> wrap(q1 + phi)), so
// one library yields several alternatives (90, 180, 270 degrees...). Actions
// are joint deltas, which a rotation about the base axis leaves unchanged.
#include <cmath>
#include <vector>

#include "symx/plugin_sdk.h"

namespace {

constexpr double kPi = 3.14159265358979323846;

// wraps an angle into [-pi, pi)
double Wrap(double a) { return a - 2.0 * kPi * std::floor((a + kPi) / (2.0 * kPi)); }

class Rotation {
 public:
  static constexpr const char* kName = "rotation";
  static constexpr const char* kDescription =
      "rotates xyz vectors (vectors: start indices) about z by -obs[angle_index] and zeroes it, "
      "or by a fixed angle_deg";
  static constexpr const char* kParams[] = {"vectors", "angle_index", "angle_deg", nullptr};

  Rotation(const symx::sdk::Params& params, int obs_dim, int)
      : vectors_(params.RequireInts("vectors")),
        angle_index_(params.RequireInt("angle_index")),
        fixed_(params.Has("angle_deg")),
        phi_(params.GetDouble("angle_deg", 0.0) * kPi / 180.0) {
    symx::sdk::CheckIndices("angle_index", {angle_index_}, obs_dim);
    std::vector<int> touched;
    for (int v : vectors_) {
      if (v < 0 || v + 2 >= obs_dim) {
        throw symx::sdk::ParamError("parameter 'vectors': xyz vector at " + std::to_string(v) +
                                    " does not fit in dimension " + std::to_string(obs_dim));
      }
      touched.insert(touched.end(), {v, v + 1, v + 2});
    }
    touched.push_back(angle_index_);
    symx::sdk::CheckIndices("vectors/angle_index (overlapping)", touched, obs_dim);
    if (!std::isfinite(phi_)) throw symx::sdk::ParamError("parameter 'angle_deg': not finite");
  }

  void TransformObs(const float* obs, float* out, int64_t rows, int dim) const {
    TransformObsWith(obs, obs, out, rows, dim);
  }

  // the rotation chosen for `reference` (by its q1, or the fixed angle) applied to `obs`
  void TransformObsWith(const float* reference, const float* obs, float* out, int64_t rows,
                        int dim) const {
    for (int64_t r = 0; r < rows; ++r) {
      const float* o = obs + r * dim;
      float* m = out + r * dim;
      for (int i = 0; i < dim; ++i) m[i] = o[i];
      const double rot = fixed_ ? phi_ : -static_cast<double>(reference[r * dim + angle_index_]);
      const double c = std::cos(rot), s = std::sin(rot);
      for (int v : vectors_) {
        const double x = o[v], y = o[v + 1];
        m[v] = static_cast<float>(c * x - s * y);
        m[v + 1] = static_cast<float>(s * x + c * y);
      }
      // the base angle turns with the arm: q1 + rot (exactly 0 for the state's own q1)
      const double q1 = fixed_ ? Wrap(o[angle_index_] + rot) : o[angle_index_] + rot;
      m[angle_index_] = static_cast<float>(q1);
    }
  }

  void TransformAction(const float*, const float* action, float* out, int64_t rows, int,
                       int act_dim) const {
    for (int64_t i = 0; i < rows * act_dim; ++i) out[i] = action[i];
  }

 private:
  std::vector<int> vectors_;
  int angle_index_;
  bool fixed_;
  double phi_;
};

}  // namespace

SYMX_PLUGIN(Rotation)
