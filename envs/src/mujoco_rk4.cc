#include "symx/envs/mujoco_rk4.h"

#include <mujoco/mujoco.h>

#include <cmath>
#include <stdexcept>

#include "mujoco_lanes.h"
#include "symx/common/cpu_isa.h"

// Compiled with -ffp-contract=off (envs/CMakeLists.txt): every a*b+c below must
// round twice, as in libmujoco. The stage and function names are MuJoCo 2.2.2's
// (engine_forward.c, engine_core_smooth.c); each block follows its original
// line for line, including additions of zero (0 + -0 is +0). Up to four states
// go through at once, one per SIMD lane (mujoco_lanes.h); MuJoCo's branches on
// a number become per-lane selects, its branches on the model stay branches.

namespace symx {

namespace {

namespace mj = mujoco22;

using mj::Lanes;
using mj::LaneMask;
using mj::Select;
using mj::Splat;

// mju_isBad, per lane
LaneMask IsBad(Lanes x) { return (x != x) | (x > mjMAXVAL) | (x < -mjMAXVAL); }

// mju_clip, per lane
Lanes Clip(Lanes x, double lo, double hi) { return Select(x < lo, Splat(lo), Select(x > hi, Splat(hi), x)); }

// A forward pass's intermediate arrays, as mjData names them, a lane each
struct Work {
  Lanes xpos[3 * Rk4Replay::kMaxBodies], xquat[4 * Rk4Replay::kMaxBodies], xmat[9 * Rk4Replay::kMaxBodies];
  Lanes xipos[3 * Rk4Replay::kMaxBodies], ximat[9 * Rk4Replay::kMaxBodies];
  Lanes xanchor[3 * Rk4Replay::kMaxJoints], xaxis[3 * Rk4Replay::kMaxJoints];
  Lanes subtree_com[3 * Rk4Replay::kMaxBodies], cinert[10 * Rk4Replay::kMaxBodies], crb[10 * Rk4Replay::kMaxBodies];
  Lanes cdof[6 * Rk4Replay::kMaxJoints], cvel[6 * Rk4Replay::kMaxBodies], cdof_dot[6 * Rk4Replay::kMaxJoints];
  Lanes qM[Rk4Replay::kMaxJoints * (Rk4Replay::kMaxJoints + 1) / 2];
  Lanes qLD[Rk4Replay::kMaxJoints * (Rk4Replay::kMaxJoints + 1) / 2];
  Lanes qLDiagInv[Rk4Replay::kMaxJoints];
};

bool Disabled(const mjModel* m, int flag) { return (m->opt.disableflags & flag) != 0; }

// MuJoCo 2.2.2's RK4 tableau (engine_forward.c)
constexpr double kRk4A[9] = {0.5, 0, 0, 0, 0.5, 0, 0, 0, 1};
constexpr double kRk4B[4] = {1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0};

}  // namespace

std::string Rk4Replay::Unsupported(const mjModel* m) {
  if (m->opt.integrator != mjINT_RK4) return "the integrator is not RK4";
  if (m->nbody > kMaxBodies) return "more than " + std::to_string(kMaxBodies) + " bodies";
  if (m->njnt > kMaxJoints) return "more than " + std::to_string(kMaxJoints) + " joints";
  if (m->nu > kMaxActuators) return "more than " + std::to_string(kMaxActuators) + " actuators";
  for (int j = 0; j < m->njnt; ++j) {
    if (m->jnt_type[j] != mjJNT_HINGE && m->jnt_type[j] != mjJNT_SLIDE) return "a ball or free joint";
  }
  if (m->nmocap > 0) return "a mocap body";
  if (m->ntendon > 0) return "a tendon";
  if (m->neq > 0) return "an equality constraint";
  if (m->nsensor > 0) return "a sensor";
  if (m->na > 0) return "an actuator with its own state";
  const bool constraints = !Disabled(m, mjDSBL_CONSTRAINT) && m->njmax > 0;
  if (constraints && !Disabled(m, mjDSBL_CONTACT)) return "contacts enabled";
  for (int i = 0; i < m->nv; ++i) {
    if (constraints && m->dof_frictionloss[i] > 0) return "a dof with friction loss";
  }
  if (m->opt.viscosity > 0 || m->opt.density > 0) return "a fluid (viscosity or density)";
  if ((m->opt.enableflags & (mjENBL_ENERGY | mjENBL_FWDINV)) != 0) return "energy or forward-inverse comparison enabled";
  for (int i = 0; i < m->nu; ++i) {
    const int trn = m->actuator_trntype[i];
    if (trn != mjTRN_JOINT && trn != mjTRN_JOINTINPARENT) return "an actuator without joint transmission";
    if (m->actuator_dyntype[i] != mjDYN_NONE) return "an actuator with dynamics";
    if (m->actuator_gaintype[i] != mjGAIN_FIXED) return "an actuator without fixed gain";
    if (m->actuator_biastype[i] != mjBIAS_NONE) return "an actuator with bias";
  }
  return "";
}

Rk4Replay::Rk4Replay(const mjModel* m, bool allow_avx2)
    : m_(m), avx2_(allow_avx2 && cpu_isa::Avx2()) {
  const std::string why = Unsupported(m);
  if (!why.empty()) throw std::invalid_argument("Rk4Replay: the model has " + why);
}

namespace {

// mj_makeConstraint -> mj_instantiateLimit: the lanes where a limit row would be made (dist < margin)
LaneMask LimitActive(const mjModel* m, const Lanes* qpos) {
  LaneMask active = {0, 0, 0, 0};
  if (Disabled(m, mjDSBL_CONSTRAINT) || m->njmax == 0 || Disabled(m, mjDSBL_LIMIT)) return active;
  for (int j = 0; j < m->njnt; ++j) {
    if (!m->jnt_limited[j]) continue;
    const Lanes value = qpos[m->jnt_qposadr[j]];
    const double margin = m->jnt_margin[j];
    active |= (-1 * (m->jnt_range[2 * j] - value)) < margin;
    active |= (1 * (m->jnt_range[2 * j + 1] - value)) < margin;
  }
  return active;
}

// One forward pass (mj_forward's arithmetic for this kind of model): qacc from
// (qpos, qvel, ctrl) in each lane. Returns the lanes MuJoCo would treat
// otherwise: a joint limit row, an inertia warning, a bad control.
LaneMask Forward(const mjModel* m, Work& w, const Lanes* qpos, const Lanes* qvel, const Lanes* ctrl, Lanes* qacc) {
  const int nbody = m->nbody, nv = m->nv, nu = m->nu, njnt = m->njnt;
  LaneMask handed_back = LimitActive(m, qpos);

  // mj_kinematics (hinge and slide joints only; no geoms or sites: nothing reads them)
  for (int k = 0; k < 3; ++k) w.xpos[k] = w.xipos[k] = Splat(0);
  w.xquat[0] = Splat(1);
  w.xquat[1] = w.xquat[2] = w.xquat[3] = Splat(0);
  for (int k = 0; k < 9; ++k) w.xmat[k] = w.ximat[k] = Splat(k % 4 == 0 ? 1 : 0);
  for (int i = 1; i < nbody; ++i) mj::PoseBody(m, qpos, i, w.xpos, w.xquat, w.xmat, w.xanchor, w.xaxis);
  for (int i = 1; i < nbody; ++i) {
    mj::LocalToGlobal(w.xipos + 3 * i, w.ximat + 9 * i, m->body_ipos + 3 * i, m->body_iquat + 4 * i, w.xpos + 3 * i,
                      w.xquat + 4 * i, w.xmat + 9 * i, m->body_sameframe[i]);
  }

  // mj_comPos (the subtree masses come from the model: plain numbers)
  double mass_subtree[Rk4Replay::kMaxBodies];
  for (int i = 0; i < nbody; ++i) mass_subtree[i] = 0;
  for (int k = 0; k < 3 * nbody; ++k) w.subtree_com[k] = Splat(0);
  for (int i = nbody - 1; i >= 0; --i) {
    Lanes* com = w.subtree_com + 3 * i;
    for (int k = 0; k < 3; ++k) com[k] += w.xipos[3 * i + k] * m->body_mass[i];
    mass_subtree[i] += m->body_mass[i];
    if (i) {
      const int j = m->body_parentid[i];
      for (int k = 0; k < 3; ++k) w.subtree_com[3 * j + k] += com[k];
      mass_subtree[j] += mass_subtree[i];
    }
    if (mass_subtree[i] < mjMINVAL) {
      for (int k = 0; k < 3; ++k) com[k] = w.xipos[3 * i + k];
    } else {
      const double scl = 1.0 / (mjMINVAL > mass_subtree[i] ? mjMINVAL : mass_subtree[i]);
      for (int k = 0; k < 3; ++k) com[k] = com[k] * scl;
    }
  }
  Lanes offset[3];
  for (int i = 1; i < nbody; ++i) {
    const Lanes* root = w.subtree_com + 3 * m->body_rootid[i];
    for (int k = 0; k < 3; ++k) offset[k] = w.xipos[3 * i + k] - root[k];
    mj::InertCom(w.cinert + 10 * i, m->body_inertia + 3 * i, w.ximat + 9 * i, offset, m->body_mass[i]);
  }
  for (int j = 0; j < njnt; ++j) {
    Lanes* cdof = w.cdof + 6 * m->jnt_dofadr[j];
    const Lanes* axis = w.xaxis + 3 * j;
    if (m->jnt_type[j] == mjJNT_SLIDE) {  // mju_dofCom without offset
      cdof[0] = cdof[1] = cdof[2] = Splat(0);
      for (int k = 0; k < 3; ++k) cdof[3 + k] = axis[k];
    } else {
      const Lanes* root = w.subtree_com + 3 * m->body_rootid[m->jnt_bodyid[j]];
      for (int k = 0; k < 3; ++k) offset[k] = root[k] - w.xanchor[3 * j + k];
      for (int k = 0; k < 3; ++k) cdof[k] = axis[k];
      mj::Cross(cdof + 3, axis, offset);
    }
  }

  // mj_crb (skipsimple: a simple dof's diagonal is its dof_M0)
  for (int k = 10; k < 10 * nbody; ++k) w.crb[k] = w.cinert[k];
  for (int i = nbody - 1; i > 0; --i) {
    const int parent = m->body_parentid[i];
    if (parent > 0) {
      for (int k = 0; k < 10; ++k) w.crb[10 * parent + k] += w.crb[10 * i + k];
    }
  }
  for (int k = 0; k < m->nM; ++k) w.qM[k] = Splat(0);
  Lanes tmp[6], tmp1[6];
  for (int i = nv - 1; i >= 0; --i) {
    if (m->dof_simplenum[i]) {
      w.qM[m->dof_Madr[i]] = Splat(m->dof_M0[i]);
      continue;
    }
    int adr = m->dof_Madr[i];
    w.qM[adr] = Splat(m->dof_armature[i]);
    mj::MulInertVec(tmp, w.crb + 10 * m->dof_bodyid[i], w.cdof + 6 * i);
    for (int j = i; j >= 0; j = m->dof_parentid[j]) w.qM[adr++] += mj::Dot6(w.cdof + 6 * j, tmp);
  }

  // mj_factorM (mj_factorI): L'DL in place; a tiny pivot is MuJoCo's warning
  for (int k = 0; k < m->nM; ++k) w.qLD[k] = w.qM[k];
  for (int k = nv - 1; k >= 0; --k) {
    const int kk = m->dof_Madr[k];
    handed_back |= w.qLD[kk] < mjMINVAL;
    if (m->dof_simplenum[k]) continue;
    int ki = kk + 1;
    for (int i = m->dof_parentid[k]; i >= 0; i = m->dof_parentid[i]) {
      const Lanes t = w.qLD[ki] / w.qLD[kk];
      const int cnt = m->dof_Madr[i + 1] - m->dof_Madr[i];  // i < k <= nv - 1
      const Lanes scl = -t;
      Lanes* row = w.qLD + m->dof_Madr[i];
      for (int c = 0; c < cnt; ++c) row[c] += w.qLD[ki + c] * scl;
      w.qLD[ki] = t;
      ++ki;
    }
  }
  for (int i = 0; i < nv; ++i) w.qLDiagInv[i] = 1.0 / w.qLD[m->dof_Madr[i]];

  // mj_comVel
  for (int k = 0; k < 6; ++k) w.cvel[k] = Splat(0);
  for (int i = 1; i < nbody; ++i) {
    Lanes cvel[6];
    for (int k = 0; k < 6; ++k) cvel[k] = w.cvel[6 * m->body_parentid[i] + k];
    const int bda = m->body_dofadr[i];
    for (int j = 0; j < m->body_dofnum[i]; ++j) {
      const Lanes* cdof = w.cdof + 6 * (bda + j);
      mj::CrossMotion(w.cdof_dot + 6 * (bda + j), cvel, cdof);
      for (int k = 0; k < 6; ++k) tmp[k] = cdof[k] * qvel[bda + j];  // mju_mulDofVec, one dof
      for (int k = 0; k < 6; ++k) cvel[k] += tmp[k];
    }
    for (int k = 0; k < 6; ++k) w.cvel[6 * i + k] = cvel[k];
  }

  // mj_passive: joint springs, then dof dampers
  Lanes qfrc_passive[Rk4Replay::kMaxJoints];
  for (int i = 0; i < nv; ++i) qfrc_passive[i] = Splat(0);
  if (!Disabled(m, mjDSBL_PASSIVE)) {
    for (int j = 0; j < njnt; ++j) {
      const int padr = m->jnt_qposadr[j];
      qfrc_passive[m->jnt_dofadr[j]] -= m->jnt_stiffness[j] * (qpos[padr] - m->qpos_spring[padr]);
    }
    for (int i = 0; i < nv; ++i) qfrc_passive[i] -= m->dof_damping[i] * qvel[i];
  }

  // mj_rne without acceleration: qfrc_bias
  Lanes cacc[6 * Rk4Replay::kMaxBodies], cfrc[6 * Rk4Replay::kMaxBodies], qfrc_bias[Rk4Replay::kMaxJoints];
  for (int k = 0; k < 6; ++k) cacc[k] = Splat(0);
  if (!Disabled(m, mjDSBL_GRAVITY)) {
    for (int k = 0; k < 3; ++k) cacc[3 + k] = Splat(m->opt.gravity[k] * -1);
  }
  for (int i = 1; i < nbody; ++i) {
    const int bda = m->body_dofadr[i], n = m->body_dofnum[i];
    // mju_mulDofVec(tmp, cdof_dot, qvel, n): n = 1 scales; otherwise
    // mju_mulMatTVec, which skips a zero velocity
    if (n == 1) {
      for (int k = 0; k < 6; ++k) tmp[k] = w.cdof_dot[6 * bda + k] * qvel[bda];
    } else {
      for (int k = 0; k < 6; ++k) tmp[k] = Splat(0);
      for (int r = 0; r < n; ++r) {
        const Lanes v = qvel[bda + r];
        const LaneMask moving = v != 0;
        for (int k = 0; k < 6; ++k) tmp[k] = Select(moving, tmp[k] + w.cdof_dot[6 * (bda + r) + k] * v, tmp[k]);
      }
    }
    const Lanes* pacc = cacc + 6 * m->body_parentid[i];
    for (int k = 0; k < 6; ++k) cacc[6 * i + k] = pacc[k] + tmp[k];
    mj::MulInertVec(cfrc + 6 * i, w.cinert + 10 * i, cacc + 6 * i);
    mj::MulInertVec(tmp, w.cinert + 10 * i, w.cvel + 6 * i);
    mj::CrossForce(tmp1, w.cvel + 6 * i, tmp);
    for (int k = 0; k < 6; ++k) cfrc[6 * i + k] += tmp1[k];
  }
  for (int k = 0; k < 6; ++k) cfrc[k] = Splat(0);
  for (int i = nbody - 1; i > 0; --i) {
    const int parent = m->body_parentid[i];
    if (parent) {
      for (int k = 0; k < 6; ++k) cfrc[6 * parent + k] += cfrc[6 * i + k];
    }
  }
  for (int i = 0; i < nv; ++i) qfrc_bias[i] = mj::Dot6(w.cdof + 6 * i, cfrc + 6 * m->dof_bodyid[i]);

  // mj_fwdActuation: motors (fixed gain, no bias, no dynamics) on joints
  Lanes qfrc_actuator[Rk4Replay::kMaxJoints];
  for (int i = 0; i < nv; ++i) qfrc_actuator[i] = Splat(0);
  if (nu > 0 && !Disabled(m, mjDSBL_ACTUATION)) {
    Lanes c[Rk4Replay::kMaxActuators], force[Rk4Replay::kMaxActuators];
    for (int i = 0; i < nu; ++i) {
      c[i] = !Disabled(m, mjDSBL_CLAMPCTRL) && m->actuator_ctrllimited[i]
                 ? Clip(ctrl[i], m->actuator_ctrlrange[2 * i], m->actuator_ctrlrange[2 * i + 1])
                 : ctrl[i];
    }
    for (int i = 0; i < nu; ++i) handed_back |= IsBad(c[i]);  // MuJoCo's warning, all controls zeroed
    for (int i = 0; i < nu; ++i) {
      force[i] = m->actuator_gainprm[mjNGAIN * i] * c[i];
      force[i] += 0.0;  // the bias, mjBIAS_NONE
      if (m->actuator_forcelimited[i]) {
        force[i] = Clip(force[i], m->actuator_forcerange[2 * i], m->actuator_forcerange[2 * i + 1]);
      }
    }
    // qfrc_actuator = moment' * force (mju_mulMatTVec skips a zero force); a
    // joint transmission's moment row is the gear at the joint's dof, 0 elsewhere
    for (int r = 0; r < nu; ++r) {
      const LaneMask pushing = force[r] != 0;
      const int dof = m->jnt_dofadr[m->actuator_trnid[2 * r]];
      const double gear = m->actuator_gear[6 * r];
      for (int k = 0; k < nv; ++k) {
        qfrc_actuator[k] = Select(pushing, qfrc_actuator[k] + (k == dof ? gear : 0.0) * force[r], qfrc_actuator[k]);
      }
    }
  }

  // mj_fwdAcceleration: qfrc_smooth (qfrc_applied and xfrc_applied zero), qacc = M \ qfrc_smooth
  for (int i = 0; i < nv; ++i) {
    Lanes f = qfrc_passive[i] - qfrc_bias[i];
    f += 0.0;  // qfrc_applied
    f += qfrc_actuator[i];
    qacc[i] = f;
  }
  // mj_solveLD, one vector (its first sweep skips a zero entry)
  for (int i = nv - 1; i >= 0; --i) {
    if (m->dof_simplenum[i]) continue;
    const Lanes t = qacc[i];
    const LaneMask nonzero = t != 0;
    int adr = m->dof_Madr[i] + 1;
    for (int j = m->dof_parentid[i]; j >= 0; j = m->dof_parentid[j]) {
      qacc[j] = Select(nonzero, qacc[j] - w.qLD[adr++] * t, qacc[j]);
    }
  }
  for (int i = 0; i < nv; ++i) qacc[i] *= w.qLDiagInv[i];
  for (int i = 0; i < nv; ++i) {
    if (m->dof_simplenum[i]) continue;
    int adr = m->dof_Madr[i] + 1;
    Lanes t = qacc[i];
    for (int j = m->dof_parentid[i]; j >= 0; j = m->dof_parentid[j]) t -= w.qLD[adr++] * qacc[j];
    qacc[i] = t;
  }
  // mj_fwdConstraint with no rows: qacc = qacc_smooth
  return handed_back;
}

// mj_step (mj_checkPos, mj_checkVel, mj_forward, mj_checkAcc, mj_RungeKutta
// with N = 4) on the lanes; returns the lanes handed back as bits (no vector
// crosses into the two entry points below: their ABIs for it differ). X[s] =
// (qpos, qvel) of stage s, F[s] its qacc.
unsigned StepLanes(const mjModel* m, Lanes* qpos, Lanes* qvel, Lanes* qacc_warmstart, const Lanes* ctrl,
                   Lanes* xpos_out) {
  const int nv = m->nv;
  Work w;
  LaneMask handed_back = {0, 0, 0, 0};
  for (int i = 0; i < nv; ++i) handed_back |= IsBad(qpos[i]) | IsBad(qvel[i]);  // mjData reset
  Lanes xq[4][Rk4Replay::kMaxJoints], xv[4][Rk4Replay::kMaxJoints], f[4][Rk4Replay::kMaxJoints];
  Lanes dx[2 * Rk4Replay::kMaxJoints];
  for (int i = 0; i < nv; ++i) {
    xq[0][i] = qpos[i];
    xv[0][i] = qvel[i];
  }
  handed_back |= Forward(m, w, xq[0], xv[0], ctrl, f[0]);  // mj_step's mj_forward
  for (int i = 0; i < nv; ++i) handed_back |= IsBad(f[0][i]);  // mj_checkAcc
  const double h = m->opt.timestep;
  for (int s = 1; s < 4; ++s) {
    for (int k = 0; k < 2 * nv; ++k) dx[k] = Splat(0);
    for (int j = 0; j < s; ++j) {
      const double a = kRk4A[(s - 1) * 3 + j];
      for (int k = 0; k < nv; ++k) dx[k] += xv[j][k] * a;
      for (int k = 0; k < nv; ++k) dx[nv + k] += f[j][k] * a;
    }
    for (int k = 0; k < nv; ++k) {
      xq[s][k] = xq[0][k];
      xv[s][k] = xv[0][k];
    }
    // mj_integratePos (hinge and slide: one number each), then the velocities
    for (int j = 0; j < m->njnt; ++j) xq[s][m->jnt_qposadr[j]] += h * dx[m->jnt_dofadr[j]];
    for (int k = 0; k < nv; ++k) xv[s][k] += dx[nv + k] * h;
    handed_back |= Forward(m, w, xq[s], xv[s], ctrl, f[s]);
  }
  for (int k = 0; k < 2 * nv; ++k) dx[k] = Splat(0);
  for (int j = 0; j < 4; ++j) {
    for (int k = 0; k < nv; ++k) dx[k] += xv[j][k] * kRk4B[j];
    for (int k = 0; k < nv; ++k) dx[nv + k] += f[j][k] * kRk4B[j];
  }
  // mj_advance: velocities, then positions with the combined velocity dX
  for (int k = 0; k < nv; ++k) qvel[k] = xv[0][k] + dx[nv + k] * h;
  for (int k = 0; k < nv; ++k) qpos[k] = xq[0][k];
  for (int j = 0; j < m->njnt; ++j) qpos[m->jnt_qposadr[j]] += h * dx[m->jnt_dofadr[j]];
  for (int k = 0; k < nv; ++k) qacc_warmstart[k] = f[3][k];  // mj_fwdConstraint's copy of the last stage
  for (int k = 0; k < 3 * m->nbody; ++k) xpos_out[k] = w.xpos[k];
  return mj::Bits(handed_back);
}

// The same code for CPUs with AVX2 (4 lanes an instruction) and without
// (GCC splits each into SSE2 halves): AVX has no FMA, and without contraction
// no instruction set changes a bit. Only pointers and bits cross into them:
// a vector argument or return value is passed differently on the two sides
// (GCC miscompiled it silently, clang refuses it).
__attribute__((target("avx2"), flatten)) unsigned StepLanesAvx2(const mjModel* m, Lanes* qpos, Lanes* qvel,
                                                                Lanes* warm, const Lanes* ctrl, Lanes* xpos) {
  return StepLanes(m, qpos, qvel, warm, ctrl, xpos);
}
__attribute__((flatten)) unsigned StepLanesBaseline(const mjModel* m, Lanes* qpos, Lanes* qvel, Lanes* warm,
                                                    const Lanes* ctrl, Lanes* xpos) {
  return StepLanes(m, qpos, qvel, warm, ctrl, xpos);
}

}  // namespace

unsigned Rk4Replay::StepLanes(const State* states, int n) {
  const mjModel* m = m_;
  if (n < 1 || n > kLanes) throw std::invalid_argument("Rk4Replay::StepLanes: 1 to 4 states");
  if (mjcb_control != nullptr || mjcb_passive != nullptr) return 0;
  const int nv = m->nv, nu = m->nu;
  // lanes past n repeat the first state; their results are dropped
  Lanes qpos[kMaxJoints], qvel[kMaxJoints], warm[kMaxJoints], ctrl[kMaxActuators], xpos[3 * kMaxBodies];
  for (int l = 0; l < kLanes; ++l) {
    const State& s = states[l < n ? l : 0];
    for (int i = 0; i < nv; ++i) {
      qpos[i][l] = s.qpos[i];
      qvel[i][l] = s.qvel[i];
      warm[i][l] = s.qacc_warmstart[i];
    }
    for (int i = 0; i < nu; ++i) ctrl[i][l] = s.ctrl[i];
  }
  const unsigned handed_back = avx2_ ? StepLanesAvx2(m, qpos, qvel, warm, ctrl, xpos)
                                    : StepLanesBaseline(m, qpos, qvel, warm, ctrl, xpos);
  const unsigned stepped = ~handed_back & ((1u << n) - 1);
  for (int l = 0; l < n; ++l) {
    if (!(stepped & (1u << l))) continue;
    const State& s = states[l];
    for (int i = 0; i < nv; ++i) {
      s.qpos[i] = qpos[i][l];
      s.qvel[i] = qvel[i][l];
      s.qacc_warmstart[i] = warm[i][l];
    }
    *s.time += m->opt.timestep;  // mj_RungeKutta restores the time, mj_advance adds one step
    for (int k = 0; k < 3 * m->nbody; ++k) xpos_[l][k] = xpos[k][l];
  }
  return stepped;
}

bool Rk4Replay::Step(double* qpos, double* qvel, double* time, double* qacc_warmstart, const double* ctrl) {
  const State state{qpos, qvel, time, qacc_warmstart, ctrl};
  return StepLanes(&state, 1) == 1;
}

}  // namespace symx
