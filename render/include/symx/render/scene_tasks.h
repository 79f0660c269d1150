// The per-task scenes behind SceneFor (render/src/scene_*.cc); each takes the
// configured task of its own type.
#pragma once

#include <memory>

#include "symx/render/scene.h"

namespace symx {

std::unique_ptr<Scene> MakeWidowXScene(const Task& task);
std::unique_ptr<Scene> MakeReacherScene(const Task& task);
std::unique_ptr<Scene> MakePendulumScene(const Task& task);
std::unique_ptr<Scene> MakePointMassScene(const Task& task);

}  // namespace symx
