// One episode of `symx run` replayed for rendering: the same env options,
// seed and episode index (WidowXReachBatch::Reset(slot, seed, episode)), one
// slot, with per step the view the policy acted on, the value gap and the
// winning view's state realised through the env's SetState (for --ghost).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "symx/render/offscreen.h"
#include "symx/runtime/model.h"
#include "symx/runtime/policy.h"
#include "symx/runtime/run_config.h"

namespace symx {

struct EpisodeFrame {
  int step = 0;                    // steps taken before this frame (0..episode_steps)
  ArmPose arm;
  std::array<double, 3> ee{};      // end effector
  double distance = 0.0;           // |EE - goal|, m
  bool acted = false;              // false on the last frame: no step follows it
  std::string view;                // label of the view that acted ("identity", "reflect_y", "average")
  float value_gap = 0.0f;          // V(winner) - V(identity)
  bool has_ghost = false;          // the winner is a transformed view
  ArmPose ghost;                   // its state, as SetState realises it
};

struct RecordedEpisode {
  std::string policy;
  std::vector<EpisodeFrame> frames;  // episode_steps + 1
  double min_distance = 0.0;
  bool success = false;            // within kSuccessRadius at some step (as symx run counts it)
};

// The WidowX options of the config's task; throws std::runtime_error for any
// other task (only the arm has a renderer).
const WidowXReachOptions& WidowXOptionsOf(const EnvConfig& env);

// Rolls out episode `episode` of `env` under `policy`. Throws
// std::runtime_error naming the policy, episode and step on a model or plugin error.
RecordedEpisode RecordEpisode(const ActorCriticModel& model, SymmetryPolicy& policy, const EnvConfig& env,
                              int episode);

}  // namespace symx
