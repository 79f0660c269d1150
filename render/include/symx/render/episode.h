// One episode of `symx run` replayed for rendering, through the task's own
// TaskBatch: the same env options, seed and episode index
// (Reset(slot, seed, episode)), one slot, with per step the state vector
// (GetState), the view the policy acted on, the value gap and the winning
// view's state realised through the task's SetState (for --ghost).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "symx/render/scene.h"
#include "symx/runtime/model.h"
#include "symx/runtime/policy.h"
#include "symx/runtime/run_config.h"

namespace symx {

struct EpisodeFrame {
  int step = 0;                    // steps taken before this frame (0..episode_steps)
  std::vector<double> state;       // TaskBatch::GetState
  std::array<double, 3> ee{};      // end effector (the scene's Effector)
  bool has_goal = false;           // the task has a goal (not the pendulum)
  std::array<double, 3> goal{};
  double distance = 0.0;           // |EE - goal|, m (0 without a goal)
  bool acted = false;              // false on the last frame: no step follows it
  std::string view;                // label of the view that acted ("identity", "reflect_y", "average")
  float value_gap = 0.0f;          // V(winner) - V(identity)
  bool has_ghost = false;          // the winner is a transformed view
  std::vector<double> ghost;       // its state, as SetState realises it
};

struct RecordedEpisode {
  std::string policy;
  std::vector<EpisodeFrame> frames;  // one per step and one after the last (fewer if it ends early)
  double min_distance = 0.0;         // over the frames after a step
  bool success = false;              // the task's own Success() at the end
};

// Rolls out episode `episode` of `env` under `policy`, posing `scene` for the
// effector and goal. Throws std::runtime_error naming the policy, episode
// and step on a model or plugin error.
RecordedEpisode RecordEpisode(const ActorCriticModel& model, SymmetryPolicy& policy, const EnvConfig& env,
                              int episode, const Scene& scene);

}  // namespace symx
