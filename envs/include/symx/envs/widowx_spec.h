// The WidowX reach task's fixed facts (rl_reach widowx_reacher-v28, see
// shared/spec/widowx_reach.md): dimensions, bounds, scales and the start pose.
// Kept apart from the environment's behaviour so that the runtime, the
// trainer and the plugins' checks can read them without loading MuJoCo.
//
// Observation, 15 float32:
// | index | meaning                                              |
// |-------|------------------------------------------------------|
// | 0-2   | EE - shoulder (shoulder = joint_1 origin (0,0,0.125)) |
// | 3-5   | EE - goal                                            |
// | 6-8   | goal position (absolute)                             |
// | 9-13  | q1..q5 hinge angles (rad)                            |
// | 14    | joint_6 slot: fixed joint, always 0                  |
//
// Action, 6 float32 in [-2, 2]: a[0..4] scale to per-step joint deltas
// (kActionScale); a[5] is the gripper, which nothing observed depends on.
#pragma once

#include <array>
#include <cstdint>

namespace symx {

inline constexpr int kObsDim = 15;
inline constexpr int kActDim = 6;
inline constexpr int kNumJoints = 5;  // hinge joints q1..q5

// observation layout (start index of each block)
inline constexpr int kObsEeMinusShoulder = 0;
inline constexpr int kObsEeMinusGoal = 3;
inline constexpr int kObsGoal = 6;
inline constexpr int kObsJoints = 9;
inline constexpr int kObsJoint6 = 14;

inline constexpr float kActionLow = -2.0f;
inline constexpr float kActionHigh = 2.0f;
// [-2, 2] maps onto +-0.05 rad (q1, q5) and +-0.025 rad (q2..q4) per step
inline constexpr std::array<double, kNumJoints> kActionScale = {0.025, 0.0125, 0.0125, 0.0125,
                                                                 0.025};
inline constexpr double kJointLimit = 3.2;  // every joint clipped to +-3.2 rad (v28)

inline constexpr int kEpisodeSteps = 100;
inline constexpr double kRewardThreshold = 0.001;  // reward +1 below 1 mm
inline constexpr double kSuccessRadius = 0.05;     // evaluation: within 50 mm at some step

inline constexpr std::array<double, 3> kShoulder = {0.0, 0.0, 0.125};

// fixed start pose; q1 is 10 * 2pi / 4096 (the paper's "base joint at angle 0")
inline constexpr std::array<double, kNumJoints> kStartPose = {
    0.015339807878856412, -1.2931458041875956, 1.0109710760673565, -1.3537670644267164,
    -0.07158577010132992};

// goal box, sampled uniformly at reset
inline constexpr std::array<double, 3> kGoalLow = {-0.20, -0.13, 0.26};
inline constexpr std::array<double, 3> kGoalHigh = {0.20, 0.13, 0.39};

}  // namespace symx
