#include "symx/envs/widowx_reach.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <stdexcept>

#include "symx/envs/mujoco_handlers.h"
#include "symx/envs/seeding.h"
#include "mujoco_spatial.h"
#include "widowx_lanes.h"

namespace symx {

// generated from envs/widowx.xml at build time (widowx_mjcf.cc)
extern const char kWidowXMjcf[];

namespace {

constexpr const char* kBuiltinName = "widowx.xml";

// The MuJoCo calls made here, each run through CallMujoco (plain data only
// between the guard and MuJoCo).
struct DataCall {
  const mjModel* model;
  mjData* data;
};
void MakeData(void* p) {
  auto* c = static_cast<DataCall*>(p);
  c->data = mj_makeData(c->model);
}
void Kinematics(void* p) {
  auto* c = static_cast<DataCall*>(p);
  mj_kinematics(c->model, c->data);
}
constexpr const char* kJointNames[kNumJoints] = {"joint_1", "joint_2", "joint_3", "joint_4",
                                                 "joint_5"};

// The EE site's body and its ancestors, parents first (body ids grow from
// parent to child in MuJoCo), or empty if a joint or body on the way is one
// the chain replay (mujoco22::PoseBody) does not handle.
std::vector<int> EeChain(const mjModel* m, int site) {
  std::vector<int> chain;
  for (int b = m->site_bodyid[site]; b > 0; b = m->body_parentid[b]) {
    if (m->body_mocapid[b] >= 0) return {};
    for (int j = m->body_jntadr[b]; j < m->body_jntadr[b] + m->body_jntnum[b]; ++j) {
      if (m->jnt_type[j] != mjJNT_HINGE && m->jnt_type[j] != mjJNT_SLIDE) return {};
    }
    chain.insert(chain.begin(), b);
  }
  return chain;
}

mjModel* CompileMjcf(const std::string& path) {
  // the built-in MJCF goes through MuJoCo's virtual file system
  if (path.empty()) return LoadBuiltinMjcf(kBuiltinName, kWidowXMjcf);
  char error[1024] = "";
  mjModel* model = mj_loadXML(path.c_str(), nullptr, error, sizeof(error));  // not guarded: see LoadBuiltinMjcf
  if (model == nullptr) throw MujocoError(path + ": MuJoCo could not load the model: " + error);
  return model;
}

}  // namespace

std::shared_ptr<const WidowXModel> WidowXModel::Load(const std::string& mjcf_path) {
  InstallMujocoHandlers();
  // the built-in model is compiled once per process and shared
  static std::mutex cache_mutex;
  static std::shared_ptr<const WidowXModel> builtin;  // kept: jobs come and go, the model stays
  std::unique_lock<std::mutex> lock(cache_mutex, std::defer_lock);
  if (mjcf_path.empty()) {
    lock.lock();
    if (builtin) return builtin;
  }

  std::shared_ptr<WidowXModel> result(new WidowXModel());
  result->model_ = CompileMjcf(mjcf_path);
  const std::string where = mjcf_path.empty() ? "built-in widowx.xml" : mjcf_path;
  const mjModel* m = result->model_;
  for (int j = 0; j < kNumJoints; ++j) {
    const int id = mj_name2id(m, mjOBJ_JOINT, kJointNames[j]);
    if (id < 0 || m->jnt_type[id] != mjJNT_HINGE) {
      throw MujocoError(where + ": expected a hinge joint named '" + kJointNames[j] + "'");
    }
    result->qpos_address_[j] = m->jnt_qposadr[id];
  }
  result->ee_site_ = mj_name2id(m, mjOBJ_SITE, "ee");
  if (result->ee_site_ < 0) throw MujocoError(where + ": expected a site named 'ee'");
  const int goal_body = mj_name2id(m, mjOBJ_BODY, "goal");
  if (goal_body < 0 || m->body_mocapid[goal_body] < 0) {
    throw MujocoError(where + ": expected a mocap body named 'goal'");
  }
  result->goal_mocap_ = m->body_mocapid[goal_body];
  result->ee_chain_ = EeChain(m, result->ee_site_);
  if (mjcf_path.empty()) builtin = result;
  return result;
}

WidowXModel::~WidowXModel() { mj_deleteModel(model_); }

WidowXKinematics::WidowXKinematics(std::shared_ptr<const WidowXModel> model)
    : model_(std::move(model)) {
  // Kinematics allocates nothing on MuJoCo's stack and makes no contacts or
  // constraint rows, so this mjData gets a small stack and room for one of
  // each (the compiled defaults, a 10 MB stack and 500 rows and 100 contacts
  // in a 3 MB buffer, made every batch pay an mmap, a memset and their page
  // faults): the same model read through a copy of its header with other
  // sizes. mjData keeps its own sizes, so later calls with the real model see
  // the small stack and would fail cleanly, not overrun it.
  mjModel sized = *model_->model();
  sized.nstack = std::min(sized.nstack, 1024);
  sized.njmax = std::min(sized.njmax, 1);
  sized.nconmax = std::min(sized.nconmax, 1);
  DataCall call{&sized, nullptr};
  CallMujoco("mj_makeData", MakeData, &call);
  if (call.data == nullptr) {
    throw MujocoError("mj_makeData: MuJoCo could not make the model's data (sizes too large)");
  }
  data_ = call.data;
  call.model = model_->model();
  CallMujoco("mj_kinematics", Kinematics, &call);  // poses the world body, which the chain replay starts from
}

WidowXKinematics::~WidowXKinematics() { mj_deleteData(data_); }

std::array<double, 3> WidowXKinematics::EndEffector(const double* q) {
  const std::vector<int>& chain = model_->ee_chain();
  if (chain.empty()) return EndEffectorFullKinematics(q);
  const mjModel* m = model_->model();
  for (int j = 0; j < kNumJoints; ++j) data_->qpos[model_->qpos_address()[j]] = q[j];
  for (const int body : chain) mujoco22::PoseBody(m, data_->qpos, body, data_->xpos, data_->xquat, data_->xmat);  // the world body was posed by the constructor
  const int site = model_->ee_site();
  const int body = m->site_bodyid[site];
  double out[3];
  if (m->site_sameframe[site] == 2) {  // the site is the body's inertial frame: its xipos, as mj_kinematics makes it
    mujoco22::LocalToGlobalPos(out, m->body_ipos + 3 * body, data_->xpos + 3 * body, data_->xmat + 9 * body,
                               m->body_sameframe[body]);
  } else {
    mujoco22::LocalToGlobalPos(out, m->site_pos + 3 * site, data_->xpos + 3 * body, data_->xmat + 9 * body,
                               m->site_sameframe[site]);
  }
  return {out[0], out[1], out[2]};
}

bool WidowXKinematics::lanes() const {
  const mjModel* m = model_->model();
  return widowx_lanes::HasAvx2() && !model_->ee_chain().empty() && m->nbody <= widowx_lanes::kMaxBodies &&
         m->njnt <= widowx_lanes::kMaxJoints && m->nq <= widowx_lanes::kMaxQpos;
}

void WidowXKinematics::EndEffectors(const double* const* q, int n, std::array<double, 3>* ee) {
  if (n < 1 || n > 4) throw std::invalid_argument("WidowXKinematics::EndEffectors: 1 to 4 joint vectors");
  if (!lanes()) {
    for (int l = 0; l < n; ++l) ee[l] = EndEffector(q[l]);
    return;
  }
  const mjModel* m = model_->model();
  const int site = model_->ee_site();
  const int body = m->site_bodyid[site];
  widowx_lanes::Chain chain;
  chain.m = m;
  chain.bodies = model_->ee_chain().data();
  chain.length = static_cast<int>(model_->ee_chain().size());
  chain.world = data_->xpos;  // the world body, posed by the constructor
  chain.world_quat = data_->xquat;
  chain.world_mat = data_->xmat;
  chain.body = body;
  if (m->site_sameframe[site] == 2) {  // as EndEffector: the body's inertial frame
    chain.local = m->body_ipos + 3 * body;
    chain.sameframe = m->body_sameframe[body];
  } else {
    chain.local = m->site_pos + 3 * site;
    chain.sameframe = m->site_sameframe[site];
  }
  // each lane's qpos: the mjData's (the other joints as the constructor left them), the arm's joints from q
  double qpos[4][widowx_lanes::kMaxQpos];
  const double* lanes[4];
  for (int l = 0; l < 4; ++l) {
    const double* ql = q[l < n ? l : 0];
    std::copy(data_->qpos, data_->qpos + m->nq, qpos[l]);
    for (int j = 0; j < kNumJoints; ++j) qpos[l][model_->qpos_address()[j]] = ql[j];
    lanes[l] = qpos[l];
  }
  double out[4][3];
  widowx_lanes::EndEffectors(chain, lanes, out);
  for (int l = 0; l < n; ++l) ee[l] = {out[l][0], out[l][1], out[l][2]};
}

std::array<double, 3> WidowXKinematics::EndEffectorFullKinematics(const double* q) {
  const mjModel* m = model_->model();
  for (int j = 0; j < kNumJoints; ++j) data_->qpos[model_->qpos_address()[j]] = q[j];
  DataCall call{m, data_};
  CallMujoco("mj_kinematics", Kinematics, &call);
  const double* site = data_->site_xpos + 3 * model_->ee_site();
  return {site[0], site[1], site[2]};
}

WidowXReachBatch::WidowXReachBatch(int num_envs, WidowXReachOptions options)
    : num_envs_(num_envs),
      options_(std::move(options)),
      kinematics_(WidowXModel::Load(options_.mjcf_path)),
      q_(num_envs * kNumJoints),
      goal_(num_envs * 3),
      ee_(num_envs * 3),
      distance_(num_envs),
      min_distance_(num_envs),
      steps_(num_envs),
      obs_(num_envs * kObsDim) {
  if (num_envs <= 0) throw std::invalid_argument("WidowXReachBatch: num_envs must be >= 1");
  if (options_.episode_steps <= 0) {
    throw std::invalid_argument("WidowXReachBatch: episode_steps must be >= 1");
  }
  if (!(options_.base_low <= options_.base_high)) {
    throw std::invalid_argument("WidowXReachBatch: base range must have low <= high");
  }
  ResetAll(0, 0);
}

BadActionError::BadActionError(int env, int index)
    : std::invalid_argument("env slot " + std::to_string(env) + ": action[" +
                            std::to_string(index) +
                            "] is NaN (expected a number; the env clips actions to [-2, 2])"),
      env_(env),
      index_(index) {}

void WidowXReachBatch::Reset(int env, uint64_t seed, uint64_t episode) {
  SplitMix64 stream = EpisodeStream(seed, episode);
  ResetFrom(env, stream);
}

void WidowXReachBatch::ResetTraining(int env, uint64_t seed, uint64_t episode) {
  SplitMix64 stream = TrainingEpisodeStream(seed, episode);
  ResetFrom(env, stream);
}

void WidowXReachBatch::ResetFrom(int env, SplitMix64& stream) {
  double goal[3];
  for (int k = 0; k < 3; ++k) goal[k] = stream.Uniform(kGoalLow[k], kGoalHigh[k]);
  double q[kNumJoints];
  std::copy(kStartPose.begin(), kStartPose.end(), q);
  if (options_.start == StartMode::kRandomBase) {
    q[0] = stream.Uniform(options_.base_low, options_.base_high);
  }
  SetState(env, q, goal);
}

void WidowXReachBatch::ResetAll(uint64_t seed, uint64_t first_episode) {
  for (int i = 0; i < num_envs_; ++i) Reset(i, seed, first_episode + i);
}

void WidowXReachBatch::SetState(int env, const double* q, const double* goal) {
  std::copy(q, q + kNumJoints, q_.begin() + env * kNumJoints);
  std::copy(goal, goal + 3, goal_.begin() + env * 3);
  steps_[env] = 0;
  min_distance_[env] = std::numeric_limits<double>::infinity();  // distances after steps count
  UpdateKinematics(env);
}

void WidowXReachBatch::GetState(int env, double* state) const {
  std::copy(joints(env), joints(env) + kNumJoints, state);
  std::copy(goal(env), goal(env) + 3, state + kNumJoints);
}

void WidowXReachBatch::Metrics(int env, double* out) const {
  out[0] = min_distance_[env];
  out[1] = distance_[env];
}

void WidowXReachBatch::UpdateKinematics(int env) { Observe(env, kinematics_.EndEffector(q_.data() + env * kNumJoints)); }

void WidowXReachBatch::Observe(int env, const std::array<double, 3>& ee) {
  const double* q = q_.data() + env * kNumJoints;
  const double* goal = goal_.data() + env * 3;
  std::copy(ee.begin(), ee.end(), ee_.begin() + env * 3);

  float* o = obs_.data() + env * kObsDim;
  double d2 = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double rel_goal = ee[k] - goal[k];
    d2 += rel_goal * rel_goal;
    o[kObsEeMinusShoulder + k] = static_cast<float>(ee[k] - kShoulder[k]);
    o[kObsEeMinusGoal + k] = static_cast<float>(rel_goal);
    o[kObsGoal + k] = static_cast<float>(goal[k]);
  }
  for (int j = 0; j < kNumJoints; ++j) o[kObsJoints + j] = static_cast<float>(q[j]);
  o[kObsJoint6] = 0.0f;
  distance_[env] = std::sqrt(d2);
}

