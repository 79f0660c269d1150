// reacher: the task's built-in MJCF (envs/reacher.xml, ReacherModel()).
// State: q0, q1, target x, y (the target's slide joints, qpos 2-3), v0, v1.
#include <mujoco/mujoco.h>

#include "symx/envs/reacher.h"
#include "symx/render/scene_tasks.h"

namespace symx {
namespace {

class ReacherScene : public Scene {
 public:
  ReacherScene()
      : model_(ReacherModel()),
        fingertip_(mj_name2id(model_, mjOBJ_BODY, "fingertip")),
        target_(mj_name2id(model_, mjOBJ_BODY, "target")),
        target_geom_(mj_name2id(model_, mjOBJ_GEOM, "target")) {}

  const std::string& task() const override { return name_; }
  const mjModel* model() const override { return model_; }
  void Pose(const double* state, mjData* d) const override {
    for (int i = 0; i < 4; ++i) d->qpos[i] = state[i];
    mj_kinematics(model_, d);
  }
  std::array<double, 3> Effector(const mjData* d) const override { return Body(d, fingertip_); }
  bool Goal(const mjData* d, std::array<double, 3>* goal) const override {
    *goal = Body(d, target_);
    return true;
  }
  int goal_geom() const override { return target_geom_; }
  // nearly top-down over the 0.6 m arena (x to the right, y up in the picture)
  CameraSpec DefaultCamera() const override { return CameraSpec{90.0, -80.0, 0.95, {0.0, 0.0, 0.0}}; }

 private:
  static std::array<double, 3> Body(const mjData* d, int body) {
    const double* p = d->xpos + 3 * body;
    return {p[0], p[1], p[2]};
  }
  std::string name_ = "reacher";
  const mjModel* model_;
  int fingertip_, target_, target_geom_;
};

}  // namespace

std::unique_ptr<Scene> MakeReacherScene(const Task&) { return std::make_unique<ReacherScene>(); }

}  // namespace symx
