// The symmetry exploitation policy (the paper's Algorithm 1, generalised):
// candidates c_0 = identity, c_1..c_K, each a chain of transforms applied left
// to right to the observation and right to left to the action. Per step, V is
// evaluated on all K+1 views of all B observations in one batched call; each
// observation acts on its best view (ties go to the lower index, so the
// identity wins ties and K = 0 is exactly the base policy), and the action is
// mapped back through the chain. Actions are clipped to the action bounds in
// the view's frame before they are mapped back, and again after.
#pragma once

#include <cstddef>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "symx/runtime/model.h"
#include "symx/runtime/plugin_loader.h"

namespace symx {

struct Candidate {
  std::string label;                            // "identity", "reflect_y", "rotate+reflect_y"
  std::vector<const SymmetryTransform*> chain;  // empty = identity
};

enum class ChooseMode {
  kValue,    // act on the view with the highest V (Algorithm 1)
  kAverage,  // act on every view, clip each action, map it back, clip it again, average
  kAverageUnclipped,  // the same without clipping: views with large actions weigh more
  kQ,  // act on the view with the highest Q(g.o, pi(g.o)), its action clipped (models with q(obs, act))
};

// "value", "average", "average_unclipped", "q" (the YAML `choose:` values)
const char* ChooseModeName(ChooseMode mode);
// Parses a name; false if it is none of them.
bool ParseChooseMode(const std::string& name, ChooseMode* mode);
// Whether one view chooses each action (value, q): wins and value gaps are recorded.
inline bool ChoosesOneView(ChooseMode mode) { return mode == ChooseMode::kValue || mode == ChooseMode::kQ; }

// StepChoice::winner of the average modes: every view acted, none won
inline constexpr int kAllViews = -1;

struct StepChoice {
  int winner = 0;         // index into candidates() of the view that acted (kAllViews: averaged)
  float value_gap = 0.f;  // V(winner view) - V(identity view), >= 0 (0 when averaged); Q with kQ
};

class SymmetryPolicy {
 public:
  // `candidates` excludes the identity, which is always candidate 0. Actions
  // are clipped to [action_low, action_high] in each view's frame, mapped back
  // and clipped again (kAverageUnclipped clips nothing: the environment clips).
  SymmetryPolicy(std::vector<Candidate> candidates, ChooseMode mode, int obs_dim, int act_dim,
                 float action_low = -std::numeric_limits<float>::infinity(),
                 float action_high = std::numeric_limits<float>::infinity());
  // The same with bounds per action component (a task's spec), act_dim each.
  SymmetryPolicy(std::vector<Candidate> candidates, ChooseMode mode, int obs_dim, int act_dim,
                 std::vector<float> action_low, std::vector<float> action_high);

  const std::vector<Candidate>& candidates() const { return candidates_; }  // identity first
  int num_candidates() const { return static_cast<int>(candidates_.size()); }
  ChooseMode mode() const { return mode_; }
  // the policy's name in messages ("policy 'reflection'"); empty if unnamed
  void set_name(std::string name) { name_ = std::move(name); }
  const std::string& name() const { return name_; }

  // obs: rows x obs_dim; writes rows x act_dim actions (clipped, except in
  // kAverageUnclipped) and one choice per row. Owns scratch buffers: use one
  // policy object per thread.
  void Act(const ActorCriticModel& model, const float* obs, int rows, float* actions,
           StepChoice* choices);

 private:
  void ForwardViews(const float* obs, int rows);
  void ActByQ(const ActorCriticModel& model, int rows, float* actions, StepChoice* choices);
  void Clip(float* values, std::size_t n) const;
  // maps actions chosen for candidate k's view back for the given rows
  void MapBack(int k, const std::vector<int>& rows_of_k, int rows, const float* view_actions,
               float* actions);

  std::vector<Candidate> candidates_;
  ChooseMode mode_;
  std::string name_;
  int obs_dim_, act_dim_;
  std::vector<float> action_low_, action_high_;  // act_dim each
  std::vector<std::vector<int>> rows_of_;  // per candidate, the rows it won this step
  std::vector<int> all_rows_;
  std::vector<float> mapped_;
  // stages_[k][j]: the observation fed to transform j of candidate k (rows x obs_dim)
  std::vector<std::vector<std::vector<float>>> stages_;
  std::vector<float> views_, values_, chosen_obs_, view_actions_, gather_obs_, gather_act_,
      gather_out_;
};

}  // namespace symx
