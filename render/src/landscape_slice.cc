// The goal slice of each task with a goal (landscape.h): where the goals lie
// and the state the rest of the task stays in.
#include <cmath>
#include <cstdio>

#include "symx/envs/point_mass.h"
#include "symx/envs/reacher.h"
#include "symx/envs/widowx_spec.h"
#include "symx/render/landscape.h"

namespace symx {
namespace {

std::string Metres(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", v);
  return buf;
}

void NoHeight(const std::string& task, const std::optional<double>& z) {
  if (z) throw ConfigError("--z: task '" + task + "' has its goals in a plane; --z is for widowx_reach only");
}

}  // namespace

GoalSlice GoalSliceOf(const Task& task, const std::optional<double>& z) {
  const std::string& name = task.spec().name;
  GoalSlice s;
  s.x_label = "goal x (m)";
  s.y_label = "goal y (m)";
  if (name == "widowx_reach") {
    const double height = z ? *z : 0.5 * (kGoalLow[2] + kGoalHigh[2]);
    if (!(height >= kGoalLow[2] && height <= kGoalHigh[2])) {
      throw ConfigError("--z " + Metres(height) + ": expected " + Metres(kGoalLow[2]) + ".." + Metres(kGoalHigh[2]) +
                        " (the height range of widowx_reach's goal box, m)");
    }
    s.x_low = kGoalLow[0];
    s.x_high = kGoalHigh[0];
    s.y_low = kGoalLow[1];
    s.y_high = kGoalHigh[1];
    s.z = height;
    s.fixed = "z = " + Metres(height) + " m, arm at its start pose";
    s.state = [height](double x, double y, double* state) {
      for (int j = 0; j < kNumJoints; ++j) state[j] = kStartPose[j];
      state[kNumJoints] = x;
      state[kNumJoints + 1] = y;
      state[kNumJoints + 2] = height;
      return true;
    };
  } else if (name == "reacher") {
    NoHeight(name, z);
    s.x_label = "target x (m)";
    s.y_label = "target y (m)";
    s.x_low = s.y_low = -kReacherTargetRadius;
    s.x_high = s.y_high = kReacherTargetRadius;
    s.fixed = "targets in the disk r < " + Metres(kReacherTargetRadius) + " m, arm at q = 0, at rest";
    s.state = [](double x, double y, double* state) {
      const double st[6] = {0.0, 0.0, x, y, 0.0, 0.0};
      for (int i = 0; i < 6; ++i) state[i] = st[i];
      return std::hypot(x, y) < kReacherTargetRadius;
    };
  } else if (name == "point_mass") {
    NoHeight(name, z);
    s.x_low = s.y_low = -kPointMassGoalBox;
    s.x_high = s.y_high = kPointMassGoalBox;
    s.fixed = "the point at the centre";
    s.state = [](double x, double y, double* state) {
      const double st[4] = {0.0, 0.0, x, y};
      for (int i = 0; i < 4; ++i) state[i] = st[i];
      return true;
    };
  } else {
    throw ConfigError("task '" + name + "' has no goal to sweep: symx landscape draws widowx_reach, reacher and point_mass");
  }
  return s;
}

}  // namespace symx
