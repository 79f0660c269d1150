// The reacher task (envs/reacher.cc): its model, the step against a direct
// copy of Gymnasium's step on the same MuJoCo model, energy-free dynamics
// checks, the reward and observation at known states, the reset distribution
// and its determinism, the symmetries over whole episodes, and `symx verify`
// of its presets through the real binary.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <memory>
#include <vector>

#include "run_shell.h"
#include "symx/envs/mujoco_handlers.h"
#include "symx/envs/reacher.h"
#include "symx/envs/seeding.h"
#include "symx/envs/task_registry.h"
#include "temp_dir.h"

namespace symx {

extern const char kReacherMjcf[];  // envs/reacher.xml, built in

namespace {

using ::testing::HasSubstr;

constexpr double kPi = 3.14159265358979323846;
using State = std::array<double, 6>;

// Gymnasium's MujocoEnv.do_simulation + ReacherEnv._get_obs, written against
// the raw MuJoCo API on the same model: ctrl = a, mj_step twice, read qpos,
// qvel and the bodies' xpos.
struct GymReacher {
  const mjModel* m = ReacherModel();
  mjData* d = mj_makeData(m);
  ~GymReacher() { mj_deleteData(d); }
  void Set(const State& s) {
    mj_resetData(m, d);
    for (int i = 0; i < 4; ++i) d->qpos[i] = s[i];
    d->qvel[0] = s[4];
    d->qvel[1] = s[5];
    mj_forward(m, d);
  }
  double Dist() const {
    const int f = 3 * mj_name2id(m, mjOBJ_BODY, "fingertip"), t = 3 * mj_name2id(m, mjOBJ_BODY, "target");
    return std::sqrt(std::pow(d->xpos[f] - d->xpos[t], 2) + std::pow(d->xpos[f + 1] - d->xpos[t + 1], 2) +
                     std::pow(d->xpos[f + 2] - d->xpos[t + 2], 2));
  }
  double Step(const float* a) {  // v5: reward_dist after the step
    d->ctrl[0] = a[0];
    d->ctrl[1] = a[1];
    mj_step(m, d);
    mj_step(m, d);
    return -Dist() - (double(a[0]) * a[0] + double(a[1]) * a[1]);
  }
  std::vector<float> Obs() const {
    const int f = 3 * mj_name2id(m, mjOBJ_BODY, "fingertip"), t = 3 * mj_name2id(m, mjOBJ_BODY, "target");
    std::vector<double> o = {std::cos(d->qpos[0]), std::cos(d->qpos[1]), std::sin(d->qpos[0]),
                             std::sin(d->qpos[1]), d->qpos[2], d->qpos[3], d->qvel[0], d->qvel[1],
                             d->xpos[f] - d->xpos[t], d->xpos[f + 1] - d->xpos[t + 1]};
    return std::vector<float>(o.begin(), o.end());
  }
};

std::vector<float> ObsOf(const ReacherBatch& env, int i = 0) {
  const int n = env.obs_dim();
  return std::vector<float>(env.observations() + i * n, env.observations() + (i + 1) * n);
}

State StateOf(const ReacherBatch& env, int i = 0) {
  State s;
  env.GetState(i, s.data());
  return s;
}

TEST(Reacher, ModelIsGymnasiumsReacher) {
  const mjModel* m = ReacherModel();
  EXPECT_EQ(m->nq, 4);
  EXPECT_EQ(m->nv, 4);
  EXPECT_EQ(m->nu, 2);
  EXPECT_EQ(m->nsite, 0);
  EXPECT_EQ(m->opt.timestep, 0.01);
  EXPECT_EQ(m->opt.integrator, mjINT_RK4);
  for (int j = 0; j < 2; ++j) {
    EXPECT_EQ(m->actuator_gear[6 * j], 200.0);
    EXPECT_EQ(m->actuator_ctrlrange[2 * j], -1.0);
    EXPECT_EQ(m->actuator_ctrlrange[2 * j + 1], 1.0);
    EXPECT_EQ(m->dof_armature[j], 1.0);
    EXPECT_EQ(m->dof_damping[j], 1.0);
  }
  EXPECT_EQ(m->jnt_limited[0], 0);
  EXPECT_EQ(m->jnt_limited[1], 1);
  EXPECT_EQ(m->jnt_range[2], -3.0);
  EXPECT_EQ(m->jnt_range[3], 3.0);
  EXPECT_EQ(m->qpos0[2], 0.1);
  EXPECT_EQ(m->qpos0[3], -0.1);
  for (int g = 0; g < m->ngeom; ++g) EXPECT_EQ(m->geom_contype[g], 0) << "geom " << g << ": no contact can occur";
}

TEST(Reacher, ObservationLayoutAtAKnownState) {
  ReacherBatch env(1, {});
  const State s = {0.3, -0.5, 0.05, 0.12, 1.25, -2.5};
  env.SetState(0, s.data());
  const auto o = ObsOf(env);
  ASSERT_EQ(o.size(), 10u);
  EXPECT_FLOAT_EQ(o[0], std::cos(0.3));
  EXPECT_FLOAT_EQ(o[1], std::cos(-0.5));
  EXPECT_FLOAT_EQ(o[2], std::sin(0.3));
  EXPECT_FLOAT_EQ(o[3], std::sin(-0.5));
  EXPECT_FLOAT_EQ(o[4], 0.05f);
  EXPECT_FLOAT_EQ(o[5], 0.12f);
  EXPECT_FLOAT_EQ(o[6], 1.25f);
  EXPECT_FLOAT_EQ(o[7], -2.5f);
  // fingertip 0.1 along link0 and 0.11 along link1 from the base; the target at (qpos2, qpos3)
  const double fx = 0.1 * std::cos(0.3) + 0.11 * std::cos(-0.2), fy = 0.1 * std::sin(0.3) + 0.11 * std::sin(-0.2);
  EXPECT_NEAR(o[8], fx - 0.05, 1e-7);
  EXPECT_NEAR(o[9], fy - 0.12, 1e-7);

  ReacherBatch v4(1, {ReacherVersion::kV4, ReacherStart::kGym});
  v4.SetState(0, s.data());
  const auto o4 = ObsOf(v4);
  ASSERT_EQ(o4.size(), 11u);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(o4[i], o[i]);
  EXPECT_EQ(o4[10], 0.0f) << "dz: the fingertip and the target are both at z 0.01";
}

// ReacherModel() skips the collision stage (mjDSBL_CONTACT) and sizes its
// mjData for this model (constraint rows, contacts, stack); on Gymnasium's
// model as compiled, with contacts on and MuJoCo's default sizes, every number
// comes out the same, joint1's limit constraint included.
TEST(Reacher, ContactOffAndSmallerSizesChangeNothing) {
  mjModel* gym = LoadBuiltinMjcf("reacher.xml", kReacherMjcf);
  const mjModel* ours = ReacherModel();
  EXPECT_EQ(gym->opt.disableflags & mjDSBL_CONTACT, 0);
  EXPECT_NE(ours->opt.disableflags & mjDSBL_CONTACT, 0);
  EXPECT_LT(ours->njmax, gym->njmax);
  EXPECT_LT(ours->nconmax, gym->nconmax);
  EXPECT_LT(ours->nstack, gym->nstack);
  mjData* a = mj_makeData(gym);
  mjData* b = mj_makeData(ours);
  SplitMix64 rng(11);
  for (int episode = 0; episode < 20; ++episode) {
    mj_resetData(gym, a);
    mj_resetData(ours, b);
    // arm anywhere, joint1 near its limit in half the episodes (the limit's constraint active)
    a->qpos[0] = b->qpos[0] = rng.Uniform(-kPi, kPi);
    a->qpos[1] = b->qpos[1] = episode % 2 == 0 ? rng.Uniform(-2.0, 2.0) : 2.95;
    a->qpos[2] = b->qpos[2] = rng.Uniform(-0.2, 0.2);
    a->qpos[3] = b->qpos[3] = rng.Uniform(-0.2, 0.2);
    for (int t = 0; t < 2 * kReacherSteps; ++t) {
      a->ctrl[0] = b->ctrl[0] = rng.Uniform(-1, 1);
      a->ctrl[1] = b->ctrl[1] = rng.Uniform(-1, 1);
      mj_step(gym, a);
      mj_step(ours, b);
      EXPECT_EQ(a->ncon, 0);
      for (int i = 0; i < 4; ++i) {
        ASSERT_EQ(a->qpos[i], b->qpos[i]) << "episode " << episode << " step " << t;
        ASSERT_EQ(a->qvel[i], b->qvel[i]);
      }
      for (int i = 0; i < 3 * gym->nbody; ++i) ASSERT_EQ(a->xpos[i], b->xpos[i]);
    }
  }
  mj_deleteData(a);
  mj_deleteData(b);
  mj_deleteModel(gym);
}

// Each step equals Gymnasium's do_simulation on the same model, bit for bit
// (its own mjData kept from step to step, as Gymnasium does; the batch shares
// one mjData between its slots).
TEST(Reacher, StepsEqualADirectMjStepOfTheModel) {
  ReacherBatch env(1, {});
  GymReacher gym;
  int at_limit = 0;
  for (int episode = 0; episode < 20; ++episode) {
    // odd episodes: joint1 driven into its limit (the limit's constraint and
    // the solver's warm start at work)
    const bool push = episode % 2 == 1;
    env.Reset(0, 4, episode);
    if (push) {
      const State near = {0.3, 2.9, 0.1, 0.05, 0.0, 5.0};
      env.SetState(0, near.data());
    }
    gym.Set(StateOf(env));
    EXPECT_EQ(ObsOf(env), gym.Obs());
    SplitMix64 rng(100 + episode);
    for (int t = 0; t < kReacherSteps; ++t) {
      const float a[2] = {static_cast<float>(rng.Uniform(-1, 1)),
                          static_cast<float>(push ? rng.Uniform(0.2, 1) : rng.Uniform(-1, 1))};
      env.StepOne(0, a);
      const double r = gym.Step(a);
      ASSERT_EQ(ObsOf(env), gym.Obs()) << "episode " << episode << " step " << t;
      ASSERT_EQ(env.last_reward(0), r);
      for (int i = 0; i < 4; ++i) ASSERT_EQ(gym.d->qpos[i], StateOf(env)[i]);
      at_limit += gym.d->nefc > 0;
    }
  }
  EXPECT_GT(at_limit, 100) << "the limit was reached";
}

// A batch of 7 (in the physics replay's lanes, a group of four and one of
// three), a third of its slots driven into joint1's limit (those steps go to
// mj_step on the shared mjData): each slot steps as its own mjData would.
TEST(Reacher, ABatchStepsEachSlotAsItsOwnMjData) {
  constexpr int n = 7;
  ReacherBatch env(n, {});
  std::vector<std::unique_ptr<GymReacher>> gyms;
  for (int i = 0; i < n; ++i) {
    env.Reset(i, 9, i);
    if (i % 3 == 1) {
      const State near = {0.3, 2.9, 0.1, 0.05, 0.0, 5.0};
      env.SetState(i, near.data());
    }
    gyms.push_back(std::make_unique<GymReacher>());
    gyms[i]->Set(StateOf(env, i));
  }
  SplitMix64 rng(5);
  for (int t = 0; t < kReacherSteps; ++t) {
    float actions[2 * n], rewards[n];
    for (int i = 0; i < n; ++i) {
      actions[2 * i] = static_cast<float>(rng.Uniform(-1, 1));
      actions[2 * i + 1] = static_cast<float>(i % 3 == 1 ? rng.Uniform(0.2, 1) : rng.Uniform(-1, 1));
    }
    env.Step(actions, rewards);
    for (int i = 0; i < n; ++i) {
      const double r = gyms[i]->Step(actions + 2 * i);
      ASSERT_EQ(ObsOf(env, i), gyms[i]->Obs()) << "slot " << i << " step " << t;
      ASSERT_EQ(env.last_reward(i), r) << "slot " << i << " step " << t;
      ASSERT_EQ(rewards[i], static_cast<float>(r));
    }
  }
  EXPECT_GT(env.mj_step_calls(), 20) << "the limit was reached";
  EXPECT_LT(env.mj_step_calls(), n * kReacherSteps * kReacherFrameSkip / 2) << "the replay took the rest";
}

TEST(Reacher, ZeroTorqueFromRestStaysAtRest) {
  // hinge axes along gravity (no gravity torque), no contact, no spring: nothing moves
  ReacherBatch env(1, {});
  const State s = {1.1, -2.0, -0.07, 0.15, 0.0, 0.0};
  env.SetState(0, s.data());
  const float zero[2] = {0.0f, 0.0f};
  for (int t = 0; t < kReacherSteps; ++t) env.StepOne(0, zero);
  const State after = StateOf(env);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(after[i], s[i], 1e-12) << "index " << i;
}

TEST(Reacher, AKnownTorqueAcceleratesByArmaturePlusInertia) {
  // From rest, torque 200 * 0.5 on joint0: M v' = tau - v (damping 1), so
  // v(t) = tau (1 - exp(-t / M)) with M = armature 1 + the arm's inertia about
  // the base at q1 = 0: links (I about z 3.9176e-5 + m r^2, m 0.0356047 at 0.05
  // and 0.15 m) and the fingertip sphere (2/5 m r^2 + m 0.21^2, m 0.0041888).
  const double ml = 0.0356047, mf = 0.0041888;
  const double inertia = 2 * 3.9176e-5 + ml * (0.05 * 0.05 + 0.15 * 0.15) + 0.4 * mf * 1e-4 + mf * 0.21 * 0.21;
  const double mass = 1.0 + inertia, t = 0.02, tau = 100.0;
  ReacherBatch env(1, {});
  const State rest = {0.0, 0.0, 0.1, -0.1, 0.0, 0.0};
  env.SetState(0, rest.data());
  const float a[2] = {0.5f, 0.0f};
  env.StepOne(0, a);
  const State s = StateOf(env);
  EXPECT_NEAR(s[4], tau * (1.0 - std::exp(-t / mass)), 2e-4);
  EXPECT_GT(s[0], 0.0);
  // joint1 feels the reaction of the coupling (tiny against its armature), the other way
  EXPECT_LT(s[5], 0.0);
  EXPECT_GT(s[5], -0.01 * s[4]);
  // the negated torque gives the negated motion
  env.SetState(0, rest.data());
  const float b[2] = {-0.5f, 0.0f};
  env.StepOne(0, b);
  EXPECT_NEAR(StateOf(env)[4], -s[4], 1e-12);
  // actions past the bounds are clipped: the torque and the cost of (1, -1)
  env.SetState(0, rest.data());
  const float big[2] = {3.0f, -7.0f}, unit[2] = {1.0f, -1.0f};
  env.StepOne(0, big);
  const State clipped = StateOf(env);
  const double r_big = env.last_reward(0);
  env.SetState(0, rest.data());
  env.StepOne(0, unit);
  EXPECT_EQ(StateOf(env), clipped);
  EXPECT_EQ(env.last_reward(0), r_big);
  EXPECT_EQ(env.last_reward(0) - env.last_reward_dist(0), -2.0);
}

TEST(Reacher, RewardAtKnownStates) {
  // at rest with no torque the arm stays: reward = -|fingertip - target|
  ReacherBatch env(1, {});
  const State s = {0.0, 0.0, 0.21, 0.05, 0.0, 0.0};  // fingertip at (0.21, 0)
  env.SetState(0, s.data());
  const float zero[2] = {0.0f, 0.0f};
  env.StepOne(0, zero);
  EXPECT_NEAR(env.last_reward(0), -0.05, 1e-12);
  // with torque: the control cost sum(a^2), weight 1
  env.SetState(0, s.data());
  const float a[2] = {0.5f, -0.25f};
  env.StepOne(0, a);
  EXPECT_NEAR(env.last_reward(0) - env.last_reward_dist(0), -(0.25 + 0.0625), 1e-15);
  // v5 takes the distance after the step (the observation's), v4 before it
  const State moving = {0.4, -1.0, -0.1, 0.1, 8.0, -6.0};
  env.SetState(0, moving.data());
  const double before = std::hypot(env.observations()[8], env.observations()[9]);
  env.StepOne(0, zero);
  EXPECT_NEAR(env.last_reward(0), -std::hypot(env.observations()[8], env.observations()[9]), 1e-6);
  ReacherBatch v4(1, {ReacherVersion::kV4, ReacherStart::kGym});
  v4.SetState(0, moving.data());
  v4.StepOne(0, zero);
  EXPECT_NEAR(v4.last_reward(0), -before, 1e-6);
  EXPECT_GT(std::abs(v4.last_reward(0) - env.last_reward(0)), 0.01) << "the arm moved during the step";
  const auto o4 = ObsOf(v4);
  ASSERT_EQ(o4.size(), 11u);
  EXPECT_EQ(std::vector<float>(o4.begin(), o4.begin() + 10), ObsOf(env)) << "the same physics";
}

TEST(Reacher, TargetStaysFixedAndTheEpisodeIsTruncatedAt50) {
  ReacherBatch env(2, {});
  env.Reset(0, 1, 0);
  env.Reset(1, 1, 1);
  const float tx = env.observations()[4], ty = env.observations()[5];
  const State start = StateOf(env);
  SplitMix64 rng(3);
  std::vector<float> a(4), r(2);
  for (int t = 0; t < kReacherSteps; ++t) {
    EXPECT_FALSE(env.done(0));
    EXPECT_FALSE(env.truncated(0));
    for (float& x : a) x = static_cast<float>(rng.Uniform(-1, 1));
    env.Step(a.data(), r.data());
    EXPECT_EQ(env.observations()[4], tx);
    EXPECT_EQ(env.observations()[5], ty);
    EXPECT_EQ(StateOf(env)[2], start[2]);
    EXPECT_EQ(StateOf(env)[3], start[3]);
  }
  EXPECT_EQ(env.step_count(0), 50);
  EXPECT_TRUE(env.done(0));
  EXPECT_TRUE(env.truncated(0));
  EXPECT_THROW(env.StepOne(0, a.data()), std::logic_error);
}

TEST(Reacher, ResetDrawsGymnasiumsDistributionFromTheEpisodeStream) {
  ReacherBatch env(1, {}), circle(1, {ReacherVersion::kV5, ReacherStart::kFullCircle});
  double max_q = 0, max_r = 0, max_v = 0, max_q0_circle = 0;
  for (int e = 0; e < 2000; ++e) {
    env.Reset(0, 42, e);
    const State s = StateOf(env);
    // the documented draw order: q0, q1, the target by rejection, v0, v1
    SplitMix64 stream = EpisodeStream(42, e);
    EXPECT_EQ(s[0], stream.Uniform(-0.1, 0.1));
    EXPECT_EQ(s[1], stream.Uniform(-0.1, 0.1));
    double g[2];
    do {
      g[0] = stream.Uniform(-0.2, 0.2);
      g[1] = stream.Uniform(-0.2, 0.2);
    } while (std::hypot(g[0], g[1]) >= 0.2);
    EXPECT_EQ(s[2], g[0]);
    EXPECT_EQ(s[3], g[1]);
    EXPECT_EQ(s[4], stream.Uniform(-0.005, 0.005));
    EXPECT_EQ(s[5], stream.Uniform(-0.005, 0.005));
    max_q = std::max({max_q, std::abs(s[0]), std::abs(s[1])});
    max_r = std::max(max_r, std::hypot(s[2], s[3]));
    max_v = std::max({max_v, std::abs(s[4]), std::abs(s[5])});
    EXPECT_EQ(env.step_count(0), 0);
    circle.Reset(0, 42, e);
    const State c = StateOf(circle);
    max_q0_circle = std::max(max_q0_circle, std::abs(c[0]));
    EXPECT_LE(std::abs(c[0]), kPi);
    EXPECT_LE(std::abs(c[1]), 0.1);
  }
  EXPECT_LE(max_q, 0.1);
  EXPECT_GT(max_q, 0.099);
  EXPECT_LT(max_r, 0.2);
  EXPECT_GT(max_r, 0.198);
  EXPECT_LE(max_v, 0.005);
  EXPECT_GT(max_v, 0.00499);
  EXPECT_GT(max_q0_circle, 3.1);
  // same (seed, episode), same start, in any batch and slot; training streams apart
  ReacherBatch big(5, {});
  big.Reset(3, 42, 7);
  env.Reset(0, 42, 7);
  EXPECT_EQ(ObsOf(big, 3), ObsOf(env));
  env.ResetTraining(0, 42, 7);
  EXPECT_NE(ObsOf(big, 3), ObsOf(env));
}

// Both symmetries hold over whole episodes of the physics, velocities
// included (to round-off), not only over one step.
TEST(Reacher, ReflectionAndRotationHoldOverWholeEpisodes) {
  ReacherBatch env(3, {});
  const double phi = 1.9, c = std::cos(phi), sn = std::sin(phi);
  double worst_state = 0, worst_reward = 0;
  for (int e = 0; e < 20; ++e) {
    SplitMix64 rng(700 + e);
    const State s = {rng.Uniform(-kPi, kPi), rng.Uniform(-2, 2), rng.Uniform(-0.14, 0.14),
                     rng.Uniform(-0.14, 0.14), rng.Uniform(-3, 3), rng.Uniform(-3, 3)};
    const State mirror = {-s[0], -s[1], s[2], -s[3], -s[4], -s[5]};
    const State turned = {s[0] + phi, s[1], c * s[2] - sn * s[3], sn * s[2] + c * s[3], s[4], s[5]};
    env.SetState(0, s.data());
    env.SetState(1, mirror.data());
    env.SetState(2, turned.data());
    std::vector<float> a(6), r(3);
    for (int t = 0; t < kReacherSteps; ++t) {
      a[0] = a[4] = static_cast<float>(rng.Uniform(-1, 1));
      a[1] = a[5] = static_cast<float>(rng.Uniform(-1, 1));
      a[2] = -a[0];
      a[3] = -a[1];
      env.Step(a.data(), r.data());
      const State x = StateOf(env, 0), m = StateOf(env, 1), q = StateOf(env, 2);
      const State want_m = {-x[0], -x[1], x[2], -x[3], -x[4], -x[5]};
      const State want_q = {x[0] + phi, x[1], c * x[2] - sn * x[3], sn * x[2] + c * x[3], x[4], x[5]};
      for (int i = 0; i < 6; ++i) {
        worst_state = std::max({worst_state, std::abs(m[i] - want_m[i]), std::abs(q[i] - want_q[i])});
      }
      worst_reward = std::max({worst_reward, std::abs(env.last_reward(1) - env.last_reward(0)),
                               std::abs(env.last_reward(2) - env.last_reward(0))});
      // the observations: the reflection's sign vector, the rotation of (0, 2), (4, 5), (8, 9)
      const auto o = ObsOf(env, 0), om = ObsOf(env, 1), oq = ObsOf(env, 2);
      const int sign[10] = {1, 1, -1, -1, 1, -1, -1, -1, 1, -1};
      for (int i = 0; i < 10; ++i) ASSERT_NEAR(om[i], sign[i] * o[i], 1e-5) << "step " << t << " obs " << i;
      for (int k : {0, 4, 8}) {
        const int j = k == 0 ? 2 : k + 1;
        ASSERT_NEAR(oq[k], c * o[k] - sn * o[j], 1e-5) << "step " << t << " obs " << k;
        ASSERT_NEAR(oq[j], sn * o[k] + c * o[j], 1e-5) << "step " << t << " obs " << j;
      }
    }
  }
  EXPECT_LT(worst_state, 1e-9);
  EXPECT_LT(worst_reward, 1e-12);
}

TEST(Reacher, MetricsAndSuccess) {
  ReacherBatch env(1, {});
  const State on_target = {0.0, 0.0, 0.21, 0.0, 0.0, 0.0};
  env.SetState(0, on_target.data());
  const float zero[2] = {0.0f, 0.0f};
  for (int t = 0; t < kReacherSteps; ++t) env.StepOne(0, zero);
  double m[2];
  env.Metrics(0, m);
  EXPECT_NEAR(m[0], 0.0, 1e-12);
  EXPECT_NEAR(m[1], 0.0, 1e-12);
  EXPECT_TRUE(env.Success(0));
  // passing the target is no success at the end; min_distance keeps the closest
  const State far = {0.0, 0.0, 0.0, 0.18, 0.0, 0.0};
  env.SetState(0, far.data());
  const float push[2] = {1.0f, 0.0f};
  double closest = 1.0;
  for (int t = 0; t < kReacherSteps; ++t) {
    env.StepOne(0, push);
    closest = std::min(closest, static_cast<double>(std::hypot(env.observations()[8], env.observations()[9])));
  }
  env.Metrics(0, m);
  EXPECT_NEAR(m[0], std::hypot(env.observations()[8], env.observations()[9]), 1e-6);
  EXPECT_NEAR(m[1], closest, 1e-6);
  EXPECT_LT(m[1], m[0]);
  EXPECT_EQ(env.Success(0), m[0] < kReacherSuccess);
}

TEST(ReacherTask, OptionsAndTheirErrors) {
  const auto v5 = MakeTask("reacher");
  EXPECT_EQ(v5->spec().obs_dim, 10);
  EXPECT_EQ(v5->Options(), (TaskParams{{"version", "v5"}, {"start", "gym"}}));
  const auto v4 = MakeTask("reacher", {{"version", "v4"}, {"start", "full_circle"}});
  EXPECT_EQ(v4->spec().obs_dim, 11);
  EXPECT_EQ(v4->spec().ObsName(10), "obs[10] fingertip-target z");
  EXPECT_EQ(v4->StartLabel(), "full_circle");
  EXPECT_EQ(MakeTask("reacher", v4->Options())->Options(), v4->Options());
  try {
    MakeTask("reacher", {{"version", "v3"}});
    FAIL();
  } catch (const TaskOptionError& e) {
    EXPECT_EQ(e.key(), "version");
    EXPECT_STREQ(e.what(), "expected 'v5' or 'v4', got 'v3'");
  }
  try {
    MakeTask("reacher", {{"start", "random"}});
    FAIL();
  } catch (const TaskOptionError& e) {
    EXPECT_EQ(e.key(), "start");
    EXPECT_STREQ(e.what(), "expected 'gym' or 'full_circle', got 'random'");
  }
  EXPECT_THROW(MakeTask("reacher", {{"base_range", "0 1"}}), TaskOptionError);
}

TEST(ReacherTask, VerifyStatesAndDistribution) {
  const auto task = MakeTask("reacher");
  SplitMix64 rng(9);
  State s;
  float a[2];
  for (int n = 0; n < 400; ++n) {
    task->SampleState(rng, n % 2 == 1, s.data(), a);
    EXPECT_EQ(task->NearBounds(s.data()), n % 2 == 1) << "q1 " << s[1] << " v1 " << s[5];
    if (n % 2 == 1) {
      EXPECT_GE(std::abs(s[1]), 2.9);
    }
  }
  // an interior state cannot reach joint1's limit in one step, whatever the torque
  ReacherBatch env(1, {});
  const State edge = {0.0, 2.6, 0.1, 0.0, 0.0, 10.0};
  EXPECT_FALSE(task->NearBounds(edge.data()));
  env.SetState(0, edge.data());
  const float full[2] = {-1.0f, 1.0f};
  env.StepOne(0, full);
  EXPECT_LT(StateOf(env)[1], 3.0);
  // StateFromObservation realises the state
  const State known = {2.5, -1.2, 0.1, -0.15, 4.0, -7.0};
  env.SetState(0, known.data());
  State back;
  task->StateFromObservation(env.observations(), back.data());
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(back[i], known[i], 1e-6);
  // out of distribution: the start range of q0, the velocities, the disk
  std::vector<double> d(10);
  task->OutOfDistribution(env.observations(), true, d.data());
  EXPECT_NEAR(d[0], 2.5 - 0.1, 1e-6);
  EXPECT_NEAR(d[1], 1.2 - 0.1, 1e-6);
  EXPECT_NEAR(d[6], 4.0 - 0.005, 1e-6);
  EXPECT_LT(d[8], 1e-6) << "the kinematics of a SetState are current";
  task->OutOfDistribution(env.observations(), false, d.data());
  for (double x : d) EXPECT_LT(x, 1e-6);
  const auto circle = MakeTask("reacher", {{"start", "full_circle"}});
  circle->OutOfDistribution(env.observations(), true, d.data());
  EXPECT_LT(d[0], 1e-6) << "every q0 is a full_circle start";
  const float outside[10] = {1, 1, 0, 0, 0.3f, 0, 0, 0, 0, 0};
  task->OutOfDistribution(outside, false, d.data());
  EXPECT_NEAR(d[4], 0.1, 1e-6);
}

TEST(ReacherEndToEnd, VerifyPassesThePresetsAndFailsAWrongSign) {
  const std::string dir = testing::MakeTempDir();
  const std::string config = testing::WriteText(
      dir + "/verify.yaml", "plugin_path: [" SYMX_TEST_PLUGIN_DIR "]\nenv: {task: reacher}\n"
                            "plugins:\n  - {name: reflect, preset: reflection}\n"
                            "  - {name: rot, preset: rotation}\n  - {name: rot_target, preset: rotation_target}\n"
                            "  - {name: rot90, library: planar_rotation, params: {pairs: [0, 2, 4, 5, 8, 9], angle_deg: 90}}\n");
  const testing::ShellResult ok =
      testing::RunShell(std::string(SYMX_BINARY) + " verify " + config + " --states 300 --clip-states 100 2>&1");
  EXPECT_EQ(ok.status, 0) << ok.output;
  EXPECT_THAT(ok.output, HasSubstr("all 4 transforms are symmetries of reacher"));
  EXPECT_THAT(ok.output, HasSubstr("near joint1's +-3.0 rad limit"));
  // v1 left unnegated: no symmetry
  const std::string bad = testing::WriteText(
      dir + "/bad.yaml", "plugin_path: [" SYMX_TEST_PLUGIN_DIR "]\nenv: {task: reacher}\n"
                         "plugins: [{name: half, library: reflection, params: {obs_negate: [2, 3, 5, 6, 9], "
                         "action_negate: [0, 1]}}]\n");
  const testing::ShellResult r =
      testing::RunShell(std::string(SYMX_BINARY) + " verify " + bad + " --states 100 --clip-states 0 2>&1");
  EXPECT_EQ(r.status, 3) << r.output;
  EXPECT_THAT(r.output, HasSubstr("obs[7] v1"));
  // the v4 layout: the same reflection (dz is 0) passes there too
  const std::string v4 = testing::WriteText(
      dir + "/v4.yaml", "plugin_path: [" SYMX_TEST_PLUGIN_DIR "]\nenv: {task: reacher, version: v4}\n"
                        "plugins: [{name: reflect, preset: reflection}, {name: rot, preset: rotation}]\n");
  const testing::ShellResult r4 =
      testing::RunShell(std::string(SYMX_BINARY) + " verify " + v4 + " --states 100 --clip-states 50 2>&1");
  EXPECT_EQ(r4.status, 0) << r4.output;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace symx
