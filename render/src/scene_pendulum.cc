// pendulum: the task's built-in MJCF (envs/pendulum.xml, PendulumModel()).
// State: theta (the hinge's qpos, 0 upright), thetadot. No goal; the
// effector is the rod's tip, 1 m up the rod from the pivot.
#include <mujoco/mujoco.h>

#include "symx/envs/pendulum.h"
#include "symx/render/scene_tasks.h"

namespace symx {
namespace {

class PendulumScene : public Scene {
 public:
  PendulumScene() : model_(PendulumModel()), rod_(mj_name2id(model_, mjOBJ_BODY, "rod")) {}

  const std::string& task() const override { return name_; }
  const mjModel* model() const override { return model_; }
  void Pose(const double* state, mjData* d) const override {
    d->qpos[0] = state[0];
    mj_kinematics(model_, d);
  }
  std::array<double, 3> Effector(const mjData* d) const override {
    const double* p = d->xpos + 3 * rod_;
    const double* r = d->xmat + 9 * rod_;  // the rod runs along its body's z axis
    return {p[0] + r[2], p[1] + r[5], p[2] + r[8]};
  }
  bool Goal(const mjData*, std::array<double, 3>*) const override { return false; }
  int goal_geom() const override { return -1; }
  // from the side, along the hinge axis (y): the rod's whole circle
  CameraSpec DefaultCamera() const override { return CameraSpec{90.0, 0.0, 2.7, {0.0, 0.0, 0.0}}; }
  double TrailRadius() const override { return 0.012; }

 private:
  std::string name_ = "pendulum";
  const mjModel* model_;
  int rod_;
};

}  // namespace

std::unique_ptr<Scene> MakePendulumScene(const Task&) { return std::make_unique<PendulumScene>(); }

}  // namespace symx
