#include "symx/runtime/policy.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>

namespace symx {

const char* ChooseModeName(ChooseMode mode) {
  switch (mode) {
    case ChooseMode::kValue: return "value";
    case ChooseMode::kAverage: return "average";
    case ChooseMode::kAverageUnclipped: return "average_unclipped";
    case ChooseMode::kQ: return "q";
  }
  return "?";
}

bool ParseChooseMode(const std::string& name, ChooseMode* mode) {
  for (ChooseMode m : {ChooseMode::kValue, ChooseMode::kAverage, ChooseMode::kAverageUnclipped, ChooseMode::kQ}) {
    if (name == ChooseModeName(m)) {
      *mode = m;
      return true;
    }
  }
  return false;
}

SymmetryPolicy::SymmetryPolicy(std::vector<Candidate> candidates, ChooseMode mode, int obs_dim,
                               int act_dim, float action_low, float action_high)
    : SymmetryPolicy(std::move(candidates), mode, obs_dim, act_dim,
                     std::vector<float>(std::max(act_dim, 0), action_low),
                     std::vector<float>(std::max(act_dim, 0), action_high)) {}

SymmetryPolicy::SymmetryPolicy(std::vector<Candidate> candidates, ChooseMode mode, int obs_dim,
                               int act_dim, std::vector<float> action_low, std::vector<float> action_high)
    : mode_(mode), obs_dim_(obs_dim), act_dim_(act_dim), action_low_(std::move(action_low)),
      action_high_(std::move(action_high)) {
  if (static_cast<int>(action_low_.size()) != act_dim || static_cast<int>(action_high_.size()) != act_dim) {
    throw std::invalid_argument("SymmetryPolicy: expected " + std::to_string(act_dim) + " action bounds");
  }
  candidates_.push_back({"identity", {}});
  for (auto& c : candidates) candidates_.push_back(std::move(c));
  stages_.resize(candidates_.size());
  rows_of_.resize(candidates_.size());
  for (std::size_t k = 0; k < candidates_.size(); ++k) stages_[k].resize(candidates_[k].chain.size() + 1);
}

void SymmetryPolicy::ForwardViews(const float* obs, int rows) {
  const int K1 = num_candidates();
  const std::size_t block = static_cast<std::size_t>(rows) * obs_dim_;
  views_.resize(K1 * block);
  std::memcpy(views_.data(), obs, block * sizeof(float));
  for (int k = 1; k < K1; ++k) {
    auto& stage = stages_[k];
    stage[0].assign(obs, obs + block);
    for (std::size_t j = 0; j < candidates_[k].chain.size(); ++j) {
      stage[j + 1].resize(block);
      candidates_[k].chain[j]->TransformObs(stage[j].data(), stage[j + 1].data(), rows);
    }
    std::memcpy(views_.data() + k * block, stage.back().data(), block * sizeof(float));
  }
}

void SymmetryPolicy::MapBack(int k, const std::vector<int>& rows_of_k, int rows,
                             const float* view_actions, float* actions) {
  const auto& chain = candidates_[k].chain;
  const int n = static_cast<int>(rows_of_k.size());
  const bool all_rows = n == rows;
  // gather the rows this candidate won (all of them, often)
  gather_act_.resize(static_cast<std::size_t>(n) * act_dim_);
  gather_out_.resize(gather_act_.size());
  for (int i = 0; i < n; ++i) {
    std::memcpy(gather_act_.data() + i * act_dim_, view_actions + rows_of_k[i] * act_dim_,
                act_dim_ * sizeof(float));
  }
  // undo the chain right to left; transform j sees the observation it was applied to
  for (int j = static_cast<int>(chain.size()) - 1; j >= 0; --j) {
    const float* stage_obs = stages_[k][j].data();
    if (!all_rows) {
      gather_obs_.resize(static_cast<std::size_t>(n) * obs_dim_);
      for (int i = 0; i < n; ++i) {
        std::memcpy(gather_obs_.data() + i * obs_dim_, stage_obs + rows_of_k[i] * obs_dim_,
                    obs_dim_ * sizeof(float));
      }
      stage_obs = gather_obs_.data();
    }
    chain[j]->TransformAction(stage_obs, gather_act_.data(), gather_out_.data(), n);
    gather_act_.swap(gather_out_);
  }
  for (int i = 0; i < n; ++i) {
    std::memcpy(actions + rows_of_k[i] * act_dim_, gather_act_.data() + i * act_dim_,
                act_dim_ * sizeof(float));
  }
}

void SymmetryPolicy::Act(const ActorCriticModel& model, const float* obs, int rows, float* actions,
                         StepChoice* choices) {
  const int K1 = num_candidates();
  if (K1 == 1) {  // the base policy: no critic call needed
    model.Act(obs, rows, actions);
    Clip(actions, static_cast<std::size_t>(rows) * act_dim_);
    for (int r = 0; r < rows; ++r) choices[r] = StepChoice{};
    return;
  }
  ForwardViews(obs, rows);
  if (mode_ == ChooseMode::kQ) return ActByQ(model, rows, actions, choices);
  values_.resize(static_cast<std::size_t>(K1) * rows);
  model.Value(views_.data(), static_cast<int64_t>(K1) * rows, values_.data());

  for (auto& rows_of_k : rows_of_) rows_of_k.clear();
  for (int r = 0; r < rows; ++r) {
    int best = 0;
    for (int k = 1; k < K1; ++k) {
      if (values_[k * rows + r] > values_[best * rows + r]) best = k;  // strict: ties to lower k
    }
    choices[r] = {best, values_[best * rows + r] - values_[r]};
    rows_of_[best].push_back(r);
  }

  if (mode_ == ChooseMode::kValue) {
    chosen_obs_.resize(static_cast<std::size_t>(rows) * obs_dim_);
    for (int r = 0; r < rows; ++r) {
      std::memcpy(chosen_obs_.data() + r * obs_dim_,
                  views_.data() + (static_cast<std::size_t>(choices[r].winner) * rows + r) * obs_dim_,
                  obs_dim_ * sizeof(float));
    }
    view_actions_.resize(static_cast<std::size_t>(rows) * act_dim_);
    model.Act(chosen_obs_.data(), rows, view_actions_.data());
    // clip in the view's frame, map back, clip again: exact for any action map, not only for
    // signed permutations (the environment would clip only after mapping back)
    Clip(view_actions_.data(), view_actions_.size());
    std::memcpy(actions, view_actions_.data(), view_actions_.size() * sizeof(float));  // identity rows
    for (int k = 1; k < K1; ++k) {
      if (!rows_of_[k].empty()) MapBack(k, rows_of_[k], rows, view_actions_.data(), actions);
    }
    Clip(actions, view_actions_.size());
    return;
  }

  // kAverage(Unclipped): every view acts, every action is mapped back and the mean is taken.
  // kAverage clips each view's action in its own frame, maps it back and clips it again.
  for (int r = 0; r < rows; ++r) choices[r] = {kAllViews, 0.f};  // no view chose the action alone
  view_actions_.resize(static_cast<std::size_t>(K1) * rows * act_dim_);
  model.Act(views_.data(), static_cast<int64_t>(K1) * rows, view_actions_.data());
  const bool clip = mode_ == ChooseMode::kAverage;
  if (clip) Clip(view_actions_.data(), view_actions_.size());
  all_rows_.resize(rows);
  for (int r = 0; r < rows; ++r) all_rows_[r] = r;
  const std::size_t n = static_cast<std::size_t>(rows) * act_dim_;
  mapped_.resize(n);
  for (std::size_t i = 0; i < n; ++i) actions[i] = view_actions_[i];
  for (int k = 1; k < K1; ++k) {
    MapBack(k, all_rows_, rows, view_actions_.data() + static_cast<std::size_t>(k) * n, mapped_.data());
    if (clip) Clip(mapped_.data(), n);
    for (std::size_t i = 0; i < n; ++i) actions[i] += mapped_[i];
  }
  for (std::size_t i = 0; i < n; ++i) actions[i] /= static_cast<float>(K1);
}

// Every view acts (clipped in its frame, as the value mode clips the winner's
// action), Q scores each view with its own action, the best view's action is
// mapped back and clipped again.
void SymmetryPolicy::ActByQ(const ActorCriticModel& model, int rows, float* actions, StepChoice* choices) {
  const int K1 = num_candidates();
  const std::size_t n = static_cast<std::size_t>(rows) * act_dim_;
  view_actions_.resize(K1 * n);
  model.Act(views_.data(), static_cast<int64_t>(K1) * rows, view_actions_.data());
  Clip(view_actions_.data(), view_actions_.size());
  values_.resize(static_cast<std::size_t>(K1) * rows);
  model.Q(views_.data(), view_actions_.data(), static_cast<int64_t>(K1) * rows, values_.data());
  for (auto& rows_of_k : rows_of_) rows_of_k.clear();
  for (int r = 0; r < rows; ++r) {
    int best = 0;
    for (int k = 1; k < K1; ++k) {
      if (values_[k * rows + r] > values_[best * rows + r]) best = k;  // strict: ties to lower k
    }
    choices[r] = {best, values_[best * rows + r] - values_[r]};
    rows_of_[best].push_back(r);
  }
  std::memcpy(actions, view_actions_.data(), n * sizeof(float));  // identity rows
  for (int k = 1; k < K1; ++k) {
    if (!rows_of_[k].empty()) MapBack(k, rows_of_[k], rows, view_actions_.data() + k * n, actions);
  }
  Clip(actions, n);
}

void SymmetryPolicy::Clip(float* values, std::size_t n) const {
  // n is a whole number of rows of act_dim components
  for (std::size_t i = 0; i < n; i += act_dim_) {
    for (int j = 0; j < act_dim_; ++j) values[i + j] = std::clamp(values[i + j], action_low_[j], action_high_[j]);  // NaN stays
  }
}

}  // namespace symx
