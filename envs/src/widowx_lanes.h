// The WidowX chain's end effector for up to four joint vectors at once, one
// per SIMD lane (mujoco_lanes.h): mj_kinematics' arithmetic on the bodies from
// the world to the EE site, lane for lane the bits of the scalar replay
// (WidowXKinematics::EndEffector) and of mj_kinematics itself. Internal to envs/.
#pragma once

#include <mujoco/mujoco.h>

namespace symx::widowx_lanes {

// Chains longer, or models with more bodies or joints, stay on the scalar replay.
inline constexpr int kMaxBodies = 64;
inline constexpr int kMaxJoints = 64;
inline constexpr int kMaxQpos = 128;

struct Chain {
  const mjModel* m = nullptr;
  const int* bodies = nullptr;  // the chain, parents first
  int length = 0;
  const double* world = nullptr;  // the world body's xpos[3], xquat[4], xmat[9], in mjData's arrays
  const double* world_quat = nullptr;
  const double* world_mat = nullptr;
  const double* local = nullptr;  // the site's offset in its body (or the body's inertial offset)
  int sameframe = 0;              // its sameframe flag
  int body = 0;                   // the site's body
};

// qpos: four mjData qpos vectors (m->nq numbers each); ee: four xyz. Only
// where HasAvx2(): AVX2 instructions, four lanes each.
void EndEffectors(const Chain& chain, const double* const qpos[4], double ee[4][3]);

bool HasAvx2();

}  // namespace symx::widowx_lanes
