// The WidowX reach environment against the spec (shared/spec/widowx_reach.md).
#include "symx/envs/widowx_reach.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <set>
#include <thread>
#include <vector>

#include "symx/envs/mujoco_handlers.h"
#include "symx/envs/seeding.h"

namespace symx {
namespace {

using ::testing::HasSubstr;

TEST(WidowXModel, BuiltinMjcfLoadsWithoutWarnings) {
  TakeMujocoWarnings();
  auto model = WidowXModel::Load();
  ASSERT_NE(model, nullptr);
  WidowXKinematics fk(model);
  const double q[kNumJoints] = {0.3, -0.2, 0.1, 0.4, 0.0};
  fk.EndEffector(q);
  EXPECT_THAT(TakeMujocoWarnings(), ::testing::IsEmpty());
}

TEST(WidowXModel, MissingFileIsAnErrorNamingIt) {
  try {
    WidowXModel::Load("/nonexistent/widowx.xml");
    FAIL() << "expected MujocoError";
  } catch (const MujocoError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/widowx.xml"));
  }
}

// An MJCF text written to the test's temp folder; returns its path.
// (per process: ctest runs this binary's tests again as *.baseline, at the same time under -j)
std::string WriteMjcf(const std::string& file, const std::string& xml) {
  const std::string path = testing::TempDir() + "/symx_widowx_" + std::to_string(::getpid()) + "_" + file;
  std::ofstream(path) << xml;
  return path;
}

TEST(WidowXModel, ModelWithoutEeSiteIsRejected) {
  const std::string path = WriteMjcf("no_site.xml",
      "<mujoco><worldbody><body><joint name='joint_1'/><joint name='joint_2'/>"
      "<joint name='joint_3'/><joint name='joint_4'/><joint name='joint_5'/>"
      "<geom size='0.1'/></body></worldbody></mujoco>");
  try {
    WidowXModel::Load(path);
    FAIL() << "expected MujocoError";
  } catch (const MujocoError& e) {
    EXPECT_THAT(e.what(), HasSubstr("site named 'ee'"));
    EXPECT_THAT(e.what(), HasSubstr(path));
  }
}

TEST(WidowXKinematics, CheckValuesOfTheSpec) {
  WidowXKinematics fk;
  const double zero[kNumJoints] = {0, 0, 0, 0, 0};
  auto ee = fk.EndEffector(zero);
  EXPECT_NEAR(ee[0], 0.30478, 1e-6);
  EXPECT_NEAR(ee[1], 0.0, 1e-6);
  EXPECT_NEAR(ee[2], 0.26703, 1e-6);

  ee = fk.EndEffector(kStartPose.data());
  EXPECT_NEAR(ee[0], 0.0055931, 1e-6);
  EXPECT_NEAR(ee[1], 0.0000858, 1e-6);
  EXPECT_NEAR(ee[2], 0.3641368, 1e-6);
}

TEST(WidowXKinematics, WristRollDoesNotMoveTheEndEffector) {
  WidowXKinematics fk;
  double q[kNumJoints] = {0.4, -0.7, 0.9, -0.3, 0.0};
  const auto a = fk.EndEffector(q);
  q[4] = 2.5;
  const auto b = fk.EndEffector(q);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(a[k], b[k], 1e-12);
}

// The EE chain replay (only the EE's bodies posed, MuJoCo's arithmetic
// inline) gives mj_kinematics' site_xpos bit for bit, over random joints
// beyond the limits, some exactly 0 (MuJoCo's shortcut for a zero angle),
// tiny or a multiple of pi/2.
// EndEffectors (four joint vectors in SIMD lanes, where the CPU has AVX2) gives
// each of them EndEffector's bits; n = 1..4 vectors.
void ExpectLanesEqualChain(WidowXKinematics& fk, const double (*q)[kNumJoints], int n, const char* what) {
  const double* vectors[4];
  std::array<double, 3> lanes[4];
  for (int l = 0; l < n; ++l) vectors[l] = q[l];
  fk.EndEffectors(vectors, n, lanes);
  for (int l = 0; l < n; ++l) {
    const auto one = fk.EndEffector(q[l]);
    for (int k = 0; k < 3; ++k) {
      if (std::isnan(one[k])) {
        EXPECT_TRUE(std::isnan(lanes[l][k])) << what << " lane " << l << " axis " << k;
      } else {
        ASSERT_EQ(std::memcmp(&lanes[l][k], &one[k], sizeof(double)), 0)
            << what << " lane " << l << " of " << n << " axis " << k << ": " << lanes[l][k] << " vs " << one[k];
      }
    }
  }
}

void ExpectChainEqualsFullKinematics(std::shared_ptr<const WidowXModel> model) {
  WidowXKinematics fk(std::move(model));
  SplitMix64 rng(7);
  const double special[] = {0.0, -0.0, 1e-300, -1e-17, M_PI_2, -M_PI, 2 * M_PI};
  double group[4][kNumJoints];
  for (int trial = 0; trial < 20000; ++trial) {
    double* q = group[trial % 4];
    for (int j = 0; j < kNumJoints; ++j) {
      q[j] = rng.Uniform(-4.0, 4.0);
      if (trial % 2 == 1 && rng.Uniform(0.0, 1.0) < 0.3) q[j] = special[trial % 7];
    }
    const auto chain = fk.EndEffector(q);
    const auto full = fk.EndEffectorFullKinematics(q);
    for (int k = 0; k < 3; ++k) ASSERT_EQ(chain[k], full[k]) << "trial " << trial << " axis " << k;
    if (trial % 4 == 3) ExpectLanesEqualChain(fk, group, 1 + (trial / 4) % 4, "random joints");
  }
  // a NaN or infinite joint: NaN where MuJoCo gives NaN (no shortcut hides it)
  for (const double bad : {std::nan(""), std::numeric_limits<double>::infinity()}) {
    for (int j = 0; j < kNumJoints; ++j) {
      double q[kNumJoints] = {0.1, -0.2, 0.3, -0.4, 0.5};
      q[j] = bad;
      const auto chain = fk.EndEffector(q);
      const auto full = fk.EndEffectorFullKinematics(q);
      for (int k = 0; k < 3; ++k) {
        EXPECT_EQ(std::isnan(chain[k]), std::isnan(full[k])) << "joint " << j << " axis " << k;
        if (!std::isnan(full[k])) {
          EXPECT_EQ(chain[k], full[k]) << "joint " << j << " axis " << k;
        }
      }
      // beside three finite vectors in the other lanes, which it must not touch
      double mixed[4][kNumJoints] = {{0.2, -0.1, 0.4, 0.3, -0.2}, {0}, {-1.0, 0.5, -0.5, 1.5, 0.25}, {3, 2, 1, 0, -1}};
      std::copy(q, q + kNumJoints, mixed[1]);
      ExpectLanesEqualChain(fk, mixed, 4, "a bad joint in lane 1");
    }
  }
}

TEST(WidowXKinematics, ChainReplayIsMjKinematicsBitForBit) {
  auto model = WidowXModel::Load();
  EXPECT_EQ(model->ee_chain().size(), 7u);  // arm_base_link .. gripper_rail_link
  ExpectChainEqualsFullKinematics(model);
}

TEST(WidowXKinematics, ChainReplayHandlesOffsetJointsSlidesAndSiteOffsets) {
  // joints away from their body's origin, a slide, a rotated body, a site off its body's frame
  const std::string path = WriteMjcf("chain.xml",
      "<mujoco><worldbody><body name='goal' mocap='true'/>"
      "<body pos='0 0 0.1' quat='0.9 0.1 0.3 0.2'><joint name='joint_1' axis='0 0 1' pos='0.01 0 0'/>"
      "<geom size='0.02'/><body pos='0.05 0 0.1'><joint type='slide' axis='1 0 0'/>"
      "<joint name='joint_2' axis='0 1 0' pos='0 0.02 0.03'/><geom size='0.02'/>"
      "<body pos='0 0 0.1' euler='0.3 0.2 0.1'><joint name='joint_3' axis='1 1 0'/>"
      "<joint name='joint_4' axis='0 1 0'/><joint name='joint_5' axis='0 0 1' pos='0 0 0.01'/>"
      "<geom size='0.02'/><site name='ee' pos='0.01 0.02 0.05' quat='0.7 0.7 0 0'/>"
      "</body></body></body></worldbody></mujoco>");
  auto model = WidowXModel::Load(path);
  EXPECT_EQ(model->ee_chain().size(), 3u);
  ExpectChainEqualsFullKinematics(model);
}

TEST(WidowXKinematics, ChainReplayOnGenericGeometry) {
  // no zero in any position, axis or quaternion, so that every operation of the replay shows in the
  // bits; but joint_1 at -0 (not +0: no shortcut)
  const std::string path = WriteMjcf("generic.xml",
      "<mujoco><worldbody><body name='goal' mocap='true'/>"
      "<body pos='0.013 -0.021 0.1' quat='0.9 0.1 0.3 0.2'>"
      "<joint name='joint_1' axis='0.3 -0.2 0.9' pos='-0 0 0'/><geom size='0.02'/>"
      "<body pos='0.05 0.017 0.1' quat='0.8 -0.3 0.2 0.4'><joint type='slide' axis='0.7 0.2 -0.1'/>"
      "<joint name='joint_2' axis='-0.1 0.9 0.3' pos='0.019 0.023 0.031'/><geom size='0.02'/>"
      "<body pos='0.021 -0.032 0.1' euler='0.3 0.2 0.1'>"
      "<joint name='joint_3' axis='1 1 0.2' pos='-0.012 0.014 0.016'/>"
      "<joint name='joint_4' axis='0.1 1 -0.3' pos='0.005 -0.006 0.007'/>"
      "<joint name='joint_5' axis='0.2 -0.3 1' pos='0.009 0.008 0.01'/><geom size='0.02'/>"
      "<site name='ee' pos='0.011 0.023 0.052' quat='0.7 0.7 0.1 0'/>"
      "</body></body></body></worldbody></mujoco>");
  ExpectChainEqualsFullKinematics(WidowXModel::Load(path));
}

TEST(WidowXKinematics, ChainReplayOfASiteAtItsBodysCentreOfMass) {
  // the site sits on its body's inertial frame (MuJoCo's sameframe 2: site_xpos is the body's xipos)
  const std::string path = WriteMjcf("com_site.xml",
      "<mujoco><worldbody><body name='goal' mocap='true'/>"
      "<body pos='0 0 0.1'><joint name='joint_1' axis='0 0 1'/><geom size='0.02'/>"
      "<body pos='0.05 0 0.1'><joint name='joint_2' axis='0 1 0'/><geom size='0.02'/>"
      "<body pos='0 0 0.1'><joint name='joint_3' axis='1 0 0'/><joint name='joint_4' axis='0 1 0'/>"
      "<joint name='joint_5' axis='0 0 1'/><geom pos='0.05 0 0' size='0.02'/>"
      "<site name='ee' pos='0.05 0 0'/></body></body></body></worldbody></mujoco>");
  auto model = WidowXModel::Load(path);
  ASSERT_EQ(model->model()->site_sameframe[model->ee_site()], 2);
  ExpectChainEqualsFullKinematics(model);
}

TEST(WidowXKinematics, ChainReplayOfASiteAtTheOriginOfAJointsBody) {
  // the site is its body's frame (sameframe 1) and that body has the joints: a NaN joint must
  // show in the site's position, as in mj_kinematics, though the frame's origin does not move
  const std::string path = WriteMjcf("origin_site.xml",
      "<mujoco><worldbody><body name='goal' mocap='true'/>"
      "<body pos='0 0 0.1'><joint name='joint_1' axis='0 0 1'/><joint name='joint_2' axis='0 1 0'/>"
      "<joint name='joint_3' axis='1 0 0'/><joint name='joint_4' axis='0 1 0'/>"
      "<joint name='joint_5' axis='0 0 1'/><geom size='0.02'/><site name='ee'/>"
      "</body></worldbody></mujoco>");
  auto model = WidowXModel::Load(path);
  ASSERT_EQ(model->model()->site_sameframe[model->ee_site()], 1);
  ExpectChainEqualsFullKinematics(model);
}

TEST(WidowXKinematics, ABallJointOnTheChainFallsBackToMjKinematics) {
  const std::string path = WriteMjcf("ball.xml",
      "<mujoco><worldbody><body name='goal' mocap='true'/><body><joint type='ball'/><geom size='0.1'/>"
      "<body pos='0 0 0.1'><joint name='joint_1'/><joint name='joint_2'/><joint name='joint_3'/><joint name='joint_4'/>"
      "<joint name='joint_5'/><geom size='0.1'/><site name='ee' pos='0 0 0.2'/></body></body>"
      "</worldbody></mujoco>");
  auto model = WidowXModel::Load(path);
  EXPECT_TRUE(model->ee_chain().empty());
  ExpectChainEqualsFullKinematics(model);
}

TEST(WidowXReachBatch, ObservationLayoutIndexByIndex) {
  WidowXReachBatch env(1);
  const double q[kNumJoints] = {0.1, -0.2, 0.3, -0.4, 0.5};
  const double goal[3] = {0.05, -0.1, 0.3};
  env.SetState(0, q, goal);
  WidowXKinematics fk;
  const auto ee = fk.EndEffector(q);
  const float* o = env.observation(0);
  for (int k = 0; k < 3; ++k) {
    EXPECT_FLOAT_EQ(o[0 + k], static_cast<float>(ee[k] - kShoulder[k])) << "index " << k;
    EXPECT_FLOAT_EQ(o[3 + k], static_cast<float>(ee[k] - goal[k])) << "index " << 3 + k;
    EXPECT_FLOAT_EQ(o[6 + k], static_cast<float>(goal[k])) << "index " << 6 + k;
  }
  for (int j = 0; j < kNumJoints; ++j) {
    EXPECT_FLOAT_EQ(o[9 + j], static_cast<float>(q[j])) << "index " << 9 + j;
  }
  EXPECT_EQ(o[14], 0.0f);
  EXPECT_NEAR(env.distance(0), std::hypot(ee[0] - goal[0], ee[1] - goal[1], ee[2] - goal[2]),
              1e-12);
}

TEST(WidowXReachBatch, ActionScalingAndBothClips) {
  WidowXReachBatch env(1);
  const double q[kNumJoints] = {0.0, 0.0, 0.0, 0.0, 0.0};
  const double goal[3] = {0.0, 0.0, 0.3};
  env.SetState(0, q, goal);
  // in-range action: dq = a * scale; a[5] (gripper) moves nothing observed
  const float a1[kActDim] = {1.0f, -1.0f, 0.5f, 2.0f, -2.0f, 2.0f};
  env.StepOne(0, a1);
  EXPECT_NEAR(env.joints(0)[0], 0.025, 1e-12);
  EXPECT_NEAR(env.joints(0)[1], -0.0125, 1e-12);
  EXPECT_NEAR(env.joints(0)[2], 0.00625, 1e-12);
  EXPECT_NEAR(env.joints(0)[3], 0.025, 1e-12);
  EXPECT_NEAR(env.joints(0)[4], -0.05, 1e-12);

  // action clip: |a| > 2 acts as 2
  env.SetState(0, q, goal);
  const float a2[kActDim] = {10.0f, -7.0f, 2.5f, -100.0f, 3.0f, 0.0f};
  env.StepOne(0, a2);
  EXPECT_NEAR(env.joints(0)[0], 0.05, 1e-12);
  EXPECT_NEAR(env.joints(0)[1], -0.025, 1e-12);
  EXPECT_NEAR(env.joints(0)[2], 0.025, 1e-12);
  EXPECT_NEAR(env.joints(0)[3], -0.025, 1e-12);
  EXPECT_NEAR(env.joints(0)[4], 0.05, 1e-12);

  // joint clip at +-3.2
  const double near_limit[kNumJoints] = {3.19, -3.19, 3.19, -3.19, 3.19};
  env.SetState(0, near_limit, goal);
  const float a3[kActDim] = {2.0f, -2.0f, 2.0f, -2.0f, 2.0f, 0.0f};
  env.StepOne(0, a3);
  for (int j = 0; j < kNumJoints; ++j) {
    EXPECT_DOUBLE_EQ(std::abs(env.joints(0)[j]), kJointLimit) << "joint " << j;
  }
}

TEST(WidowXReachBatch, NanActionIsAnErrorNamingSlotAndComponent) {
  WidowXReachBatch env(3);
  env.ResetAll(1, 0);
  std::vector<float> actions(3 * kActDim, 0.5f), rewards(3);
  actions[1 * kActDim + 2] = std::numeric_limits<float>::quiet_NaN();
  try {
    env.Step(actions.data(), rewards.data());
    FAIL() << "expected BadActionError";
  } catch (const BadActionError& e) {
    EXPECT_EQ(e.env(), 1);
    EXPECT_EQ(e.index(), 2);
    EXPECT_THAT(e.what(), HasSubstr("env slot 1: action[2] is NaN"));
  }
  // checked before anything moved: no slot stepped, not even slot 0
  for (int i = 0; i < 3; ++i) EXPECT_EQ(env.step_count(i), 0) << i;
  // the gripper component too, and StepOne
  float one[kActDim] = {0, 0, 0, 0, 0, std::numeric_limits<float>::quiet_NaN()};
  EXPECT_THROW(env.StepOne(2, one), BadActionError);
  EXPECT_EQ(env.step_count(2), 0);
  // +-inf are numbers: clipped to the bounds like any large action
  WidowXReachBatch inf_env(1), two_env(1);
  const float inf = std::numeric_limits<float>::infinity();
  const float a_inf[kActDim] = {inf, -inf, inf, -inf, inf, 0.0f};
  const float a_two[kActDim] = {2.0f, -2.0f, 2.0f, -2.0f, 2.0f, 0.0f};
  inf_env.StepOne(0, a_inf);
  two_env.StepOne(0, a_two);
  for (int j = 0; j < kNumJoints; ++j) EXPECT_EQ(inf_env.joints(0)[j], two_env.joints(0)[j]);
}

TEST(WidowXReachBatch, RewardOnBothSidesOfOneMillimetre) {
  EXPECT_FLOAT_EQ(ReachReward(0.0011), -0.0011f);
  EXPECT_FLOAT_EQ(ReachReward(0.001), -0.001f);
  EXPECT_FLOAT_EQ(ReachReward(0.00099), 1.0f);
  EXPECT_FLOAT_EQ(ReachReward(0.25), -0.25f);

  // through the environment: put the goal exactly where the EE will be
  WidowXReachBatch env(1);
  WidowXKinematics fk;
  const double q[kNumJoints] = {0.2, -0.5, 0.6, -0.1, 0.0};
  auto ee = fk.EndEffector(q);
  const double goal_at[3] = {ee[0] + 0.0005, ee[1], ee[2]};
  env.SetState(0, q, goal_at);
  const float zero[kActDim] = {0, 0, 0, 0, 0, 0};
  EXPECT_FLOAT_EQ(env.StepOne(0, zero), 1.0f);
  const double goal_far[3] = {ee[0] + 0.002, ee[1], ee[2]};
  env.SetState(0, q, goal_far);
  EXPECT_NEAR(env.StepOne(0, zero), -0.002f, 1e-7);
}

TEST(WidowXReachBatch, EpisodesLastExactlyOneHundredSteps) {
  WidowXReachBatch env(2);
  env.ResetAll(3, 0);
  std::vector<float> actions(2 * kActDim, 0.0f), rewards(2);
  for (int t = 0; t < kEpisodeSteps; ++t) {
    EXPECT_FALSE(env.done(0)) << "step " << t;
    env.Step(actions.data(), rewards.data());
  }
  EXPECT_TRUE(env.done(0));
  EXPECT_TRUE(env.done(1));
  EXPECT_EQ(env.step_count(0), 100);
  EXPECT_THROW(env.Step(actions.data(), rewards.data()), std::logic_error);
  env.Reset(0, 3, 7);
  EXPECT_FALSE(env.done(0));
  EXPECT_EQ(env.step_count(0), 0);
}

TEST(WidowXReachBatch, FixedStartAndGoalBox) {
  WidowXReachBatch env(200);
  env.ResetAll(11, 0);
  std::set<float> goal_x;
  for (int i = 0; i < env.num_envs(); ++i) {
    for (int j = 0; j < kNumJoints; ++j) EXPECT_DOUBLE_EQ(env.joints(i)[j], kStartPose[j]);
    for (int k = 0; k < 3; ++k) {
      EXPECT_GE(env.goal(i)[k], kGoalLow[k]);
      EXPECT_LT(env.goal(i)[k], kGoalHigh[k]);
    }
    goal_x.insert(static_cast<float>(env.goal(i)[0]));
  }
  EXPECT_EQ(goal_x.size(), 200u) << "goals should differ between episodes";
}

// Runs `episodes` episodes of seed `seed` with `batch` environments side by
// side and a state-dependent action, returning every observation and reward.
std::vector<float> Trajectories(int batch, int episodes, uint64_t seed, StartMode start) {
  WidowXReachOptions options;
  options.start = start;
  WidowXReachBatch env(batch, options);
  std::vector<float> out;
  std::vector<float> actions(batch * kActDim), rewards(batch);
  for (int first = 0; first < episodes; first += batch) {
    env.ResetAll(seed, first);
    for (int t = 0; t < kEpisodeSteps; ++t) {
      for (int i = 0; i < batch; ++i) {
        for (int k = 0; k < kActDim; ++k) {
          actions[i * kActDim + k] = std::sin(10.0f * env.observation(i)[3 + (k % 3)] + k);
        }
      }
      env.Step(actions.data(), rewards.data());
      for (int i = 0; i < batch; ++i) {
        out.insert(out.end(), env.observation(i), env.observation(i) + kObsDim);
        out.push_back(rewards[i]);
      }
    }
  }
  // reorder to episode-major so that batch sizes compare
  std::vector<float> by_episode(out.size());
  const int row = kObsDim + 1;
  int index = 0;
  for (int first = 0; first < episodes; first += batch) {
    for (int t = 0; t < kEpisodeSteps; ++t) {
      for (int i = 0; i < batch; ++i, ++index) {
        const int episode = first + i;
        std::copy(out.begin() + index * row, out.begin() + (index + 1) * row,
                  by_episode.begin() + (episode * kEpisodeSteps + t) * row);
      }
    }
  }
  return by_episode;
}

TEST(WidowXReachBatch, SameSeedSameEpisodesWhateverTheBatchSize) {
  for (StartMode start : {StartMode::kFixed, StartMode::kRandomBase}) {
    const auto alone = Trajectories(1, 4, 42, start);
    const auto batched = Trajectories(4, 4, 42, start);
    const auto pairs = Trajectories(2, 4, 42, start);
    EXPECT_EQ(alone, batched) << StartModeName(start);
    EXPECT_EQ(alone, pairs) << StartModeName(start);
    EXPECT_NE(alone, Trajectories(4, 4, 43, start)) << "another seed, other episodes";
  }
}

TEST(WidowXReachBatch, AStepOfTheBatchIsEachSlotsStepOne) {
  // Step poses four slots at once (widowx_lanes.h); StepOne poses one: the same bits for
  // 7 slots (a group of four and one of three), clipped and unclipped actions
  WidowXReachOptions options;
  options.start = StartMode::kRandomBase;
  WidowXReachBatch batch(7, options), single(7, options);
  batch.ResetAll(5, 0);
  single.ResetAll(5, 0);
  SplitMix64 rng(11);
  std::vector<float> actions(7 * kActDim), rewards(7);
  for (int t = 0; t < kEpisodeSteps; ++t) {
    for (float& a : actions) a = static_cast<float>(rng.Uniform(-3.0, 3.0));
    batch.Step(actions.data(), rewards.data());
    for (int i = 0; i < 7; ++i) {
      const float one = single.StepOne(i, actions.data() + i * kActDim);
      ASSERT_EQ(std::memcmp(&one, &rewards[i], sizeof(float)), 0) << "step " << t << " slot " << i;
      ASSERT_EQ(std::memcmp(batch.observation(i), single.observation(i), kObsDim * sizeof(float)), 0)
          << "step " << t << " slot " << i;
      double a[2], b[2];
      batch.Metrics(i, a);
      single.Metrics(i, b);
      ASSERT_EQ(std::memcmp(a, b, sizeof(a)), 0) << "step " << t << " slot " << i;
    }
  }
}

TEST(WidowXReachBatch, RandomBaseStartsFallInTheirRangeAndVary) {
  WidowXReachOptions options;
  options.start = StartMode::kRandomBase;
  WidowXReachBatch wide(500, options);
  wide.ResetAll(5, 0);
  double low = 10, high = -10;
  for (int i = 0; i < wide.num_envs(); ++i) {
    const double q1 = wide.joints(i)[0];
    EXPECT_GE(q1, -M_PI);
    EXPECT_LT(q1, M_PI);
    low = std::min(low, q1);
    high = std::max(high, q1);
    for (int j = 1; j < kNumJoints; ++j) EXPECT_DOUBLE_EQ(wide.joints(i)[j], kStartPose[j]);
    EXPECT_FLOAT_EQ(wide.observation(i)[9], static_cast<float>(q1));
  }
  EXPECT_LT(low, -2.8);
  EXPECT_GT(high, 2.8);

  options.base_low = 0.5;
  options.base_high = 0.75;
  WidowXReachBatch narrow(100, options);
  narrow.ResetAll(5, 0);
  std::set<double> seen;
  for (int i = 0; i < narrow.num_envs(); ++i) {
    EXPECT_GE(narrow.joints(i)[0], 0.5);
    EXPECT_LT(narrow.joints(i)[0], 0.75);
    seen.insert(narrow.joints(i)[0]);
  }
  EXPECT_EQ(seen.size(), 100u);
}

TEST(WidowXReachBatch, RejectsBadOptions) {
  EXPECT_THROW(WidowXReachBatch(0), std::invalid_argument);
  WidowXReachOptions options;
  options.base_low = 1.0;
  options.base_high = 0.0;
  EXPECT_THROW(WidowXReachBatch(1, options), std::invalid_argument);
  EXPECT_EQ(ParseStartMode("random_base"), StartMode::kRandomBase);
  EXPECT_THROW(ParseStartMode("fix"), std::invalid_argument);
}

// ---- seeding: evaluation streams pinned, training streams apart ----

TEST(Seeding, EvaluationStreamsAreExactlyAsPublished) {
  // docs/envs.md's EpisodeStream; outside implementations reproduce these
  SplitMix64 a = EpisodeStream(0, 0);
  EXPECT_EQ(a.Next(), 0x271DA77974B3218EULL);
  EXPECT_EQ(a.Next(), 0xDC6139453637766CULL);
  SplitMix64 b = EpisodeStream(1000, 7);
  EXPECT_EQ(b.Next(), 0x903FB7AB45A22A0CULL);
  EXPECT_EQ(b.Next(), 0xC204B20AEAB92514ULL);
  SplitMix64 c = EpisodeStream(3, 1ULL << 40);
  EXPECT_EQ(c.Next(), 0xBB26877ED80A990AULL);
  EXPECT_EQ(c.Next(), 0xDAAC803363156B62ULL);
}

TEST(Seeding, TrainingEpisodesAreNoEvaluationEpisodes) {
  // no training episode of seeds 0-99 (episodes 0-199) is an evaluation
  // episode of run seeds 0-1999 (episodes 0-199): compare their first draws
  std::set<uint64_t> eval;
  for (uint64_t s = 0; s < 2000; ++s) {
    for (uint64_t k = 0; k < 200; ++k) eval.insert(EpisodeStream(s, k).Next());
  }
  for (uint64_t s = 0; s < 100; ++s) {
    for (uint64_t k = 0; k < 200; ++k) {
      ASSERT_EQ(eval.count(TrainingEpisodeStream(s, k).Next()), 0u) << "seed " << s << " episode " << k;
    }
  }
  // and the env's two resets follow them
  WidowXReachBatch env(2);
  env.Reset(0, 5, 3);
  env.ResetTraining(1, 5, 3);
  SplitMix64 t = TrainingEpisodeStream(5, 3);
  EXPECT_EQ(env.goal(1)[0], t.Uniform(kGoalLow[0], kGoalHigh[0]));
  EXPECT_NE(env.goal(0)[0], env.goal(1)[0]);
}

// ---- MuJoCo errors: longjmp to the guard, then a C++ exception ----

// A copy of the built-in model (its own, so that a test may corrupt it).
struct ModelCopy {
  mjModel* m = nullptr;
  ModelCopy() {
    struct Args {
      const mjModel* src;
      mjModel* out;
    } args{WidowXModel::Load()->model(), nullptr};
    CallMujoco("mj_copyModel", [](void* p) {
      auto* a = static_cast<Args*>(p);
      a->out = mj_copyModel(nullptr, a->src);
    }, &args);
    m = args.out;
  }
  ~ModelCopy() { mj_deleteModel(m); }
};

struct DataArgs {
  const mjModel* m;
  mjData* d;
};
void MakeData(void* p) {
  auto* a = static_cast<DataArgs*>(p);
  a->d = mj_makeData(a->m);
}
void Kinematics(void* p) {
  auto* a = static_cast<DataArgs*>(p);
  mj_kinematics(a->m, a->d);
}

TEST(MujocoErrors, AnErrorInsideMjKinematicsBecomesMujocoError) {
  ModelCopy copy;
  DataArgs args{copy.m, nullptr};
  CallMujoco("mj_makeData", MakeData, &args);
  ASSERT_NE(args.d, nullptr);
  copy.m->jnt_type[0] = 99;  // MuJoCo: mju_error_i("Unknown joint type %d")
  try {
    CallMujoco("mj_kinematics", Kinematics, &args);
    FAIL() << "expected MujocoError";
  } catch (const MujocoError& e) {
    EXPECT_STREQ(e.what(), "mj_kinematics: MuJoCo error: Unknown joint type 99");
  }
  // the guard is gone and the thread goes on: a good call works
  copy.m->jnt_type[0] = mjJNT_HINGE;
  CallMujoco("mj_kinematics", Kinematics, &args);
  mj_deleteData(args.d);
  // and the env's own calls still work
  WidowXKinematics fk;
  const double q[kNumJoints] = {0.0, 0.0, 0.0, 0.0, 0.0};
  EXPECT_TRUE(std::isfinite(fk.EndEffector(q)[2]));
}

TEST(MujocoErrors, GuardsNestAndBelongToTheirThread) {
  ModelCopy copy;
  DataArgs args{copy.m, nullptr};
  CallMujoco("mj_makeData", MakeData, &args);
  copy.m->jnt_type[0] = 77;
  struct Outer {
    DataArgs* inner;
    bool caught;
  } outer{&args, false};
  // an error in an inner guard goes to the inner guard, and the outer call goes on
  CallMujoco("outer", [](void* p) {
    auto* o = static_cast<Outer*>(p);
    try {
      CallMujoco("inner", Kinematics, o->inner);
    } catch (const MujocoError&) {
      o->caught = true;
    }
  }, &outer);
  EXPECT_TRUE(outer.caught);
  // another thread's error is that thread's
  std::string other;
  std::thread t([&] {
    try {
      CallMujoco("thread", Kinematics, &args);
    } catch (const MujocoError& e) {
      other = e.what();
    }
  });
  t.join();
  EXPECT_THAT(other, HasSubstr("thread: MuJoCo error: Unknown joint type 77"));
  mj_deleteData(args.d);
}

TEST(MujocoErrorsDeathTest, AnErrorOutsideAnyGuardIsOneLineAndExit1) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        InstallMujocoHandlers();
        mju_error("bad thing\nsecond line");
      },
      ::testing::ExitedWithCode(1),
      "^symx: fatal MuJoCo error outside a guarded call: bad thing second line\n$");
}

}  // namespace
}  // namespace symx
