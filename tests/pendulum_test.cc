// The pendulum task (envs/pendulum.cc): its MuJoCo model against a direct
// implementation of Gymnasium's Pendulum-v1 step, the speed clip, the reward,
// metrics and success, and `symx verify` of its reflection preset through the
// real binary.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "run_shell.h"
#include "symx/envs/pendulum.h"
#include "symx/envs/seeding.h"
#include "symx/envs/task_registry.h"
#include "temp_dir.h"

namespace symx {
namespace {

using ::testing::HasSubstr;

constexpr double kPi = 3.14159265358979323846;

// gymnasium/envs/classic_control/pendulum.py, PendulumEnv.step, in double.
struct GymPendulum {
  double th, thdot;
  double Step(double u) {
    const double g = 10.0, m = 1.0, l = 1.0, dt = 0.05, max_speed = 8.0, max_torque = 2.0;
    u = std::clamp(u, -max_torque, max_torque);
    double a = std::fmod(th + kPi, 2 * kPi);  // angle_normalize, Python's %
    if (a < 0) a += 2 * kPi;
    a -= kPi;
    const double costs = a * a + 0.1 * thdot * thdot + 0.001 * (u * u);
    double newthdot = thdot + (3 * g / (2 * l) * std::sin(th) + 3.0 / (m * l * l) * u) * dt;
    newthdot = std::clamp(newthdot, -max_speed, max_speed);
    th = th + newthdot * dt;
    thdot = newthdot;
    return -costs;
  }
};

// MuJoCo's Euler integrator is semi-implicit: qvel += dt qacc, then qpos +=
// dt qvel with the new qvel, Gymnasium's update order. With no damping,
// armature or contact, qacc = (u - qfrc_bias) / M, where M = m l^2/12 + m (l/2)^2
// = 1/3 and the gravity torque is m g (l/2) sin(theta) = 5 sin(theta): qacc =
// 15 sin(theta) + 3 u, the formula's. MuJoCo reaches sin(theta) through
// quaternions and cross products, so the two agree to round-off per step
// (under 1e-14 here), not bit for bit. Over a whole episode the round-off grows
// where the rod passes near upright (an unstable point: e^(sqrt(15) t)), to a
// few 1e-9 in the worst of these 200 episodes; the bound says so.
TEST(Pendulum, TrajectoriesEqualGymnasiumsFormula) {
  PendulumBatch env(1);
  double worst_state = 0, worst_reward = 0, worst_one_step = 0;
  int clipped = 0;
  for (int seed = 0; seed < 200; ++seed) {
    env.Reset(0, seed, 0);
    double s[2];
    env.GetState(0, s);
    GymPendulum gym{s[0], s[1]};
    SplitMix64 rng(1000 + seed);
    const double torque_range = seed % 2 == 0 ? 2.0 : 6.0;  // odd seeds: mostly past the clip
    for (int t = 0; t < kPendulumSteps; ++t) {
      const float u = static_cast<float>(rng.Uniform(-torque_range, torque_range));
      double before[2];
      env.GetState(0, before);
      GymPendulum one{before[0], before[1]};  // one step from the same state: round-off only
      one.Step(u);
      env.StepOne(0, &u);
      const double r = gym.Step(u);
      env.GetState(0, s);
      worst_one_step = std::max({worst_one_step, std::abs(s[0] - one.th), std::abs(s[1] - one.thdot)});
      worst_state = std::max({worst_state, std::abs(s[0] - gym.th), std::abs(s[1] - gym.thdot)});
      worst_reward = std::max(worst_reward, std::abs(env.last_reward(0) - r));
      clipped += std::abs(gym.thdot) == 8.0;
      const float* o = env.observations();
      EXPECT_EQ(o[0], static_cast<float>(std::cos(s[0])));
      EXPECT_EQ(o[1], static_cast<float>(std::sin(s[0])));
      EXPECT_EQ(o[2], static_cast<float>(s[1]));
    }
    EXPECT_TRUE(env.done(0));
    EXPECT_TRUE(env.truncated(0));
  }
  EXPECT_LT(worst_one_step, 1e-13);
  EXPECT_LT(worst_state, 1e-8);
  EXPECT_LT(worst_reward, 1e-7);  // |d reward| <= 2 |angle| |d theta| + ..., angle up to pi
  EXPECT_GT(clipped, 100) << "the speed clip must bite in these trajectories";
  std::printf("worst one step %.3g, episode state %.3g, reward %.3g\n", worst_one_step, worst_state, worst_reward);
}

TEST(Pendulum, SpeedClipActsBeforeThetaMoves) {
  PendulumBatch env(1);
  const double start[2] = {kPi / 2, 7.9};  // falling fast: qacc = 15 + 6 = 21, 7.9 + 1.05 > 8
  env.SetState(0, start);
  const float u = 5.0f;  // clipped to 2
  const float r = env.StepOne(0, &u);
  double s[2];
  env.GetState(0, s);
  EXPECT_EQ(s[1], 8.0);
  EXPECT_NEAR(s[0], kPi / 2 + 8.0 * 0.05, 1e-12) << "theta moves by the clipped speed";
  EXPECT_NEAR(r, -(kPi * kPi / 4 + 0.1 * 7.9 * 7.9 + 0.001 * 4), 1e-6);  // cost of the state before
  const double down[2] = {-kPi / 2, -7.9};
  env.SetState(0, down);
  const float v = -5.0f;
  env.StepOne(0, &v);
  env.GetState(0, s);
  EXPECT_EQ(s[1], -8.0);
}

TEST(Pendulum, AngleNormalizeIsPythonsModulo) {
  EXPECT_NEAR(PendulumAngleNormalize(0.5), 0.5, 1e-15);
  EXPECT_NEAR(PendulumAngleNormalize(2 * kPi + 0.5), 0.5, 1e-14);
  EXPECT_NEAR(PendulumAngleNormalize(-2 * kPi - 0.5), -0.5, 1e-14);
  EXPECT_NEAR(PendulumAngleNormalize(kPi), -kPi, 1e-15);  // [-pi, pi)
}

TEST(Pendulum, ResetsAreGymnasiumsDistribution) {
  PendulumBatch env(1);
  double lo_th = 10, hi_th = -10, hi_w = 0;
  for (int k = 0; k < 2000; ++k) {
    env.Reset(0, 4, k);
    double s[2];
    env.GetState(0, s);
    lo_th = std::min(lo_th, s[0]);
    hi_th = std::max(hi_th, s[0]);
    hi_w = std::max(hi_w, std::abs(s[1]));
  }
  EXPECT_GE(lo_th, -kPi);
  EXPECT_LT(hi_th, kPi);
  EXPECT_LT(lo_th, -3.0);
  EXPECT_GT(hi_th, 3.0);
  EXPECT_LE(hi_w, 1.0);
  EXPECT_GT(hi_w, 0.99);
}

TEST(Pendulum, MetricsAndSuccess) {
  PendulumBatch env(1);
  const double upright[2] = {0.0, 0.0};
  env.SetState(0, upright);
  const float zero = 0.0f;
  for (int t = 0; t < kPendulumSteps; ++t) env.StepOne(0, &zero);  // the exact balance holds
  double m[2];
  env.Metrics(0, m);
  EXPECT_EQ(m[0], 0.0);
  EXPECT_EQ(m[1], kPendulumSteps);
  EXPECT_TRUE(env.Success(0));
  const double hanging[2] = {kPi, 0.0};
  env.SetState(0, hanging);
  for (int t = 0; t < kPendulumSteps; ++t) env.StepOne(0, &zero);
  env.Metrics(0, m);
  EXPECT_NEAR(m[0], kPi, 1e-6);
  EXPECT_EQ(m[1], 0);
  EXPECT_FALSE(env.Success(0));
}

TEST(Pendulum, VerifyStatesAndStarts) {
  const auto task = MakeTask("pendulum");
  SplitMix64 rng(9);
  double s[2];
  float a;
  int near = 0;
  for (int n = 0; n < 200; ++n) {
    task->SampleState(rng, n % 2 == 1, s, &a);
    EXPECT_EQ(task->NearBounds(s), n % 2 == 1);
    near += task->NearBounds(s);
  }
  EXPECT_EQ(near, 100);
  const float fast_start[3] = {1.0f, 0.0f, 1.5f}, start[3] = {0.6f, 0.8f, -0.5f}, off[3] = {2.0f, 0.0f, 0.0f};
  double d[3];
  task->OutOfDistribution(fast_start, true, d);
  EXPECT_NEAR(d[2], 0.5, 1e-6);
  task->OutOfDistribution(fast_start, false, d);
  EXPECT_EQ(d[2], 0.0);
  task->OutOfDistribution(start, true, d);
  EXPECT_LT(std::max({d[0], d[1], d[2]}), 1e-6);
  task->OutOfDistribution(off, false, d);
  EXPECT_NEAR(d[0], 1.0, 1e-6);
  task->StateFromObservation(start, s);
  EXPECT_NEAR(s[0], std::atan2(0.8, 0.6), 1e-6);
  EXPECT_EQ(s[1], -0.5);
}

TEST(PendulumEndToEnd, VerifyPassesTheReflectionPreset) {
  const std::string dir = testing::MakeTempDir();
  const std::string config = testing::WriteText(
      dir + "/verify.yaml", "plugin_path: [" SYMX_TEST_PLUGIN_DIR "]\nenv: {task: pendulum}\n"
                            "plugins: [{name: reflect, preset: reflection}]\n");
  const testing::ShellResult ok =
      testing::RunShell(std::string(SYMX_BINARY) + " verify " + config + " --states 300 --clip-states 100 2>&1");
  EXPECT_EQ(ok.status, 0) << ok.output;
  EXPECT_THAT(ok.output, HasSubstr("all 1 transforms are symmetries of pendulum"));
  EXPECT_THAT(ok.output, HasSubstr("near the +-8 rad/s speed clip"));
  // negating sin theta but not thetadot is no symmetry
  const std::string bad = testing::WriteText(
      dir + "/bad.yaml", "plugin_path: [" SYMX_TEST_PLUGIN_DIR "]\nenv: {task: pendulum}\n"
                         "plugins: [{name: half, library: reflection, params: {obs_negate: [1], action_negate: [0]}}]\n");
  const testing::ShellResult r =
      testing::RunShell(std::string(SYMX_BINARY) + " verify " + bad + " --states 100 --clip-states 0 2>&1");
  EXPECT_EQ(r.status, 3) << r.output;
  EXPECT_THAT(r.output, HasSubstr("obs[2] thetadot"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace symx
