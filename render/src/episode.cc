#include "symx/render/episode.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>

namespace symx {
namespace {

// candidate k's view of one observation: its chain applied left to right, as the policy does
std::vector<float> ViewOf(const Candidate& candidate, const float* obs, int obs_dim) {
  std::vector<float> view(obs, obs + obs_dim), next(obs_dim);
  for (const SymmetryTransform* t : candidate.chain) {
    t->TransformObs(view.data(), next.data(), 1);
    view.swap(next);
  }
  return view;
}

struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};

std::string Where(const SymmetryPolicy& policy, int episode, int t) {
  return "policy '" + policy.name() + "', episode " + std::to_string(episode) + ", step " + std::to_string(t) + ": ";
}

}  // namespace

RecordedEpisode RecordEpisode(const ActorCriticModel& model, SymmetryPolicy& policy, const EnvConfig& env,
                              int episode, const Scene& scene) {
  const Task& task = *env.task;
  const TaskSpec& spec = task.spec();
  RecordedEpisode out;
  out.policy = policy.name();
  const auto sim = task.MakeBatch(1);
  const auto ghost_sim = task.MakeBatch(1);  // realises the winning view's state
  std::unique_ptr<mjData, DataDeleter> data(mj_makeData(scene.model()));
  if (data == nullptr) throw RenderError("mj_makeData: MuJoCo could not make the " + scene.task() + " scene's data");
  sim->Reset(0, env.seed, static_cast<uint64_t>(episode));
  out.min_distance = std::numeric_limits<double>::infinity();
  std::vector<float> action(spec.act_dim);
  std::vector<double> ghost_state(spec.state_dim());
  for (int t = 0;; ++t) {
    EpisodeFrame frame;
    frame.step = t;
    frame.state.resize(spec.state_dim());
    sim->GetState(0, frame.state.data());
    scene.Pose(frame.state.data(), data.get());
    frame.ee = scene.Effector(data.get());
    frame.has_goal = scene.Goal(data.get(), &frame.goal);
    if (frame.has_goal) {
      frame.distance = std::hypot(frame.ee[0] - frame.goal[0], frame.ee[1] - frame.goal[1], frame.ee[2] - frame.goal[2]);
      if (t > 0) out.min_distance = std::min(out.min_distance, frame.distance);  // distances after steps count
    }
    const bool last = sim->done(0);
    if (!last) {
      StepChoice choice;
      try {
        policy.Act(model, sim->observations(), 1, action.data(), &choice);
      } catch (const std::exception& e) {
        throw std::runtime_error(Where(policy, episode, t) + e.what());
      }
      frame.acted = true;
      frame.value_gap = choice.value_gap;
      if (choice.winner == kAllViews) {
        frame.view = "average";
      } else {
        const Candidate& winner = policy.candidates()[choice.winner];
        frame.view = winner.label;
        if (choice.winner != 0) {
          const std::vector<float> view = ViewOf(winner, sim->observations(), spec.obs_dim);
          task.StateFromObservation(view.data(), ghost_state.data());
          ghost_sim->SetState(0, ghost_state.data());
          frame.has_ghost = true;
          frame.ghost.resize(spec.state_dim());
          ghost_sim->GetState(0, frame.ghost.data());
        }
      }
      for (float a : action) {
        if (!std::isfinite(a)) {
          throw std::runtime_error(Where(policy, episode, t) + "model " + model.path() + ": the action is NaN or Inf");
        }
      }
    }
    out.frames.push_back(std::move(frame));
    if (last) break;
    sim->StepOne(0, action.data());
  }
  if (!std::isfinite(out.min_distance)) out.min_distance = 0.0;
  out.success = sim->Success(0);
  return out;
}

}  // namespace symx
