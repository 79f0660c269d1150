// widowx_reach: the task's own MJCF (envs/widowx.xml or the config's
// mjcf_path). State: q1..q5, goal xyz; the goal is a mocap body.
#include <mujoco/mujoco.h>

#include "symx/envs/widowx_task.h"
#include "symx/render/scene_tasks.h"

namespace symx {
namespace {

class WidowXScene : public Scene {
 public:
  explicit WidowXScene(const WidowXReachOptions& options)
      : widowx_(WidowXModel::Load(options.mjcf_path)),
        goal_geom_(mj_name2id(widowx_->model(), mjOBJ_GEOM, "goal")) {}

  const std::string& task() const override { return name_; }
  const mjModel* model() const override { return widowx_->model(); }
  void Pose(const double* state, mjData* d) const override {
    for (int j = 0; j < kNumJoints; ++j) d->qpos[widowx_->qpos_address()[j]] = state[j];
    for (int k = 0; k < 3; ++k) d->mocap_pos[3 * widowx_->goal_mocap() + k] = state[kNumJoints + k];
    mj_kinematics(model(), d);
  }
  std::array<double, 3> Effector(const mjData* d) const override {
    const double* p = d->site_xpos + 3 * widowx_->ee_site();
    return {p[0], p[1], p[2]};
  }
  bool Goal(const mjData* d, std::array<double, 3>* goal) const override {
    for (int k = 0; k < 3; ++k) (*goal)[k] = d->mocap_pos[3 * widowx_->goal_mocap() + k];
    return true;
  }
  int goal_geom() const override { return goal_geom_; }
  // from the arm's front-left, a little above: the whole goal box and the arm
  CameraSpec DefaultCamera() const override { return CameraSpec{200.0, -35.0, 0.8, {0.05, 0.0, 0.2}}; }

 private:
  std::string name_ = "widowx_reach";
  std::shared_ptr<const WidowXModel> widowx_;
  int goal_geom_;
};

}  // namespace

std::unique_ptr<Scene> MakeWidowXScene(const Task& task) {
  const auto& widowx = dynamic_cast<const WidowXReachTask&>(task);
  return std::make_unique<WidowXScene>(widowx.options());
}

}  // namespace symx
