// MuJoCo 2.2.2's spatial arithmetic for several states at once, one per SIMD
// lane (Lanes: 4 doubles, GCC's vector extension), for the reacher's physics
// replay (mujoco_rk4.cc). Each lane does the IEEE operations of MuJoCo's
// scalar original in the same order (engine_util_spatial.c, engine_util_blas.c),
// so each lane gives MuJoCo's bits: a lane-wise add, multiply, divide or
// square root rounds exactly as the scalar one, and nothing here is
// reassociated or contracted (the including file is compiled with
// -ffp-contract=off). MuJoCo's shortcuts (an identity quaternion, a zero
// angle, a tiny norm) become per-lane selects of the shortcut's result, so a
// lane gets exactly the numbers the branch would have given it. Arguments
// that come from mjModel stay plain doubles. mujoco_spatial.h holds the
// scalar originals the WidowX chain uses, with their branches.
#pragma once

#include <mujoco/mujoco.h>

#include <cmath>

namespace symx::mujoco22 {

typedef double Lanes __attribute__((vector_size(32)));
typedef long long LaneMask __attribute__((vector_size(32)));
inline constexpr int kLanes = 4;

#define SYMX_LANE_INLINE inline __attribute__((always_inline))

SYMX_LANE_INLINE Lanes Splat(double x) { return Lanes{x, x, x, x}; }
SYMX_LANE_INLINE Lanes Select(LaneMask m, Lanes a, Lanes b) { return m ? a : b; }
SYMX_LANE_INLINE bool Any(LaneMask m) { return (m[0] | m[1] | m[2] | m[3]) != 0; }
// One bit a lane: bit i set where lane i of m is set.
SYMX_LANE_INLINE unsigned Bits(LaneMask m) {
  return (m[0] ? 1u : 0u) | (m[1] ? 2u : 0u) | (m[2] ? 4u : 0u) | (m[3] ? 8u : 0u);
}
SYMX_LANE_INLINE Lanes Sqrt(Lanes x) {
  return Lanes{std::sqrt(x[0]), std::sqrt(x[1]), std::sqrt(x[2]), std::sqrt(x[3])};
}
// libm's sin and cos per lane (mju_sin, mju_cos)
SYMX_LANE_INLINE Lanes Sin(Lanes x) { return Lanes{std::sin(x[0]), std::sin(x[1]), std::sin(x[2]), std::sin(x[3])}; }
SYMX_LANE_INLINE Lanes Cos(Lanes x) { return Lanes{std::cos(x[0]), std::cos(x[1]), std::cos(x[2]), std::cos(x[3])}; }
SYMX_LANE_INLINE LaneMask IsIdentityQuat(const Lanes q[4]) {
  return (q[0] == 1) & (q[1] == 0) & (q[2] == 0) & (q[3] == 0);
}

// mju_rotVecMat: res = mat * vec (vec from the model)
SYMX_LANE_INLINE void RotVecMat(Lanes res[3], const double vec[3], const Lanes mat[9]) {
  const Lanes t0 = mat[0] * vec[0] + mat[1] * vec[1] + mat[2] * vec[2];
  const Lanes t1 = mat[3] * vec[0] + mat[4] * vec[1] + mat[5] * vec[2];
  const Lanes t2 = mat[6] * vec[0] + mat[7] * vec[1] + mat[8] * vec[2];
  res[0] = t0;
  res[1] = t1;
  res[2] = t2;
}

// mju_rotVecQuat (vec from the model), its identity shortcut per lane
SYMX_LANE_INLINE void RotVecQuat(Lanes res[3], const double vec[3], const Lanes quat[4]) {
  const LaneMask identity = IsIdentityQuat(quat);
  const Lanes t0 = quat[0] * vec[0] + quat[2] * vec[2] - quat[3] * vec[1];
  const Lanes t1 = quat[0] * vec[1] + quat[3] * vec[0] - quat[1] * vec[2];
  const Lanes t2 = quat[0] * vec[2] + quat[1] * vec[1] - quat[2] * vec[0];
  res[0] = Select(identity, Splat(vec[0]), vec[0] + 2 * (quat[2] * t2 - quat[3] * t1));
  res[1] = Select(identity, Splat(vec[1]), vec[1] + 2 * (quat[3] * t0 - quat[1] * t2));
  res[2] = Select(identity, Splat(vec[2]), vec[2] + 2 * (quat[1] * t1 - quat[2] * t0));
}

// mju_mulQuat: res = qa * qb (res may alias qa; qb from the model or lanes)
template <class B>
SYMX_LANE_INLINE void MulQuat(Lanes res[4], const Lanes qa[4], const B qb[4]) {
  const Lanes t0 = qa[0] * qb[0] - qa[1] * qb[1] - qa[2] * qb[2] - qa[3] * qb[3];
  const Lanes t1 = qa[0] * qb[1] + qa[1] * qb[0] + qa[2] * qb[3] - qa[3] * qb[2];
  const Lanes t2 = qa[0] * qb[2] - qa[1] * qb[3] + qa[2] * qb[0] + qa[3] * qb[1];
  const Lanes t3 = qa[0] * qb[3] + qa[1] * qb[2] - qa[2] * qb[1] + qa[3] * qb[0];
  res[0] = t0;
  res[1] = t1;
  res[2] = t2;
  res[3] = t3;
}

// mju_axisAngle2Quat (axis from the model), its zero-angle shortcut per lane
SYMX_LANE_INLINE void AxisAngle2Quat(Lanes res[4], const double axis[3], Lanes angle) {
  const LaneMask zero = angle == 0;
  const Lanes half = angle * 0.5;
  const Lanes s = Sin(half);
  res[0] = Select(zero, Splat(1), Cos(half));
  res[1] = Select(zero, Splat(0), axis[0] * s);
  res[2] = Select(zero, Splat(0), axis[1] * s);
  res[3] = Select(zero, Splat(0), axis[2] * s);
}

// mju_normalize4, its tiny-norm shortcut per lane
SYMX_LANE_INLINE void Normalize4(Lanes v[4]) {
  const Lanes norm = Sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3]);
  const LaneMask tiny = norm < mjMINVAL;
  const Lanes inv = 1 / norm;
  v[0] = Select(tiny, Splat(1), v[0] * inv);
  v[1] = Select(tiny, Splat(0), v[1] * inv);
  v[2] = Select(tiny, Splat(0), v[2] * inv);
  v[3] = Select(tiny, Splat(0), v[3] * inv);
}

