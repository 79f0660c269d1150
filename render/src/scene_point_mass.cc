// point_mass has no MJCF (the task is analytic): this small scene is made for
// the renderer. The arena [-1, 1]^2 as a floor with a border, the point and
// the goal as mocap spheres (the goal's radius is the success radius).
// State: p x, p y, g x, g y.
#include <mujoco/mujoco.h>

#include "symx/envs/mujoco_handlers.h"
#include "symx/envs/point_mass.h"
#include "symx/render/scene_tasks.h"

namespace symx {
namespace {

constexpr const char* kSceneXml = R"(<mujoco model="point_mass">
  <worldbody>
    <light pos="0 0 3" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="1.1 1.1 0.1" rgba="0.9 0.9 0.9 1"/>
    <geom type="box" pos="0 -1.02 0.02" size="1.04 0.02 0.02" rgba="0.5 0.5 0.55 1"/>
    <geom type="box" pos="0 1.02 0.02" size="1.04 0.02 0.02" rgba="0.5 0.5 0.55 1"/>
    <geom type="box" pos="-1.02 0 0.02" size="0.02 1.0 0.02" rgba="0.5 0.5 0.55 1"/>
    <geom type="box" pos="1.02 0 0.02" size="0.02 1.0 0.02" rgba="0.5 0.5 0.55 1"/>
    <body name="point" mocap="true" pos="0 0 0.03">
      <geom name="point" type="sphere" size="0.03" rgba="0.2 0.3 0.9 1" contype="0" conaffinity="0"/>
    </body>
    <body name="goal" mocap="true" pos="0 0 0.03">
      <geom name="goal" type="sphere" size="0.05" rgba="0.1 0.8 0.1 1" contype="0" conaffinity="0"/>
    </body>
  </worldbody>
</mujoco>
)";
constexpr double kHeight = 0.03;  // the spheres' centres above the floor

class PointMassScene : public Scene {
 public:
  PointMassScene()
      : model_(LoadBuiltinMjcf("point_mass_scene.xml", kSceneXml)),
        point_(model_->body_mocapid[mj_name2id(model_, mjOBJ_BODY, "point")]),
        goal_(model_->body_mocapid[mj_name2id(model_, mjOBJ_BODY, "goal")]),
        goal_geom_(mj_name2id(model_, mjOBJ_GEOM, "goal")) {}
  ~PointMassScene() override { mj_deleteModel(model_); }
  PointMassScene(const PointMassScene&) = delete;
  PointMassScene& operator=(const PointMassScene&) = delete;

  const std::string& task() const override { return name_; }
  const mjModel* model() const override { return model_; }
  void Pose(const double* state, mjData* d) const override {
    const double at[2][3] = {{state[0], state[1], kHeight}, {state[2], state[3], kHeight}};
    for (int k = 0; k < 3; ++k) {
      d->mocap_pos[3 * point_ + k] = at[0][k];
      d->mocap_pos[3 * goal_ + k] = at[1][k];
    }
    mj_kinematics(model_, d);
  }
  std::array<double, 3> Effector(const mjData* d) const override { return Mocap(d, point_); }
  bool Goal(const mjData* d, std::array<double, 3>* goal) const override {
    *goal = Mocap(d, goal_);
    return true;
  }
  int goal_geom() const override { return goal_geom_; }
  // nearly top-down over the 2 m arena
  CameraSpec DefaultCamera() const override { return CameraSpec{90.0, -80.0, 2.8, {0.0, 0.0, 0.0}}; }
  double TrailRadius() const override { return 0.012; }

 private:
  static std::array<double, 3> Mocap(const mjData* d, int mocap) {
    const double* p = d->mocap_pos + 3 * mocap;
    return {p[0], p[1], p[2]};
  }
  std::string name_ = "point_mass";
  mjModel* model_;
  int point_, goal_, goal_geom_;
};

}  // namespace

std::unique_ptr<Scene> MakePointMassScene(const Task&) { return std::make_unique<PointMassScene>(); }

}  // namespace symx
