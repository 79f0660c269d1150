// Rk4Replay (envs/src/mujoco_rk4.cc), MuJoCo 2.2.2's RK4 mj_step written out
// inline, against the real mj_step bit for bit (the bits, so -0 and +0 count
// as different): on the reacher, and on a model chosen to have no zero where
// the reacher has one (offset and tilted hinges, slides, a hinge and a slide
// in one body, springs, gravity along a slide, motors with gears, force and
// control limits), with MuJoCo's disable flags. Where the replay hands a step
// back (a joint limit in reach, a bad number, a callback) it must write nothing.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "symx/envs/mujoco_handlers.h"
#include "symx/envs/mujoco_rk4.h"
#include "symx/envs/reacher.h"
#include "symx/envs/seeding.h"

namespace symx {
namespace {

using ::testing::HasSubstr;

// No zero in any position, axis, quaternion or inertia the dynamics multiply by.
constexpr char kGenericTree[] = R"(
<mujoco>
  <option integrator="RK4" timestep="0.007" gravity="0.3 -1.7 -9.6"><flag contact="disable"/></option>
  <default><joint damping="0.3" armature="0.05"/></default>
  <worldbody>
    <body pos="0.011 -0.023 0.3" quat="0.93 0.12 -0.31 0.17">
      <joint name="h0" axis="0.2 0.3 0.9" pos="0.013 0.021 -0.017" stiffness="0.7" springref="0.4"/>
      <geom type="capsule" fromto="0.01 0.02 0.03 0.21 -0.07 0.05" size="0.02"/>
      <body pos="0.2 -0.07 0.04" euler="0.3 -0.2 0.7">
        <joint name="h1" axis="-0.4 0.8 0.3" pos="-0.011 0.007 0.019" damping="0.9"/>
        <joint name="s1" type="slide" axis="0.6 -0.3 0.7" pos="0.003 -0.002 0.004"/>
        <geom type="box" pos="0.05 0.01 -0.02" size="0.03 0.02 0.05" euler="0.1 0.2 0.3"/>
        <body pos="0.13 0.02 -0.03" quat="0.8 -0.2 0.4 0.3">
          <geom type="sphere" pos="0.01 -0.02 0.015" size="0.025"/>
        </body>
        <body pos="0.07 -0.05 0.02">
          <joint name="h2" axis="0.9 0.1 -0.4" pos="0.004 0.006 -0.008" stiffness="0.2"/>
          <geom type="ellipsoid" pos="0.02 0.03 -0.01" size="0.02 0.03 0.04" quat="0.7 0.1 0.6 -0.2"/>
        </body>
      </body>
    </body>
    <body pos="-0.1 0.2 0.05" euler="0.2 0.1 -0.3">
      <joint name="sx" type="slide" axis="0.8 0.5 -0.3" damping="0.1"/>
      <joint name="sy" type="slide" axis="-0.2 0.9 0.4" stiffness="1.3" armature="0"/>
      <geom type="sphere" size="0.03" pos="0.01 0.02 -0.01"/>
    </body>
  </worldbody>
  <actuator>
    <motor joint="h0" gear="3.7" ctrllimited="true" ctrlrange="-1.1 0.9"/>
    <motor joint="h1" gear="-2.3" forcelimited="true" forcerange="-1.5 1.9"/>
    <motor joint="s1" gear="1.3"/>
    <motor joint="sx" gear="0.7" ctrllimited="true" ctrlrange="-0.5 0.6"/>
  </actuator>
</mujoco>)";

uint64_t Bits(double x) {
  uint64_t b;
  std::memcpy(&b, &x, sizeof b);
  return b;
}

// Random joint values, a tenth of them exactly 0 or -0 (MuJoCo's shortcuts and signed zeros).
double Draw(SplitMix64& rng, double scale) {
  const double u = rng.Uniform();
  if (u < 0.05) return 0.0;
  if (u < 0.1) return -0.0;
  return rng.Uniform(-scale, scale);
}

struct Tally {
  int replayed = 0, handed_back = 0;
};

// Runs `trials` random states for `steps` mj_steps each through both, and
// compares every step the replay takes with the real one.
void CompareWithMjStep(const mjModel* m, uint64_t seed, int trials, int steps, double qscale, double vscale,
                       Tally& tally, bool avx2 = true) {
  Rk4Replay replay(m, avx2);
  mjData* d = mj_makeData(m);
  SplitMix64 rng(seed);
  const int nv = m->nv, nu = m->nu, nbody = m->nbody;
  std::vector<double> q(nv), v(nv), w(nv), ctrl(nu);
  for (int trial = 0; trial < trials && !testing::Test::HasFatalFailure(); ++trial) {
    mj_resetData(m, d);
    for (int j = 0; j < m->njnt; ++j) {  // a limited joint within 1.05 of its range (some beyond it)
      const double scale = m->jnt_limited[j] ? 1.05 * std::max(-m->jnt_range[2 * j], m->jnt_range[2 * j + 1]) : qscale;
      const int i = m->jnt_qposadr[j];
      d->qpos[i] = q[i] = Draw(rng, scale);
      // slides a tenth as fast (the reacher's target would leave its range at once)
      d->qvel[i] = v[i] = Draw(rng, m->jnt_type[j] == mjJNT_SLIDE ? 0.1 * vscale : vscale);
    }
    for (int i = 0; i < nu; ++i) d->ctrl[i] = ctrl[i] = Draw(rng, 1.5);  // beyond the control ranges too
    for (int i = 0; i < nv; ++i) w[i] = d->qacc_warmstart[i];
    double t = d->time;
    for (int s = 0; s < steps; ++s) {
      const bool replayed = replay.Step(q.data(), v.data(), &t, w.data(), ctrl.data());
      mj_step(m, d);
      if (!replayed) {  // take mj_step's state and go on
        ++tally.handed_back;
        for (int i = 0; i < nv; ++i) {
          q[i] = d->qpos[i];
          v[i] = d->qvel[i];
          w[i] = d->qacc_warmstart[i];
        }
        t = d->time;
        continue;
      }
      ++tally.replayed;
      for (int i = 0; i < nv; ++i) {
        ASSERT_EQ(Bits(q[i]), Bits(d->qpos[i])) << "qpos " << i << " trial " << trial << " step " << s;
        ASSERT_EQ(Bits(v[i]), Bits(d->qvel[i])) << "qvel " << i << " trial " << trial << " step " << s;
        ASSERT_EQ(Bits(w[i]), Bits(d->qacc_warmstart[i])) << "qacc_warmstart " << i << " trial " << trial;
      }
      ASSERT_EQ(Bits(t), Bits(d->time));
      for (int k = 0; k < 3 * nbody; ++k) {
        ASSERT_EQ(Bits(replay.xpos()[k]), Bits(d->xpos[k])) << "xpos " << k << " trial " << trial << " step " << s;
      }
    }
  }
  mj_deleteData(d);
}

// Both instruction sets: AVX2 where this CPU has it, and the baseline (SSE2).
class Rk4ReplayOn : public testing::TestWithParam<bool> {};
INSTANTIATE_TEST_SUITE_P(InstructionSets, Rk4ReplayOn, testing::Values(true, false),
                         [](const testing::TestParamInfo<bool>& p) { return p.param ? "Avx2" : "Baseline"; });

TEST_P(Rk4ReplayOn, ReacherStepsAreMjStepsBitForBit) {
  const mjModel* m = ReacherModel();
  ASSERT_EQ(Rk4Replay::Unsupported(m), "");
  if (GetParam() && !Rk4Replay(m).uses_avx2()) GTEST_SKIP() << "this CPU has no AVX2";
  // joint1's limit (+-3) is in reach of some states: those steps go to mj_step
  Tally tally;
  CompareWithMjStep(m, 7, 3000, 4, 3.2, 20.0, tally, GetParam());
  EXPECT_GT(tally.replayed, 9000);
  EXPECT_GT(tally.handed_back, 100) << "states at joint1's limit";
}

TEST_P(Rk4ReplayOn, GenericTreeStepsAreMjStepsBitForBit) {
  mjModel* m = LoadBuiltinMjcf("generic_tree.xml", kGenericTree);
  ASSERT_NE(m, nullptr);
  ASSERT_EQ(Rk4Replay::Unsupported(m), "");
  ASSERT_EQ(m->nv, 6);  // h0, h1, s1, h2 and the free-standing body's two slides
  Tally tally;
  CompareWithMjStep(m, 11, 3000, 3, 2.0, 6.0, tally, GetParam());
  EXPECT_EQ(tally.handed_back, 0);
  EXPECT_EQ(tally.replayed, 9000);
  mj_deleteModel(m);
}

// Four lanes at once, one of them at joint1's limit: the other three are
// stepped as Step steps each alone, the fourth is left for mj_step.
TEST_P(Rk4ReplayOn, LanesAreIndependent) {
  const mjModel* m = ReacherModel();
  Rk4Replay lanes(m, GetParam()), alone(m, GetParam());
  double q[4][4] = {{0.1, 0.2, 0.05, -0.1}, {-2.0, 1.5, 0.1, 0.1}, {0.3, 3.05, 0.0, 0.2}, {2.5, -0.4, -0.1, 0.0}};
  double v[4][4] = {{1, -2, 0, 0}, {0.5, 3, 0, 0}, {0, 0, 0, 0}, {-4, 0.25, 0, 0}};
  double w[4][4] = {}, t[4] = {0, 0.5, 1, 1.5};
  const double ctrl[4][2] = {{0.3, -0.2}, {-1, 1}, {0.5, 0.5}, {0.0, -0.0}};
  double q1[4][4], v1[4][4], w1[4][4], t1[4];
  std::memcpy(q1, q, sizeof q);
  std::memcpy(v1, v, sizeof v);
  std::memcpy(w1, w, sizeof w);
  std::memcpy(t1, t, sizeof t);
  Rk4Replay::State states[4];
  for (int l = 0; l < 4; ++l) states[l] = {q[l], v[l], &t[l], w[l], ctrl[l]};
  EXPECT_EQ(lanes.StepLanes(states, 4), 0b1011u) << "lane 2 is beyond joint1's limit";
  for (int l = 0; l < 4; ++l) {
    SCOPED_TRACE("lane " + std::to_string(l));
    const bool stepped = alone.Step(q1[l], v1[l], &t1[l], w1[l], ctrl[l]);
    EXPECT_EQ(stepped, l != 2);
    for (int i = 0; i < 4; ++i) {
      EXPECT_EQ(Bits(q[l][i]), Bits(q1[l][i]));
      EXPECT_EQ(Bits(v[l][i]), Bits(v1[l][i]));
      EXPECT_EQ(Bits(w[l][i]), Bits(w1[l][i]));
    }
    EXPECT_EQ(t[l], t1[l]);
    if (stepped) {
      for (int k = 0; k < 3 * m->nbody; ++k) EXPECT_EQ(Bits(lanes.xpos(l)[k]), Bits(alone.xpos()[k]));
    }
  }
  EXPECT_EQ(lanes.StepLanes(states, 2), 0b11u) << "fewer lanes than four";
  EXPECT_THROW(lanes.StepLanes(states, 5), std::invalid_argument);
  EXPECT_THROW(lanes.StepLanes(states, 0), std::invalid_argument);
}

TEST(Rk4Replay, DisableFlagsAreFollowed) {
  mjModel* m = LoadBuiltinMjcf("generic_tree.xml", kGenericTree);
  ASSERT_NE(m, nullptr);
  for (const int flag : {mjDSBL_GRAVITY, mjDSBL_PASSIVE, mjDSBL_ACTUATION, mjDSBL_CLAMPCTRL}) {
    SCOPED_TRACE("disable flag " + std::to_string(flag));
    m->opt.disableflags = mjDSBL_CONTACT | flag;
    Tally tally;
    CompareWithMjStep(m, 100 + flag, 300, 3, 2.0, 6.0, tally);
    EXPECT_EQ(tally.replayed, 900);
  }
  mj_deleteModel(m);
}

TEST(Rk4Replay, HandsBackWithoutWritingAtALimitOrABadNumber) {
  const mjModel* m = ReacherModel();
  Rk4Replay replay(m);
  const double ctrl[2] = {0.3, -0.2};
  auto untouched = [&](std::vector<double> q, std::vector<double> v, const double* c) {
    const std::vector<double> q0 = q, v0 = v;
    std::vector<double> w(4, 0.25);
    double t = 1.5;
    const bool stepped = replay.Step(q.data(), v.data(), &t, w.data(), c);
    bool same = t == 1.5;
    for (int i = 0; i < 4; ++i) same = same && Bits(q[i]) == Bits(q0[i]) && Bits(v[i]) == Bits(v0[i]) && w[i] == 0.25;
    return !stepped && same;
  };
  const std::vector<double> rest = {0.1, 0.2, 0.05, -0.1}, still(4, 0.0);
  EXPECT_TRUE(untouched({0.1, 3.05, 0.05, -0.1}, still, ctrl)) << "beyond joint1's limit";
  EXPECT_TRUE(untouched({0.1, 2.999, 0.05, -0.1}, {0, 30, 0, 0}, ctrl)) << "reaching it within the step's stages";
  EXPECT_TRUE(untouched({std::nan(""), 0.2, 0.05, -0.1}, still, ctrl)) << "NaN qpos: mj_step resets";
  EXPECT_TRUE(untouched(rest, {2e10, 0, 0, 0}, ctrl)) << "qvel beyond mjMAXVAL";
  const double bad_ctrl[2] = {std::nan(""), 0.0};
  EXPECT_TRUE(untouched(rest, still, bad_ctrl)) << "a NaN control: MuJoCo's warning";
  mjcb_control = [](const mjModel*, mjData*) {};
  EXPECT_TRUE(untouched(rest, still, ctrl)) << "a control callback";
  mjcb_control = nullptr;
  EXPECT_FALSE(untouched(rest, still, ctrl)) << "and an ordinary state is stepped";
}

TEST(Rk4Replay, UnsupportedModelsAreNamed) {
  struct Case {
    const char* xml;
    const char* reason;
  };
  const Case cases[] = {
      {"<mujoco><worldbody><body><joint/><geom size='.1'/></body></worldbody></mujoco>", "not RK4"},
      {"<mujoco><option integrator='RK4'/><worldbody><body><joint type='ball'/><geom size='.1'/></body>"
       "</worldbody></mujoco>",
       "ball or free joint"},
      {"<mujoco><option integrator='RK4'/><worldbody><body><joint name='a'/><geom size='.1'/></body>"
       "</worldbody><sensor><jointpos joint='a'/></sensor></mujoco>",
       "a sensor"},
      {"<mujoco><option integrator='RK4'/><worldbody><body><joint/><geom size='.1'/></body></worldbody></mujoco>",
       "contacts enabled"},
      {"<mujoco><option integrator='RK4'><flag contact='disable'/></option><worldbody><body><joint name='a'/>"
       "<geom size='.1'/></body></worldbody><actuator><position joint='a'/></actuator></mujoco>",
       "with bias"},
      {"<mujoco><option integrator='RK4'><flag contact='disable'/></option><worldbody><body><joint name='a'/>"
       "<geom size='.1'/></body></worldbody><actuator><general joint='a' gaintype='affine' gainprm='1 2 3'/>"
       "</actuator></mujoco>",
       "without fixed gain"},
  };
  for (const Case& c : cases) {
    mjModel* m = LoadBuiltinMjcf("unsupported.xml", c.xml);
    ASSERT_NE(m, nullptr) << c.xml;
    EXPECT_THAT(Rk4Replay::Unsupported(m), HasSubstr(c.reason));
    try {
      Rk4Replay replay(m);
      ADD_FAILURE() << "expected std::invalid_argument for " << c.reason;
    } catch (const std::invalid_argument& e) {
      EXPECT_THAT(e.what(), HasSubstr(c.reason));
    }
    mj_deleteModel(m);
  }
}

}  // namespace
}  // namespace symx
