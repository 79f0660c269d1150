#include "symx/render/scene.h"

#include "symx/render/scene_tasks.h"

namespace symx {

std::unique_ptr<Scene> SceneFor(const Task& task) {
  const std::string& name = task.spec().name;
  if (name == "widowx_reach") return MakeWidowXScene(task);
  if (name == "reacher") return MakeReacherScene(task);
  if (name == "pendulum") return MakePendulumScene(task);
  if (name == "point_mass") return MakePointMassScene(task);
  throw RenderError("task '" + name + "' has no scene to render (render/src/scene_*.cc: widowx_reach, reacher, pendulum, point_mass)");
}

}  // namespace symx
