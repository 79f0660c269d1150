// What the renderer needs of a task, one small adapter per task
// (render/src/scene_*.cc): the compiled MuJoCo model, how a slot's state
// vector (TaskBatch::GetState, spec().state_blocks) poses it, the bodies that
// carry the goal and the end effector (for the trail, the caption's distance
// and the ghost), and a default camera that shows the task's workspace.
// point_mass has no MJCF of its own: its scene is a small generated one.
#pragma once

#include <array>
#include <memory>
#include <stdexcept>
#include <string>

#include "symx/envs/task.h"

struct mjModel_;
struct mjData_;

namespace symx {

class RenderError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct CameraSpec {
  double azimuth = 200.0;   // degrees (180: looking along -x)
  double elevation = -35.0; // degrees (negative: looking down)
  double distance = 0.8;    // m from the look-at point
  std::array<double, 3> lookat = {0.05, 0.0, 0.2};
};

class Scene {
 public:
  virtual ~Scene() = default;
  // the task's name, for messages
  virtual const std::string& task() const = 0;
  // The compiled model, alive as long as the scene (the renderer copies it).
  virtual const mjModel_* model() const = 0;
  // Writes a state vector into d (qpos, mocap) and runs mj_kinematics.
  virtual void Pose(const double* state, mjData_* d) const = 0;
  // After Pose: the end effector (fingertip, rod tip, point) in the world.
  virtual std::array<double, 3> Effector(const mjData_* d) const = 0;
  // After Pose: the goal (target) in the world; false if the task has none.
  virtual bool Goal(const mjData_* d, std::array<double, 3>* goal) const = 0;
  // The goal's geom (the ghost draws it in its own colour); -1 if none.
  virtual int goal_geom() const = 0;
  virtual CameraSpec DefaultCamera() const = 0;
  // the end effector's trail: spheres of this radius (m), to the scene's scale
  virtual double TrailRadius() const { return 0.004; }
};

// The scene of a configured task. Throws RenderError naming the task if it
// has none.
std::unique_ptr<Scene> SceneFor(const Task& task);

}  // namespace symx
