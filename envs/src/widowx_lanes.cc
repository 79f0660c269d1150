#include "widowx_lanes.h"

#include "mujoco_lanes.h"
#include "symx/common/cpu_isa.h"

namespace symx::widowx_lanes {
namespace {

namespace mj = mujoco22;
using mj::Lanes;

// mj_local2Global's position for the site (mujoco_spatial.h's LocalToGlobalPos, lane-wise)
inline __attribute__((always_inline)) void SitePos(Lanes res[3], const double local[3], const Lanes xpos[3],
                                                   const Lanes xmat[9], int sameframe) {
  if (sameframe == 1) {
    for (int k = 0; k < 3; ++k) res[k] = xpos[k];
    return;
  }
  mj::RotVecMat(res, local, xmat);
  for (int k = 0; k < 3; ++k) res[k] += xpos[k];
}

inline __attribute__((always_inline)) void Pose(const Chain& c, const Lanes* qpos, Lanes* ee) {
  Lanes xpos[3 * kMaxBodies], xquat[4 * kMaxBodies], xmat[9 * kMaxBodies];
  Lanes xanchor[3 * kMaxJoints], xaxis[3 * kMaxJoints];
  for (int k = 0; k < 3; ++k) xpos[k] = mj::Splat(c.world[k]);
  for (int k = 0; k < 4; ++k) xquat[k] = mj::Splat(c.world_quat[k]);
  for (int k = 0; k < 9; ++k) xmat[k] = mj::Splat(c.world_mat[k]);
  for (int b = 0; b < c.length; ++b) mj::PoseBody(c.m, qpos, c.bodies[b], xpos, xquat, xmat, xanchor, xaxis);
  SitePos(ee, c.local, xpos + 3 * c.body, xmat + 9 * c.body, c.sameframe);
}

// AVX2 only: in SSE2 halves the lanes are slower than the scalar replay, which
// WidowXKinematics uses there. Only pointers cross into it (see mujoco_rk4.cc:
// a vector argument would be passed differently on the two sides).
__attribute__((target("avx2"), flatten)) void PoseAvx2(const Chain& c, const Lanes* qpos, Lanes* ee) {
  Pose(c, qpos, ee);
}

}  // namespace

bool HasAvx2() {
  static const bool avx2 = cpu_isa::Avx2();
  return avx2;
}

void EndEffectors(const Chain& c, const double* const qpos[4], double ee[4][3]) {
  Lanes q[kMaxQpos], out[3];
  for (int i = 0; i < c.m->nq; ++i) {
    for (int l = 0; l < mj::kLanes; ++l) q[i][l] = qpos[l][i];
  }
  PoseAvx2(c, q, out);
  for (int l = 0; l < mj::kLanes; ++l) {
    for (int k = 0; k < 3; ++k) ee[l][k] = out[k][l];
  }
}

}  // namespace symx::widowx_lanes
