#include "symx/render/episode.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "symx/envs/widowx_reach.h"

namespace symx {
namespace {

ArmPose PoseOf(const WidowXReachBatch& sim) {
  ArmPose pose;
  std::copy(sim.joints(0), sim.joints(0) + kNumJoints, pose.q.begin());
  std::copy(sim.goal(0), sim.goal(0) + 3, pose.goal.begin());
  return pose;
}

// candidate k's view of one observation: its chain applied left to right, as the policy does
std::vector<float> ViewOf(const Candidate& candidate, const float* obs) {
  std::vector<float> view(obs, obs + kObsDim), next(kObsDim);
  for (const SymmetryTransform* t : candidate.chain) {
    t->TransformObs(view.data(), next.data(), 1);
    view.swap(next);
  }
  return view;
}

}  // namespace

const WidowXReachOptions& WidowXOptionsOf(const EnvConfig& env) {
  const auto* widowx = dynamic_cast<const WidowXReachTask*>(env.task.get());
  if (widowx == nullptr) {
    throw std::runtime_error("symx render draws the widowx_reach arm only; task '" + env.task->spec().name +
                             "' has no renderer yet");
  }
  return widowx->options();
}

RecordedEpisode RecordEpisode(const ActorCriticModel& model, SymmetryPolicy& policy, const EnvConfig& env,
                              int episode) {
  RecordedEpisode out;
  out.policy = policy.name();
  const WidowXReachOptions& options = WidowXOptionsOf(env);
  WidowXReachBatch sim(1, options);
  WidowXReachBatch ghost_sim(1, options);  // realises the winning view's state
  sim.Reset(0, env.seed, static_cast<uint64_t>(episode));
  out.min_distance = std::numeric_limits<double>::infinity();
  std::vector<float> action(kActDim);
  const int steps = options.episode_steps;
  for (int t = 0; t <= steps; ++t) {
    EpisodeFrame frame;
    frame.step = t;
    frame.arm = PoseOf(sim);
    std::copy(sim.end_effector(0), sim.end_effector(0) + 3, frame.ee.begin());
    frame.distance = sim.distance(0);
    if (t < steps) {
      StepChoice choice;
      try {
        policy.Act(model, sim.observation(0), 1, action.data(), &choice);
      } catch (const std::exception& e) {
        throw std::runtime_error("policy '" + policy.name() + "', episode " + std::to_string(episode) +
                                 ", step " + std::to_string(t) + ": " + e.what());
      }
      frame.acted = true;
      frame.value_gap = choice.value_gap;
      if (choice.winner == kAllViews) {
        frame.view = "average";
      } else {
        const Candidate& winner = policy.candidates()[choice.winner];
        frame.view = winner.label;
        if (choice.winner != 0) {
          const std::vector<float> view = ViewOf(winner, sim.observation(0));
          double q[kNumJoints], goal[3];
          StateFromObservation(view.data(), q, goal);
          ghost_sim.SetState(0, q, goal);
          frame.has_ghost = true;
          frame.ghost = PoseOf(ghost_sim);
        }
      }
      for (float a : action) {
        if (!std::isfinite(a)) {
          throw std::runtime_error("policy '" + policy.name() + "', episode " + std::to_string(episode) +
                                   ", step " + std::to_string(t) + ": model " + model.path() +
                                   ": the action is NaN or Inf");
        }
      }
    }
    out.frames.push_back(frame);
    if (t < steps) {
      sim.StepOne(0, action.data());
      out.min_distance = std::min(out.min_distance, sim.distance(0));  // distances after steps count
    }
  }
  out.success = out.min_distance <= kSuccessRadius;
  return out;
}

}  // namespace symx
