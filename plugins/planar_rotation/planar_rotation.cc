// A rotation of the plane about the base axis, as a plugin: every (x, y)
// pair of observation indices in `pairs` is rotated by one angle, either
// -atan2(obs[y], obs[x]) of the indices in `angle_from` (a state-dependent
// rotation that turns that vector onto +x) or the fixed `angle_deg`. Unlike
// `rotation`, which rotates xyz vectors and shifts an angle entry, an angle
// here enters as its (cos, sin) pair, which rotates like a vector (angle
// addition). The reacher's presets (envs/src/reacher.cc): pairs 0 2, 4 5, 8 9
// (cos/sin q0, the target, fingertip - target), angle_from 0 2 (by -q0, the
// paper's rotation) or 4 5 (by the target's azimuth). Actions (joint torques)
// are unchanged: a rotation about the base axis leaves them as they are.
#include <cmath>
#include <string>
#include <vector>

#include "symx/plugin_sdk.h"

namespace {

constexpr double kPi = 3.14159265358979323846;

class PlanarRotation {
 public:
  static constexpr const char* kName = "planar_rotation";
  static constexpr const char* kDescription =
      "rotates (x, y) index pairs (pairs) in the plane by -atan2(obs[y], obs[x]) of angle_from, "
      "or by a fixed angle_deg; actions unchanged";
  static constexpr const char* kParams[] = {"pairs", "angle_from", "angle_deg", nullptr};

  PlanarRotation(const symx::sdk::Params& params, int obs_dim, int)
      : pairs_(params.RequireInts("pairs")), fixed_(params.Has("angle_deg")) {
    if (pairs_.empty() || pairs_.size() % 2 != 0) {
      throw symx::sdk::ParamError("parameter 'pairs': expected a flat list of x, y index pairs "
                                  "(an even count, at least 2), got " + std::to_string(pairs_.size()) +
                                  " indices");
    }
    symx::sdk::CheckIndices("pairs", pairs_, obs_dim);
    if (fixed_ == params.Has("angle_from")) {
      throw symx::sdk::ParamError("parameters 'angle_from' and 'angle_deg': give exactly one "
                                  "(angle_from: [x, y] rotates by -atan2(obs[y], obs[x]); angle_deg: a fixed angle)");
    }
    if (fixed_) {
      phi_ = params.GetDouble("angle_deg", 0.0) * kPi / 180.0;
      if (!std::isfinite(phi_)) throw symx::sdk::ParamError("parameter 'angle_deg': not finite");
    } else {
      const std::vector<int> from = params.RequireInts("angle_from");
      if (from.size() != 2) {
        throw symx::sdk::ParamError("parameter 'angle_from': expected two indices [x, y], got " +
                                    std::to_string(from.size()));
      }
      symx::sdk::CheckIndices("angle_from", from, obs_dim);
      from_x_ = from[0];
      from_y_ = from[1];
    }
  }

  void TransformObs(const float* obs, float* out, int64_t rows, int dim) const {
    TransformObsWith(obs, obs, out, rows, dim);
  }

  // the rotation chosen for `reference` (by its angle_from vector, or the
  // fixed angle) applied to `obs`
  void TransformObsWith(const float* reference, const float* obs, float* out, int64_t rows,
                        int dim) const {
    for (int64_t r = 0; r < rows; ++r) {
      const float* o = obs + r * dim;
      float* m = out + r * dim;
      double c = std::cos(phi_), s = std::sin(phi_);
      if (!fixed_) {
        const double x = reference[r * dim + from_x_], y = reference[r * dim + from_y_];
        const double a = -std::atan2(y, x);
        c = std::cos(a);
        s = std::sin(a);
      }
      for (int i = 0; i < dim; ++i) m[i] = o[i];
      for (size_t k = 0; k < pairs_.size(); k += 2) {
        const double x = o[pairs_[k]], y = o[pairs_[k + 1]];
        m[pairs_[k]] = static_cast<float>(c * x - s * y);
        m[pairs_[k + 1]] = static_cast<float>(s * x + c * y);
      }
    }
  }

  void TransformAction(const float*, const float* action, float* out, int64_t rows, int,
                       int act_dim) const {
    for (int64_t i = 0; i < rows * act_dim; ++i) out[i] = action[i];
  }

 private:
  std::vector<int> pairs_;
  bool fixed_;
  double phi_ = 0.0;
  int from_x_ = 0, from_y_ = 0;
};

}  // namespace

SYMX_PLUGIN(PlanarRotation)
