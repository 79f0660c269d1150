#include "symx/envs/reacher.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <stdexcept>

#include "symx/envs/mujoco_handlers.h"
#include "symx/envs/seeding.h"
#include "symx/envs/task_registry.h"
#include "symx/envs/widowx_reach.h"  // BadActionError

namespace symx {

// generated from envs/reacher.xml at build time (reacher_mjcf.cc)
extern const char kReacherMjcf[];

namespace {

constexpr int kAct = 2, kState = 6;
constexpr const char* kBuiltinName = "reacher.xml";
constexpr double kPi = 3.14159265358979323846;
constexpr double kQposNoise = 0.1, kQvelNoise = 0.005;  // Gymnasium's reset scales
constexpr double kLink0 = 0.1, kLink1 = 0.11;           // base -> joint1 -> fingertip (m)
constexpr double kTargetLimit = 0.27;                    // the target's slide ranges
// Torque 200 N m on armature 1 + damping 1: the terminal speed is 200 rad/s.
constexpr double kMaxSpeed = 200.0;
// verify's sampled states: interior speeds and q1 keep off joint1's limit.
constexpr double kSampleSpeed = 10.0, kInteriorQ1 = 2.6, kNearQ1 = 2.9;
// How far q1 can move in one step (0.02 s): |v| 0.02 + (200 rad/s^2) 0.02^2 / 2
// = 0.02 |v| + 0.04; 0.1 leaves room for the arm's coupling and RK4's stages.
constexpr double kStepDt = 0.02, kStepMargin = 0.1;

struct Ids {
  int fingertip = -1, target = -1;
};
Ids g_ids;

struct DataCall {
  const mjModel* model;
  mjData* data;
};
void MakeData(void* p) {
  auto* c = static_cast<DataCall*>(p);
  c->data = mj_makeData(c->model);
}
void StepOnce(void* p) {
  auto* c = static_cast<DataCall*>(p);
  mj_step(c->model, c->data);
}
void Forward(void* p) {
  auto* c = static_cast<DataCall*>(p);
  mj_forward(c->model, c->data);
}

mjModel* CompileBuiltin() {
  InstallMujocoHandlers();
  mjModel* model = LoadBuiltinMjcf(kBuiltinName, kReacherMjcf);
  const int fingertip = mj_name2id(model, mjOBJ_BODY, "fingertip");
  const int target = mj_name2id(model, mjOBJ_BODY, "target");
  if (model->nq != 4 || model->nv != 4 || model->nu != 2 || fingertip < 0 || target < 0) {
    mj_deleteModel(model);
    throw MujocoError("built-in reacher.xml: expected 4 joints, 2 motors and bodies fingertip, target");
  }
  g_ids.fingertip = fingertip;
  g_ids.target = target;
  // Every geom has contype 0, so no pair can collide (ncon is always 0):
  // skipping the collision stage changes no number and saves about a quarter
  // of mj_step's time (tests/reacher_test.cc ContactOffAndSmallerSizesChangeNothing).
  model->opt.disableflags |= mjDSBL_CONTACT;
  // MuJoCo's default sizes are for far larger models: 500 constraint rows and
  // 100 contacts make a 3.2 MB mjData buffer, which mj_resetData clears at
  // every episode's start (59 us, 10% of an episode's stepping), and a 10 MB
  // stack. This model has at most 6 constraint rows (three limited joints, a
  // row per side), no contacts, and a physics step takes 146 stack numbers
  // (d->maxuse_stack): 64 rows, 8 contacts and 16k numbers keep a margin of
  // 10x to 100x; an overflow would be MuJoCo's warning or error, not a crash.
  // No number changes (ContactOffAndSmallerSizesChangeNothing, the reacher results).
  model->njmax = std::min(model->njmax, 64);
  model->nconmax = std::min(model->nconmax, 8);
  model->nstack = std::min(model->nstack, 1 << 14);
  return model;
}

// A target uniform in the open disk of radius r, by rejection (Gymnasium's loop).
void DrawTarget(SplitMix64& rng, double r, double* xy) {
  do {
    xy[0] = rng.Uniform(-r, r);
    xy[1] = rng.Uniform(-r, r);
  } while (std::hypot(xy[0], xy[1]) >= r);
}

}  // namespace

const mjModel* ReacherModel() {
  static std::mutex mutex;
  static const mjModel* model = nullptr;  // kept for the process
  std::lock_guard<std::mutex> lock(mutex);
  if (model == nullptr) model = CompileBuiltin();
  return model;
}

ReacherBatch::ReacherBatch(int num_envs, ReacherOptions options)
    : num_envs_(num_envs),
      obs_dim_(options.version == ReacherVersion::kV4 ? 11 : 10),
      options_(options),
      model_(ReacherModel()),
      replay_(model_) {
  if (num_envs <= 0) throw std::invalid_argument("ReacherBatch: num_envs must be >= 1");
  DataCall call{model_, nullptr};
  CallMujoco("mj_makeData", MakeData, &call);
  if (call.data == nullptr) throw MujocoError("mj_makeData: MuJoCo could not make the reacher's data");
  data_ = call.data;
  slots_.assign(num_envs, Slot{});
  last_reward_.assign(num_envs, 0.0);
  last_reward_dist_.assign(num_envs, 0.0);
  distance_.assign(num_envs, 0.0);
  min_distance_.assign(num_envs, 0.0);
  steps_.assign(num_envs, 0);
  obs_.assign(static_cast<size_t>(num_envs) * obs_dim_, 0.0f);
  for (int i = 0; i < num_envs; ++i) Reset(i, 0, i);
}

ReacherBatch::~ReacherBatch() { mj_deleteData(data_); }

void ReacherBatch::Reset(int env, uint64_t seed, uint64_t episode) {
  SplitMix64 stream = EpisodeStream(seed, episode);
  ResetFrom(env, stream);
}

void ReacherBatch::ResetTraining(int env, uint64_t seed, uint64_t episode) {
  SplitMix64 stream = TrainingEpisodeStream(seed, episode);
  ResetFrom(env, stream);
}

void ReacherBatch::ResetFrom(int env, SplitMix64& stream) {
  // Gymnasium's reset_model: qpos0 (0 for the arm) + U(-0.1, 0.1), the target
  // in the disk, arm speeds U(-0.005, 0.005), the target at rest.
  double s[kState];
  s[0] = options_.start == ReacherStart::kFullCircle ? stream.Uniform(-kPi, kPi)
                                                     : stream.Uniform(-kQposNoise, kQposNoise);
  s[1] = stream.Uniform(-kQposNoise, kQposNoise);
  DrawTarget(stream, kReacherTargetRadius, s + 2);
  s[4] = stream.Uniform(-kQvelNoise, kQvelNoise);
  s[5] = stream.Uniform(-kQvelNoise, kQvelNoise);
  SetState(env, s);
}

// A slot keeps what a step of its own mjData would read back: qpos, qvel, the
// solver's warm start and the time (the rest mj_step recomputes), and the
// bodies' xpos, which Gymnasium reads as mj_step left them. Rk4Replay steps
// the slot directly; where it hands a step back, one mjData serves every slot
// (it stays in cache; one per slot, with MuJoCo's 10 MB stack each, was 20%
// slower at 16 slots).
void ReacherBatch::Load(int env) {
  const Slot& s = slots_[env];
  for (int i = 0; i < 4; ++i) {
    data_->qpos[i] = s.qpos[i];
    data_->qvel[i] = s.qvel[i];
    data_->qacc_warmstart[i] = s.warmstart[i];
  }
  data_->time = s.time;
}

void ReacherBatch::Save(int env) {
  Slot& s = slots_[env];
  for (int i = 0; i < 4; ++i) {
    s.qpos[i] = data_->qpos[i];
    s.qvel[i] = data_->qvel[i];
    s.warmstart[i] = data_->qacc_warmstart[i];
  }
  s.time = data_->time;
  for (int k = 0; k < 3; ++k) {
    s.fingertip[k] = data_->xpos[3 * g_ids.fingertip + k];
    s.target[k] = data_->xpos[3 * g_ids.target + k];
  }
}

void ReacherBatch::SetState(int env, const double* s) {
  mj_resetData(model_, data_);
  for (int i = 0; i < 4; ++i) data_->qpos[i] = s[i];
  data_->qvel[0] = s[4];
  data_->qvel[1] = s[5];
  data_->qvel[2] = data_->qvel[3] = 0.0;
  DataCall call{model_, data_};
  CallMujoco("mj_forward (reacher)", Forward, &call);
  Save(env);
  steps_[env] = 0;
  last_reward_[env] = last_reward_dist_[env] = 0.0;
  distance_[env] = Distance(env);
  min_distance_[env] = std::numeric_limits<double>::infinity();
  Observe(env);
}

void ReacherBatch::GetState(int env, double* s) const {
  const Slot& slot = slots_[env];
  for (int i = 0; i < 4; ++i) s[i] = slot.qpos[i];
  s[4] = slot.qvel[0];
  s[5] = slot.qvel[1];
}

double ReacherBatch::Distance(int env) const {
  // get_body_com: the bodies' frame origins (xpos) as the last kinematics left them
  const Slot& s = slots_[env];
  const double dx = s.fingertip[0] - s.target[0], dy = s.fingertip[1] - s.target[1],
               dz = s.fingertip[2] - s.target[2];
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

void ReacherBatch::Observe(int env) {
  const Slot& s = slots_[env];
  float* o = obs_.data() + static_cast<size_t>(env) * obs_dim_;
  o[0] = static_cast<float>(std::cos(s.qpos[0]));
  o[1] = static_cast<float>(std::cos(s.qpos[1]));
  o[2] = static_cast<float>(std::sin(s.qpos[0]));
  o[3] = static_cast<float>(std::sin(s.qpos[1]));
  o[4] = static_cast<float>(s.qpos[2]);
  o[5] = static_cast<float>(s.qpos[3]);
  o[6] = static_cast<float>(s.qvel[0]);
  o[7] = static_cast<float>(s.qvel[1]);
  for (int k = 0; k < obs_dim_ - 8; ++k) o[8 + k] = static_cast<float>(s.fingertip[k] - s.target[k]);
}

void ReacherBatch::Check(int env, const float* action) const {
  if (done(env)) {
    throw std::logic_error("ReacherBatch::Step: episode of env " + std::to_string(env) +
                           " is over; Reset it first");
  }
  for (int j = 0; j < kAct; ++j) {
    if (std::isnan(action[j])) throw BadActionError(env, j);
  }
}

void ReacherBatch::StepGroup(int first, int n, const float* actions, float* rewards) {
  constexpr int kLanes = Rk4Replay::kLanes;
  double ctrl[kLanes][kAct], before[kLanes], ctrl_cost[kLanes];
  Rk4Replay::State states[kLanes];
  for (int l = 0; l < n; ++l) {
    const int env = first + l;
    before[l] = Distance(env);  // v4: the distance before the step
    ctrl_cost[l] = 0.0;
    for (int j = 0; j < kAct; ++j) {
      // clipped to the bounds (the interface's contract; MuJoCo's ctrlrange
      // clamps the torque the same way, and inside the bounds the cost is Gymnasium's)
      const double a = std::clamp(static_cast<double>(actions[l * kAct + j]), -1.0, 1.0);
      ctrl[l][j] = a;
      ctrl_cost[l] += a * a;
    }
    Slot& s = slots_[env];
    states[l] = {s.qpos, s.qvel, &s.time, s.warmstart, ctrl[l]};
  }
  // Gymnasium's do_simulation: frame_skip mj_steps (its mj_rnePostConstraint
  // afterwards fills only cacc/cfrc_*, which nothing here reads), the group's
  // slots side by side in the replay's lanes. Without AVX2 the four lanes run
  // in SSE2 halves, slower than mj_step for a lone slot: it takes mj_step.
  const bool replay = n > 1 || replay_.uses_avx2();
  for (int k = 0; k < kReacherFrameSkip; ++k) {
    const unsigned stepped = replay ? replay_.StepLanes(states, n) : 0u;
    for (int l = 0; l < n; ++l) {
      const int env = first + l;
      Slot& slot = slots_[env];
      if (stepped & (1u << l)) {
        for (int c = 0; c < 3; ++c) {
          slot.fingertip[c] = replay_.xpos(l)[3 * g_ids.fingertip + c];
          slot.target[c] = replay_.xpos(l)[3 * g_ids.target + c];
        }
        continue;
      }
      Load(env);
      for (int j = 0; j < kAct; ++j) data_->ctrl[j] = ctrl[l][j];
      DataCall call{model_, data_};
      CallMujoco("mj_step (reacher)", StepOnce, &call);
      Save(env);
      ++mj_step_calls_;
    }
  }
  for (int l = 0; l < n; ++l) {
    const int env = first + l;
    const double after = Distance(env);
    const double dist = options_.version == ReacherVersion::kV4 ? before[l] : after;
    last_reward_dist_[env] = -dist;
    last_reward_[env] = -dist - ctrl_cost[l];
    distance_[env] = after;
    min_distance_[env] = std::min(min_distance_[env], after);
    ++steps_[env];
    Observe(env);
    rewards[l] = static_cast<float>(last_reward_[env]);
  }
}

float ReacherBatch::StepOne(int env, const float* action) {
  Check(env, action);
  float reward;
  StepGroup(env, 1, action, &reward);
  return reward;
}

void ReacherBatch::Step(const float* actions, float* rewards) {
  for (int i = 0; i < num_envs_; ++i) Check(i, actions + i * kAct);
  for (int first = 0; first < num_envs_; first += Rk4Replay::kLanes) {
    StepGroup(first, std::min(Rk4Replay::kLanes, num_envs_ - first), actions + first * kAct, rewards + first);
  }
}

void ReacherBatch::Metrics(int env, double* out) const {
  out[0] = distance_[env];
  out[1] = steps_[env] == 0 ? distance_[env] : min_distance_[env];
}

bool ReacherBatch::Success(int env) const { return distance_[env] < kReacherSuccess; }

ReacherTask::ReacherTask(ReacherOptions options) : options_(options) {
  const bool v4 = options.version == ReacherVersion::kV4;
  spec_.name = "reacher";
  spec_.obs_dim = v4 ? 11 : 10;
  spec_.act_dim = kAct;
  spec_.action_low.assign(kAct, -1.0f);
  spec_.action_high.assign(kAct, 1.0f);
  spec_.episode_steps = kReacherSteps;
  spec_.obs_names = {"cos q0", "cos q1", "sin q0", "sin q1", "target x", "target y",
                     "v0", "v1", "fingertip-target x", "fingertip-target y"};
  if (v4) spec_.obs_names.push_back("fingertip-target z");
  spec_.action_names = {"torque joint0", "torque joint1"};
  spec_.metrics = {"final_distance", "min_distance"};
  spec_.success = "final_distance < 0.019 m (the fingertip touches the target after the last step)";
  spec_.state_blocks = {{"q", 2, {"q0", "q1"}}, {"target", 2, {"target_x", "target_y"}}, {"qvel", 2, {"v0", "v1"}}};
  spec_.near_bounds = "near joint1's +-3.0 rad limit";
}

std::shared_ptr<const ReacherTask> ReacherTask::FromParams(const TaskParams& params) {
  ReacherOptions o;
  if (const std::string* v = FindParam(params, "version")) {
    if (*v == "v5") {
      o.version = ReacherVersion::kV5;
    } else if (*v == "v4") {
      o.version = ReacherVersion::kV4;
    } else {
      throw TaskOptionError("version", "expected 'v5' or 'v4', got '" + *v + "'");
    }
  }
  if (const std::string* v = FindParam(params, "start")) {
    if (*v == "gym") {
      o.start = ReacherStart::kGym;
    } else if (*v == "full_circle") {
      o.start = ReacherStart::kFullCircle;
    } else {
      throw TaskOptionError("start", "expected 'gym' or 'full_circle', got '" + *v + "'");
    }
  }
  return std::make_shared<const ReacherTask>(o);
}

std::unique_ptr<TaskBatch> ReacherTask::MakeBatch(int num_envs) const {
  return std::make_unique<ReacherBatch>(num_envs, options_);
}

TaskParams ReacherTask::Options() const {
  return {{"version", options_.version == ReacherVersion::kV4 ? "v4" : "v5"}, {"start", StartLabel()}};
}

std::string ReacherTask::StartLabel() const {
  return options_.start == ReacherStart::kFullCircle ? "full_circle" : "gym";
}

void ReacherTask::SampleState(SplitMix64& rng, bool near_bounds, double* s, float* action) const {
  s[0] = rng.Uniform(-kPi, kPi);
  if (near_bounds) {
    s[1] = (rng.Uniform() < 0.5 ? -1.0 : 1.0) * rng.Uniform(kNearQ1, kReacherJoint1Limit);
  } else {
    s[1] = rng.Uniform(-kInteriorQ1, kInteriorQ1);
  }
  DrawTarget(rng, kReacherTargetRadius, s + 2);
  s[4] = rng.Uniform(-kSampleSpeed, kSampleSpeed);
  s[5] = rng.Uniform(-kSampleSpeed, kSampleSpeed);
  for (int j = 0; j < kAct; ++j) action[j] = static_cast<float>(rng.Uniform(-1.25, 1.25));
}

bool ReacherTask::NearBounds(const double* s) const {
  return std::abs(s[1]) + kStepDt * std::abs(s[5]) + kStepMargin >= kReacherJoint1Limit;
}

void ReacherTask::StateFromObservation(const float* obs, double* s) const {
  s[0] = std::atan2(static_cast<double>(obs[2]), static_cast<double>(obs[0]));
  s[1] = std::clamp(std::atan2(static_cast<double>(obs[3]), static_cast<double>(obs[1])),
                    -kReacherJoint1Limit, kReacherJoint1Limit);
  s[2] = std::clamp(static_cast<double>(obs[4]), -kTargetLimit, kTargetLimit);
  s[3] = std::clamp(static_cast<double>(obs[5]), -kTargetLimit, kTargetLimit);
  s[4] = obs[6];
  s[5] = obs[7];
}

void ReacherTask::OutOfDistribution(const float* obs, bool starts, double* d) const {
  const double c0 = obs[0], c1 = obs[1], s0 = obs[2], s1 = obs[3];
  // (cos, sin) pairs on the unit circle
  const double off0 = std::abs(std::hypot(c0, s0) - 1.0), off1 = std::abs(std::hypot(c1, s1) - 1.0);
  d[0] = d[2] = off0;
  d[1] = d[3] = off1;
  const double q0 = std::atan2(s0, c0), q1 = std::atan2(s1, c1);
  const double target_out = std::max(0.0, std::hypot(static_cast<double>(obs[4]), static_cast<double>(obs[5])) -
                                               kReacherTargetRadius);
  d[4] = d[5] = target_out;
  if (starts) {
    if (options_.start == ReacherStart::kGym) {
      const double out = DistanceOutside(q0, -kQposNoise, kQposNoise);
      d[0] += out;
      d[2] += out;
    }
    const double out1 = DistanceOutside(q1, -kQposNoise, kQposNoise);
    d[1] += out1;
    d[3] += out1;
    d[6] = DistanceOutside(obs[6], -kQvelNoise, kQvelNoise);
    d[7] = DistanceOutside(obs[7], -kQvelNoise, kQvelNoise);
    // at a start the kinematics are current: fingertip - target follows from q
    const double c01 = c0 * c1 - s0 * s1, s01 = s0 * c1 + c0 * s1;
    d[8] = std::abs(kLink0 * c0 + kLink1 * c01 - obs[4] - obs[8]);
    d[9] = std::abs(kLink0 * s0 + kLink1 * s01 - obs[5] - obs[9]);
  } else {
    d[1] += DistanceOutside(q1, -kReacherJoint1Limit, kReacherJoint1Limit);
    d[3] = d[1];
    d[6] = DistanceOutside(obs[6], -kMaxSpeed, kMaxSpeed);
    d[7] = DistanceOutside(obs[7], -kMaxSpeed, kMaxSpeed);
    // the fingertip lies within 0.21 m of the base, the target within 0.2 m
    const double reach = kLink0 + kLink1 + kReacherTargetRadius;
    const double dist = std::hypot(static_cast<double>(obs[8]), static_cast<double>(obs[9]));
    d[8] = d[9] = DistanceOutside(dist, 0.0, reach);
  }
  if (spec_.obs_dim == 11) d[10] = std::abs(static_cast<double>(obs[10]));
}

std::vector<PluginPreset> ReacherTask::Presets() const {
  return {
      {"reflection", "reflection", {{"obs_negate", "2 3 5 6 7 9"}, {"action_negate", "0 1"}},
       "y -> -y: q0, q1, target y, both speeds and both torques negated"},
      {"rotation", "planar_rotation", {{"pairs", "0 2 4 5 8 9"}, {"angle_from", "0 2"}},
       "the scene rotated about the base by -q0 (q0 -> 0), as the paper's rotation"},
      {"rotation_target", "planar_rotation", {{"pairs", "0 2 4 5 8 9"}, {"angle_from", "4 5"}},
       "the scene rotated about the base by minus the target's azimuth (target onto +x)"},
  };
}

}  // namespace symx
