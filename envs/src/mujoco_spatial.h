// MuJoCo 2.2.2's small spatial functions, inline, for the WidowX end-effector
// chain (widowx_reach.cc). Each does the same IEEE operations in the same
// order as its MuJoCo original (engine_util_spatial.c, engine_util_blas.c,
// engine_support.c's mj_local2Global), so it gives the same bits as long as
// the compiler neither contracts a*b+c into an FMA nor reassociates: the file
// that includes this is compiled with -ffp-contract=off (envs/CMakeLists.txt),
// and libmujoco's own build has no FMA in them (checked with gdb's disassembly).
// tests/widowx_reach_test.cc compares the chain with mj_kinematics bit for bit,
// tests/mujoco_rk4_test.cc the reacher's physics (mujoco_rk4.cc) with mj_step.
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


// mj_local2Global's orientation part: a frame's xmat from its body's xquat
inline void LocalToGlobalMat(double res[9], const double local_quat[4], const double xquat[4], const double xmat[9],
                             int sameframe) {
  if (sameframe == 1) {
    for (int k = 0; k < 9; ++k) res[k] = xmat[k];
    return;
  }
  double tmp[4];
  MulQuat(tmp, xquat, local_quat);
  Quat2Mat(res, tmp);
}

// All three +0 (not -0): a point MuJoCo's rotations map to +0.
inline bool IsPlusZero(const double v[3]) {
  return v[0] == 0 && v[1] == 0 && v[2] == 0 && !std::signbit(v[0]) && !std::signbit(v[1]) && !std::signbit(v[2]);
}

// mj_kinematics' pose of body i from its parent's (engine_core_smooth.c), for
// hinge and slide joints: writes xpos, xquat, xmat of body i (arrays over all
// bodies) and, where xanchor is not null, its joints' xanchor and xaxis
// (arrays over all joints). Without them, a hinge through the body's origin
// takes a shortcut: MuJoCo's anchor correction rotates +0 to +0 and adds
// (pos - pos) - 0, which for finite numbers is pos + 0 exactly (turning a -0
// into +0, as it does).
inline void PoseBody(const mjModel* m, const double* qpos, int i, double* xpos, double* xquat, double* xmat,
                     double* xanchor_out = nullptr, double* xaxis_out = nullptr) {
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
    if (xanchor_out == nullptr && m->jnt_type[j] == mjJNT_HINGE && IsPlusZero(m->jnt_pos + 3 * j) &&
        std::isfinite(angle)) {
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
    if (xanchor_out != nullptr) {
      Copy3(xanchor_out + 3 * j, xanchor);
      Copy3(xaxis_out + 3 * j, xaxis);
    }
  }
  Normalize4(quat);
  for (int k = 0; k < 4; ++k) xquat[4 * i + k] = quat[k];
  Copy3(xpos + 3 * i, pos);
  Quat2Mat(xmat + 9 * i, quat);
}

// mju_dot for n = 6, in its AVX order: ((p0 + p2) + (p1 + p3)) + (p4 + p5)
inline double Dot6(const double a[6], const double b[6]) {
  const double res = (a[0] * b[0] + a[2] * b[2]) + (a[1] * b[1] + a[3] * b[3]);
  return res + (a[4] * b[4] + a[5] * b[5]);
}

// mju_cross
inline void Cross(double res[3], const double a[3], const double b[3]) {
  res[0] = a[1] * b[2] - a[2] * b[1];
  res[1] = a[2] * b[0] - a[0] * b[2];
  res[2] = a[0] * b[1] - a[1] * b[0];
}

// mju_crossMotion: res = vel x v (motion)
inline void CrossMotion(double res[6], const double vel[6], const double v[6]) {
  res[0] = -vel[2] * v[1] + vel[1] * v[2];
  res[1] = vel[2] * v[0] - vel[0] * v[2];
  res[2] = -vel[1] * v[0] + vel[0] * v[1];
  res[3] = -vel[2] * v[4] + vel[1] * v[5];
  res[4] = vel[2] * v[3] - vel[0] * v[5];
  res[5] = -vel[1] * v[3] + vel[0] * v[4];
  res[3] += -vel[5] * v[1] + vel[4] * v[2];
  res[4] += vel[5] * v[0] - vel[3] * v[2];
  res[5] += -vel[4] * v[0] + vel[3] * v[1];
}

// mju_crossForce: res = vel x f (force)
inline void CrossForce(double res[6], const double vel[6], const double f[6]) {
  res[0] = -vel[2] * f[1] + vel[1] * f[2];
  res[1] = vel[2] * f[0] - vel[0] * f[2];
  res[2] = -vel[1] * f[0] + vel[0] * f[1];
  res[3] = -vel[2] * f[4] + vel[1] * f[5];
  res[4] = vel[2] * f[3] - vel[0] * f[5];
  res[5] = -vel[1] * f[3] + vel[0] * f[4];
  res[0] += -vel[5] * f[4] + vel[4] * f[5];
  res[1] += vel[5] * f[3] - vel[3] * f[5];
  res[2] += -vel[4] * f[3] + vel[3] * f[4];
}

// mju_inertCom: a body's inertia in the frame centred at dif from its CoM, as 10 numbers
inline void InertCom(double res[10], const double inert[3], const double mat[9], const double dif[3], double mass) {
  const double tmp[9] = {mat[0] * inert[0], mat[3] * inert[0], mat[6] * inert[0],
                         mat[1] * inert[1], mat[4] * inert[1], mat[7] * inert[1],
                         mat[2] * inert[2], mat[5] * inert[2], mat[8] * inert[2]};
  res[0] = mat[0] * tmp[0] + mat[1] * tmp[3] + mat[2] * tmp[6];
  res[1] = mat[3] * tmp[1] + mat[4] * tmp[4] + mat[5] * tmp[7];
  res[2] = mat[6] * tmp[2] + mat[7] * tmp[5] + mat[8] * tmp[8];
  res[3] = mat[0] * tmp[1] + mat[1] * tmp[4] + mat[2] * tmp[7];
  res[4] = mat[0] * tmp[2] + mat[1] * tmp[5] + mat[2] * tmp[8];
  res[5] = mat[3] * tmp[2] + mat[4] * tmp[5] + mat[5] * tmp[8];
  res[0] += mass * (dif[1] * dif[1] + dif[2] * dif[2]);
  res[1] += mass * (dif[0] * dif[0] + dif[2] * dif[2]);
  res[2] += mass * (dif[0] * dif[0] + dif[1] * dif[1]);
  res[3] -= mass * dif[0] * dif[1];
  res[4] -= mass * dif[0] * dif[2];
  res[5] -= mass * dif[1] * dif[2];
  res[6] = mass * dif[0];
  res[7] = mass * dif[1];
  res[8] = mass * dif[2];
  res[9] = mass;
}

// mju_mulInertVec: res = inertia * v
inline void MulInertVec(double res[6], const double i[10], const double v[6]) {
  res[0] = i[0] * v[0] + i[3] * v[1] + i[4] * v[2] - i[8] * v[4] + i[7] * v[5];
  res[1] = i[3] * v[0] + i[1] * v[1] + i[5] * v[2] + i[8] * v[3] - i[6] * v[5];
  res[2] = i[4] * v[0] + i[5] * v[1] + i[2] * v[2] - i[7] * v[3] + i[6] * v[4];
  res[3] = i[8] * v[1] - i[7] * v[2] + i[9] * v[3];
  res[4] = i[6] * v[2] - i[8] * v[0] + i[9] * v[4];
  res[5] = i[7] * v[0] - i[6] * v[1] + i[9] * v[5];
}

}  // namespace symx::mujoco22