void WidowXReachBatch::CheckAction(int env, const float* action) const {
  if (done(env)) {
    throw std::logic_error("WidowXReachBatch::Step: episode of env " + std::to_string(env) +
                           " is over; Reset it first");
  }
  // a NaN would otherwise have to become some number: refuse it instead
  for (int j = 0; j < kActDim; ++j) {
    if (std::isnan(action[j])) throw BadActionError(env, j);
  }
}

float WidowXReachBatch::StepOne(int env, const float* action) {
  CheckAction(env, action);
  return StepChecked(env, action);
}

void WidowXReachBatch::MoveJoints(int env, const float* action) {
  double* q = q_.data() + env * kNumJoints;
  for (int j = 0; j < kNumJoints; ++j) {
    const float a = std::clamp(action[j], kActionLow, kActionHigh);
    q[j] = std::clamp(q[j] + static_cast<double>(a) * kActionScale[j], -kJointLimit, kJointLimit);
  }
  ++steps_[env];
}

float WidowXReachBatch::Reward(int env) {
  min_distance_[env] = std::min(min_distance_[env], distance_[env]);
  return ReachReward(distance_[env]);
}

float WidowXReachBatch::StepChecked(int env, const float* action) {
  MoveJoints(env, action);
  UpdateKinematics(env);
  return Reward(env);
}

