// MuJoCo 2.2.2's small spatial functions, inline, for the WidowX end-effector
// chain (widowx_reach.cc). Each does the same IEEE operations in the same
// order as its MuJoCo original (engine_util_spatial.c, engine_util_blas.c,
// engine_support.c's mj_local2Global), so it gives the same bits as long as
// the compiler neither contracts a*b+c into an FMA nor reassociates: the file
// that includes this is compiled with -ffp-contract=off (envs/CMakeLists.txt),
// and libmujoco's own build has no FMA in them (checked with gdb's disassembly).
// tests/widowx_reach_test.cc compares the chain with mj_kinematics bit for bit.
// (The reacher's physics replay has its own, branch-free copies in SIMD lanes:
// mujoco_lanes.h.)
// Calling them inline instead of through libmujoco's PLT made the chain ~2x faster.
#pragma once

#include <mujoco/mujoco.h>

#include <cmath>

namespace symx::mujoco22 {

inline void Copy3(double res[3], const double v[3]) {
  res[0] = v[0];
  res[1] = v[1];
  res[2] = v[2];
}

// mju_rotVecMat: res = mat * vec
inline void RotVecMat(double res[3], const double vec[3], const double mat[9]) {
  const double t0 = mat[0] * vec[0] + mat[1] * vec[1] + mat[2] * vec[2];
  const double t1 = mat[3] * vec[0] + mat[4] * vec[1] + mat[5] * vec[2];
  const double t2 = mat[6] * vec[0] + mat[7] * vec[1] + mat[8] * vec[2];
  res[0] = t0;
  res[1] = t1;
  res[2] = t2;
}

// mju_rotVecQuat, with its shortcut for the null quaternion
inline void RotVecQuat(double res[3], const double vec[3], const double quat[4]) {
  if (quat[0] == 1 && quat[1] == 0 && quat[2] == 0 && quat[3] == 0) {
    Copy3(res, vec);
    return;
  }
  const double t0 = quat[0] * vec[0] + quat[2] * vec[2] - quat[3] * vec[1];
  const double t1 = quat[0] * vec[1] + quat[3] * vec[0] - quat[1] * vec[2];
  const double t2 = quat[0] * vec[2] + quat[1] * vec[1] - quat[2] * vec[0];
  res[0] = vec[0] + 2 * (quat[2] * t2 - quat[3] * t1);
  res[1] = vec[1] + 2 * (quat[3] * t0 - quat[1] * t2);
  res[2] = vec[2] + 2 * (quat[1] * t1 - quat[2] * t0);
}

// mju_mulQuat: res = qa * qb (res may alias either)
inline void MulQuat(double res[4], const double qa[4], const double qb[4]) {
  const double t0 = qa[0] * qb[0] - qa[1] * qb[1] - qa[2] * qb[2] - qa[3] * qb[3];
  const double t1 = qa[0] * qb[1] + qa[1] * qb[0] + qa[2] * qb[3] - qa[3] * qb[2];
  const double t2 = qa[0] * qb[2] - qa[1] * qb[3] + qa[2] * qb[0] + qa[3] * qb[1];
  const double t3 = qa[0] * qb[3] + qa[1] * qb[2] - qa[2] * qb[1] + qa[3] * qb[0];
  res[0] = t0;
  res[1] = t1;
  res[2] = t2;
  res[3] = t3;
}

// mju_axisAngle2Quat (mju_sin and mju_cos are libm's sin and cos)
inline void AxisAngle2Quat(double res[4], const double axis[3], double angle) {
  if (angle == 0) {
    res[0] = 1;
    res[1] = res[2] = res[3] = 0;
    return;
  }
  const double s = std::sin(angle * 0.5);
  res[0] = std::cos(angle * 0.5);
  res[1] = axis[0] * s;
  res[2] = axis[1] * s;
  res[3] = axis[2] * s;
}

// mju_normalize4
inline void Normalize4(double vec[4]) {
  const double norm = std::sqrt(vec[0] * vec[0] + vec[1] * vec[1] + vec[2] * vec[2] + vec[3] * vec[3]);
  if (norm < mjMINVAL) {
    vec[0] = 1;
    vec[1] = vec[2] = vec[3] = 0;
    return;
  }
  const double inv = 1 / norm;
  vec[0] *= inv;
  vec[1] *= inv;
  vec[2] *= inv;
  vec[3] *= inv;
}

// mju_quat2Mat, with its shortcut for the null quaternion
inline void Quat2Mat(double res[9], const double quat[4]) {
  if (quat[0] == 1 && quat[1] == 0 && quat[2] == 0 && quat[3] == 0) {
    for (int i = 0; i < 9; ++i) res[i] = (i % 4 == 0) ? 1 : 0;
    return;
  }
  const double q00 = quat[0] * quat[0], q01 = quat[0] * quat[1], q02 = quat[0] * quat[2];
  const double q03 = quat[0] * quat[3], q11 = quat[1] * quat[1], q12 = quat[1] * quat[2];
  const double q13 = quat[1] * quat[3], q22 = quat[2] * quat[2], q23 = quat[2] * quat[3];
  const double q33 = quat[3] * quat[3];
  res[0] = q00 + q11 - q22 - q33;
  res[4] = q00 - q11 + q22 - q33;
  res[8] = q00 - q11 - q22 + q33;
  res[1] = 2 * (q12 - q03);
  res[2] = 2 * (q13 + q02);
  res[3] = 2 * (q12 + q03);
  res[5] = 2 * (q23 - q01);
  res[6] = 2 * (q13 - q02);
  res[7] = 2 * (q23 + q01);
}

// mj_local2Global's position part: a point given in a frame (xpos, xmat) of
// sameframe 0 (computed) or 1 (the frame's origin itself).
inline void LocalToGlobalPos(double res[3], const double local[3], const double xpos[3], const double xmat[9],
                             int sameframe) {
  if (sameframe == 1) {
    Copy3(res, xpos);
    return;
  }
  RotVecMat(res, local, xmat);
  res[0] += xpos[0];
  res[1] += xpos[1];
  res[2] += xpos[2];
}


// All three +0 (not -0): a point MuJoCo's rotations map to +0.
inline bool IsPlusZero(const double v[3]) {
  return v[0] == 0 && v[1] == 0 && v[2] == 0 && !std::signbit(v[0]) && !std::signbit(v[1]) && !std::signbit(v[2]);
}

// mj_kinematics' pose of body i from its parent's (engine_core_smooth.c), for
// hinge and slide joints: writes xpos, xquat, xmat of body i (arrays over all
// bodies), not the joints' xanchor and xaxis. A hinge through the body's
// origin takes a shortcut: MuJoCo's anchor correction rotates +0 to +0 and
// adds (pos - pos) - 0, which for finite numbers is pos + 0 exactly (turning
// a -0 into +0, as it does).
inline void PoseBody(const mjModel* m, const double* qpos, int i, double* xpos, double* xquat, double* xmat) {
  const int parent = m->body_parentid[i];
  double pos[3], quat[4], vec[3], vec1[3], xaxis[3], xanchor[3], qloc[4];
  RotVecMat(vec, m->body_pos + 3 * i, xmat + 9 * parent);
  const double* ppos = xpos + 3 * parent;
  pos[0] = ppos[0] + vec[0];
  pos[1] = ppos[1] + vec[1];
  pos[2] = ppos[2] + vec[2];
  MulQuat(quat, xquat + 4 * parent, m->body_quat + 4 * i);
  for (int j = m->body_jntadr[i]; j < m->body_jntadr[i] + m->body_jntnum[i]; ++j) {
    const double angle = qpos[m->jnt_qposadr[j]] - m->qpos0[m->jnt_qposadr[j]];
    if (m->jnt_type[j] == mjJNT_HINGE && IsPlusZero(m->jnt_pos + 3 * j) && std::isfinite(angle)) {
      AxisAngle2Quat(qloc, m->jnt_axis + 3 * j, angle);
      MulQuat(quat, quat, qloc);
      for (int k = 0; k < 3; ++k) pos[k] += 0.0;
      continue;
    }
    RotVecQuat(xaxis, m->jnt_axis + 3 * j, quat);
    RotVecQuat(xanchor, m->jnt_pos + 3 * j, quat);
    for (int k = 0; k < 3; ++k) xanchor[k] += pos[k];
    if (m->jnt_type[j] == mjJNT_SLIDE) {
      for (int k = 0; k < 3; ++k) pos[k] += xaxis[k] * angle;
    } else {  // hinge
      AxisAngle2Quat(qloc, m->jnt_axis + 3 * j, angle);
      MulQuat(quat, quat, qloc);
      for (int k = 0; k < 3; ++k) vec[k] = xanchor[k] - pos[k];  // correct for an off-centre rotation
      RotVecQuat(vec1, m->jnt_pos + 3 * j, quat);
      for (int k = 0; k < 3; ++k) pos[k] += (vec[k] - vec1[k]);
    }
  }
  Normalize4(quat);
  for (int k = 0; k < 4; ++k) xquat[4 * i + k] = quat[k];
  Copy3(xpos + 3 * i, pos);
  Quat2Mat(xmat + 9 * i, quat);
}

}  // namespace symx::mujoco22