// mju_quat2Mat, its identity shortcut per lane
SYMX_LANE_INLINE void Quat2Mat(Lanes res[9], const Lanes quat[4]) {
  const LaneMask identity = IsIdentityQuat(quat);
  const Lanes q00 = quat[0] * quat[0], q01 = quat[0] * quat[1], q02 = quat[0] * quat[2];
  const Lanes q03 = quat[0] * quat[3], q11 = quat[1] * quat[1], q12 = quat[1] * quat[2];
  const Lanes q13 = quat[1] * quat[3], q22 = quat[2] * quat[2], q23 = quat[2] * quat[3];
  const Lanes q33 = quat[3] * quat[3];
  const Lanes one = Splat(1), zero = Splat(0);
  res[0] = Select(identity, one, q00 + q11 - q22 - q33);
  res[4] = Select(identity, one, q00 - q11 + q22 - q33);
  res[8] = Select(identity, one, q00 - q11 - q22 + q33);
  res[1] = Select(identity, zero, 2 * (q12 - q03));
  res[2] = Select(identity, zero, 2 * (q13 + q02));
  res[3] = Select(identity, zero, 2 * (q12 + q03));
  res[5] = Select(identity, zero, 2 * (q23 - q01));
  res[6] = Select(identity, zero, 2 * (q13 - q02));
  res[7] = Select(identity, zero, 2 * (q23 + q01));
}

// mj_local2Global for a body's inertial frame (local pos and quat from the
// model; sameframe 0: computed, 1: the body's own frame)
SYMX_LANE_INLINE void LocalToGlobal(Lanes xpos_out[3], Lanes xmat_out[9], const double pos[3], const double quat[4],
                                    const Lanes xpos[3], const Lanes xquat[4], const Lanes xmat[9], int sameframe) {
  if (sameframe == 1) {
    for (int k = 0; k < 3; ++k) xpos_out[k] = xpos[k];
    for (int k = 0; k < 9; ++k) xmat_out[k] = xmat[k];
    return;
  }
  RotVecMat(xpos_out, pos, xmat);
  for (int k = 0; k < 3; ++k) xpos_out[k] += xpos[k];
  Lanes tmp[4];
  MulQuat(tmp, xquat, quat);
  Quat2Mat(xmat_out, tmp);
}