void WidowXReachBatch::Step(const float* actions, float* rewards) {
  for (int i = 0; i < num_envs_; ++i) CheckAction(i, actions + i * kActDim);
  if (!kinematics_.lanes()) {
    for (int i = 0; i < num_envs_; ++i) rewards[i] = StepChecked(i, actions + i * kActDim);
    return;
  }
  // four slots' kinematics at once (the same bits as one by one)
  for (int i = 0; i < num_envs_; ++i) MoveJoints(i, actions + i * kActDim);
  for (int first = 0; first < num_envs_; first += 4) {
    const int n = std::min(4, num_envs_ - first);
    const double* q[4];
    std::array<double, 3> ee[4];
    for (int l = 0; l < n; ++l) q[l] = q_.data() + (first + l) * kNumJoints;
    kinematics_.EndEffectors(q, n, ee);
    for (int l = 0; l < n; ++l) Observe(first + l, ee[l]);
  }
  for (int i = 0; i < num_envs_; ++i) rewards[i] = Reward(i);
}

StartMode ParseStartMode(const std::string& name) {
  if (name == "fixed") return StartMode::kFixed;
  if (name == "random_base") return StartMode::kRandomBase;
  throw std::invalid_argument("expected 'fixed' or 'random_base', got '" + name + "'");
}

const char* StartModeName(StartMode mode) {
  return mode == StartMode::kFixed ? "fixed" : "random_base";
}

}  // namespace symx