// mj_kinematics' pose of body i (hinge and slide joints), with its joints'
// xanchor and xaxis: arrays over all bodies and joints
SYMX_LANE_INLINE void PoseBody(const mjModel* m, const Lanes* qpos, int i, Lanes* xpos, Lanes* xquat, Lanes* xmat,
                               Lanes* xanchor_out, Lanes* xaxis_out) {
  const int parent = m->body_parentid[i];
  Lanes pos[3], quat[4], vec[3], vec1[3], qloc[4];
  RotVecMat(vec, m->body_pos + 3 * i, xmat + 9 * parent);
  for (int k = 0; k < 3; ++k) pos[k] = xpos[3 * parent + k] + vec[k];
  MulQuat(quat, xquat + 4 * parent, m->body_quat + 4 * i);
  for (int j = m->body_jntadr[i]; j < m->body_jntadr[i] + m->body_jntnum[i]; ++j) {
    Lanes* xaxis = xaxis_out + 3 * j;
    Lanes* xanchor = xanchor_out + 3 * j;
    RotVecQuat(xaxis, m->jnt_axis + 3 * j, quat);
    RotVecQuat(xanchor, m->jnt_pos + 3 * j, quat);
    for (int k = 0; k < 3; ++k) xanchor[k] += pos[k];
    const Lanes angle = qpos[m->jnt_qposadr[j]] - m->qpos0[m->jnt_qposadr[j]];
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
  for (int k = 0; k < 3; ++k) xpos[3 * i + k] = pos[k];
  Quat2Mat(xmat + 9 * i, quat);
}

// mju_dot for n = 6, in its AVX order: ((p0 + p2) + (p1 + p3)) + (p4 + p5)
SYMX_LANE_INLINE Lanes Dot6(const Lanes a[6], const Lanes b[6]) {
  const Lanes res = (a[0] * b[0] + a[2] * b[2]) + (a[1] * b[1] + a[3] * b[3]);
  return res + (a[4] * b[4] + a[5] * b[5]);
}

// mju_cross
SYMX_LANE_INLINE void Cross(Lanes res[3], const Lanes a[3], const Lanes b[3]) {
  res[0] = a[1] * b[2] - a[2] * b[1];
  res[1] = a[2] * b[0] - a[0] * b[2];
  res[2] = a[0] * b[1] - a[1] * b[0];
}

// mju_crossMotion: res = vel x v (motion)
SYMX_LANE_INLINE void CrossMotion(Lanes res[6], const Lanes vel[6], const Lanes v[6]) {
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
SYMX_LANE_INLINE void CrossForce(Lanes res[6], const Lanes vel[6], const Lanes f[6]) {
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

// mju_inertCom: a body's inertia (principal, from the model) in the frame
// centred at dif from its CoM, as 10 numbers
SYMX_LANE_INLINE void InertCom(Lanes res[10], const double inert[3], const Lanes mat[9], const Lanes dif[3],
                               double mass) {
  const Lanes tmp[9] = {mat[0] * inert[0], mat[3] * inert[0], mat[6] * inert[0],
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
  res[9] = Splat(mass);
}

// mju_mulInertVec: res = inertia * v
SYMX_LANE_INLINE void MulInertVec(Lanes res[6], const Lanes i[10], const Lanes v[6]) {
  res[0] = i[0] * v[0] + i[3] * v[1] + i[4] * v[2] - i[8] * v[4] + i[7] * v[5];
  res[1] = i[3] * v[0] + i[1] * v[1] + i[5] * v[2] + i[8] * v[3] - i[6] * v[5];
  res[2] = i[4] * v[0] + i[5] * v[1] + i[2] * v[2] - i[7] * v[3] + i[6] * v[4];
  res[3] = i[8] * v[1] - i[7] * v[2] + i[9] * v[3];
  res[4] = i[6] * v[2] - i[8] * v[0] + i[9] * v[4];
  res[5] = i[7] * v[0] - i[6] * v[1] + i[9] * v[5];
}

#undef SYMX_LANE_INLINE

}  // namespace symx::mujoco22
