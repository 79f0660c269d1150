#include "symx/envs/mujoco_rk4.h"

#include <mujoco/mujoco.h>

#include <cmath>
#include <stdexcept>

#include "mujoco_spatial.h"

// Compiled with -ffp-contract=off (envs/CMakeLists.txt): every a*b+c below must
// round twice, as in libmujoco. The stage and function names are MuJoCo 2.2.2's
// (engine_forward.c, engine_core_smooth.c); each block follows its original
// line for line, including additions of zero (0 + -0 is +0).

namespace symx {

namespace {

namespace mj = mujoco22;

// mju_isBad
bool IsBad(double x) { return x != x || x > mjMAXVAL || x < -mjMAXVAL; }

// mju_clip
double Clip(double x, double lo, double hi) {
  if (x < lo) return lo;
  if (x > hi) return hi;
  return x;
}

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

Rk4Replay::Rk4Replay(const mjModel* m) : m_(m), nbody_(m->nbody), njnt_(m->njnt), nv_(m->nv), nu_(m->nu) {
  const std::string why = Unsupported(m);
  if (!why.empty()) throw std::invalid_argument("Rk4Replay: the model has " + why);
  // the world body's frames, as mj_kinematics sets them (they never change)
  for (int k = 0; k < 3; ++k) xpos_[k] = xipos_[k] = 0;
  xquat_[0] = 1;
  xquat_[1] = xquat_[2] = xquat_[3] = 0;
  for (int k = 0; k < 9; ++k) xmat_[k] = ximat_[k] = (k % 4 == 0) ? 1 : 0;
}

bool Rk4Replay::LimitActive(const double* qpos) const {
  const mjModel* m = m_;
  // mj_makeConstraint -> mj_instantiateLimit: a row where dist < margin
  if (Disabled(m, mjDSBL_CONSTRAINT) || m->njmax == 0 || Disabled(m, mjDSBL_LIMIT)) return false;
  for (int j = 0; j < njnt_; ++j) {
    if (!m->jnt_limited[j]) continue;
    const double value = qpos[m->jnt_qposadr[j]], margin = m->jnt_margin[j];
    for (int side = -1; side <= 1; side += 2) {
      const double dist = side * (m->jnt_range[2 * j + (side + 1) / 2] - value);
      if (dist < margin) return true;
    }
  }
  return false;
}

bool Rk4Replay::Forward(const double* qpos, const double* qvel, const double* ctrl, double* qacc) {
  const mjModel* m = m_;
  const int nbody = nbody_, nv = nv_;
  if (LimitActive(qpos)) return false;

  // mj_kinematics (hinge and slide joints only; no geoms or sites: nothing reads them)
  for (int i = 1; i < nbody; ++i) mj::PoseBody(m, qpos, i, xpos_, xquat_, xmat_, xanchor_, xaxis_);
  for (int i = 1; i < nbody; ++i) {
    mj::LocalToGlobalPos(xipos_ + 3 * i, m->body_ipos + 3 * i, xpos_ + 3 * i, xmat_ + 9 * i, m->body_sameframe[i]);
    mj::LocalToGlobalMat(ximat_ + 9 * i, m->body_iquat + 4 * i, xquat_ + 4 * i, xmat_ + 9 * i, m->body_sameframe[i]);
  }

  // mj_comPos
  double mass_subtree[kMaxBodies];
  for (int i = 0; i < nbody; ++i) mass_subtree[i] = 0;
  for (int k = 0; k < 3 * nbody; ++k) subtree_com_[k] = 0;
  for (int i = nbody - 1; i >= 0; --i) {
    double* com = subtree_com_ + 3 * i;
    for (int k = 0; k < 3; ++k) com[k] += xipos_[3 * i + k] * m->body_mass[i];
    mass_subtree[i] += m->body_mass[i];
    if (i) {
      const int j = m->body_parentid[i];
      for (int k = 0; k < 3; ++k) subtree_com_[3 * j + k] += com[k];
      mass_subtree[j] += mass_subtree[i];
    }
    if (mass_subtree[i] < mjMINVAL) {
      mj::Copy3(com, xipos_ + 3 * i);
    } else {
      const double scl = 1.0 / (mjMINVAL > mass_subtree[i] ? mjMINVAL : mass_subtree[i]);
      for (int k = 0; k < 3; ++k) com[k] = com[k] * scl;
    }
  }
  double offset[3];
  for (int i = 1; i < nbody; ++i) {
    const double* root = subtree_com_ + 3 * m->body_rootid[i];
    for (int k = 0; k < 3; ++k) offset[k] = xipos_[3 * i + k] - root[k];
    mj::InertCom(cinert_ + 10 * i, m->body_inertia + 3 * i, ximat_ + 9 * i, offset, m->body_mass[i]);
  }
  for (int j = 0; j < njnt_; ++j) {
    double* cdof = cdof_ + 6 * m->jnt_dofadr[j];
    const double* axis = xaxis_ + 3 * j;
    if (m->jnt_type[j] == mjJNT_SLIDE) {  // mju_dofCom without offset
      cdof[0] = cdof[1] = cdof[2] = 0;
      mj::Copy3(cdof + 3, axis);
    } else {
      const double* root = subtree_com_ + 3 * m->body_rootid[m->jnt_bodyid[j]];
      for (int k = 0; k < 3; ++k) offset[k] = root[k] - xanchor_[3 * j + k];
      mj::Copy3(cdof, axis);
      mj::Cross(cdof + 3, axis, offset);
    }
  }

  // mj_crb (skipsimple: a simple dof's diagonal is its dof_M0)
  for (int k = 10; k < 10 * nbody; ++k) crb_[k] = cinert_[k];
  for (int i = nbody - 1; i > 0; --i) {
    const int parent = m->body_parentid[i];
    if (parent > 0) {
      for (int k = 0; k < 10; ++k) crb_[10 * parent + k] += crb_[10 * i + k];
    }
  }
  for (int k = 0; k < m->nM; ++k) qM_[k] = 0;
  double tmp[6], tmp1[6];
  for (int i = nv - 1; i >= 0; --i) {
    if (m->dof_simplenum[i]) {
      qM_[m->dof_Madr[i]] = m->dof_M0[i];
      continue;
    }
    int adr = m->dof_Madr[i];
    qM_[adr] = m->dof_armature[i];
    mj::MulInertVec(tmp, crb_ + 10 * m->dof_bodyid[i], cdof_ + 6 * i);
    for (int j = i; j >= 0; j = m->dof_parentid[j]) qM_[adr++] += mj::Dot6(cdof_ + 6 * j, tmp);
  }

  // mj_factorM (mj_factorI): L'DL in place; a tiny pivot is MuJoCo's warning
  for (int k = 0; k < m->nM; ++k) qLD_[k] = qM_[k];
  for (int k = nv - 1; k >= 0; --k) {
    const int kk = m->dof_Madr[k];
    if (qLD_[kk] < mjMINVAL) return false;
    if (m->dof_simplenum[k]) continue;
    int ki = kk + 1;
    for (int i = m->dof_parentid[k]; i >= 0; i = m->dof_parentid[i]) {
      const double t = qLD_[ki] / qLD_[kk];
      const int cnt = m->dof_Madr[i + 1] - m->dof_Madr[i];  // i < k <= nv - 1
      const double scl = -t;
      double* row = qLD_ + m->dof_Madr[i];
      for (int c = 0; c < cnt; ++c) row[c] += qLD_[ki + c] * scl;
      qLD_[ki] = t;
      ++ki;
    }
  }
  for (int i = 0; i < nv; ++i) qLDiagInv_[i] = 1.0 / qLD_[m->dof_Madr[i]];

  // mj_comVel
  for (int k = 0; k < 6; ++k) cvel_[k] = 0;
  for (int i = 1; i < nbody; ++i) {
    double cvel[6];
    for (int k = 0; k < 6; ++k) cvel[k] = cvel_[6 * m->body_parentid[i] + k];
    const int bda = m->body_dofadr[i];
    for (int j = 0; j < m->body_dofnum[i]; ++j) {
      const double* cdof = cdof_ + 6 * (bda + j);
      mj::CrossMotion(cdof_dot_ + 6 * (bda + j), cvel, cdof);
      for (int k = 0; k < 6; ++k) tmp[k] = cdof[k] * qvel[bda + j];  // mju_mulDofVec, one dof
      for (int k = 0; k < 6; ++k) cvel[k] += tmp[k];
    }
    for (int k = 0; k < 6; ++k) cvel_[6 * i + k] = cvel[k];
  }

  // mj_passive: joint springs, then dof dampers
  double qfrc_passive[kMaxJoints];
  for (int i = 0; i < nv; ++i) qfrc_passive[i] = 0;
  if (!Disabled(m, mjDSBL_PASSIVE)) {
    for (int j = 0; j < njnt_; ++j) {
      const int padr = m->jnt_qposadr[j];
      qfrc_passive[m->jnt_dofadr[j]] -= m->jnt_stiffness[j] * (qpos[padr] - m->qpos_spring[padr]);
    }
    for (int i = 0; i < nv; ++i) qfrc_passive[i] -= m->dof_damping[i] * qvel[i];
  }

  // mj_rne without acceleration: qfrc_bias
  double cacc[6 * kMaxBodies], cfrc[6 * kMaxBodies], qfrc_bias[kMaxJoints];
  for (int k = 0; k < 6; ++k) cacc[k] = 0;
  if (!Disabled(m, mjDSBL_GRAVITY)) {
    for (int k = 0; k < 3; ++k) cacc[3 + k] = m->opt.gravity[k] * -1;
  }
  for (int i = 1; i < nbody; ++i) {
    const int bda = m->body_dofadr[i], n = m->body_dofnum[i];
    // mju_mulDofVec(tmp, cdof_dot, qvel, n)
    if (n == 1) {
      for (int k = 0; k < 6; ++k) tmp[k] = cdof_dot_[6 * bda + k] * qvel[bda];
    } else {
      for (int k = 0; k < 6; ++k) tmp[k] = 0;
      for (int r = 0; r < n; ++r) {
        const double v = qvel[bda + r];
        if (v != 0) {
          for (int k = 0; k < 6; ++k) tmp[k] += cdof_dot_[6 * (bda + r) + k] * v;
        }
      }
    }
    const double* pacc = cacc + 6 * m->body_parentid[i];
    for (int k = 0; k < 6; ++k) cacc[6 * i + k] = pacc[k] + tmp[k];
    mj::MulInertVec(cfrc + 6 * i, cinert_ + 10 * i, cacc + 6 * i);
    mj::MulInertVec(tmp, cinert_ + 10 * i, cvel_ + 6 * i);
    mj::CrossForce(tmp1, cvel_ + 6 * i, tmp);
    for (int k = 0; k < 6; ++k) cfrc[6 * i + k] += tmp1[k];
  }
  for (int k = 0; k < 6; ++k) cfrc[k] = 0;
  for (int i = nbody - 1; i > 0; --i) {
    const int parent = m->body_parentid[i];
    if (parent) {
      for (int k = 0; k < 6; ++k) cfrc[6 * parent + k] += cfrc[6 * i + k];
    }
  }
  for (int i = 0; i < nv; ++i) qfrc_bias[i] = mj::Dot6(cdof_ + 6 * i, cfrc + 6 * m->dof_bodyid[i]);

  // mj_fwdActuation: motors (fixed gain, no bias, no dynamics) on joints
  double qfrc_actuator[kMaxJoints];
  for (int i = 0; i < nv; ++i) qfrc_actuator[i] = 0;
  if (nu_ > 0 && !Disabled(m, mjDSBL_ACTUATION)) {
    double c[kMaxActuators], force[kMaxActuators];
    for (int i = 0; i < nu_; ++i) {
      c[i] = !Disabled(m, mjDSBL_CLAMPCTRL) && m->actuator_ctrllimited[i]
                 ? Clip(ctrl[i], m->actuator_ctrlrange[2 * i], m->actuator_ctrlrange[2 * i + 1])
                 : ctrl[i];
    }
    for (int i = 0; i < nu_; ++i) {
      if (IsBad(c[i])) return false;  // MuJoCo's warning, and all controls zeroed
    }
    for (int i = 0; i < nu_; ++i) {
      force[i] = m->actuator_gainprm[mjNGAIN * i] * c[i];
      force[i] += 0.0;  // the bias, mjBIAS_NONE
      if (m->actuator_forcelimited[i]) {
        force[i] = Clip(force[i], m->actuator_forcerange[2 * i], m->actuator_forcerange[2 * i + 1]);
      }
    }
    // qfrc_actuator = moment' * force; a joint transmission's moment row is
    // the gear at the joint's dof and 0 elsewhere
    for (int r = 0; r < nu_; ++r) {
      if (force[r] == 0) continue;
      const int dof = m->jnt_dofadr[m->actuator_trnid[2 * r]];
      const double gear = m->actuator_gear[6 * r];
      for (int k = 0; k < nv; ++k) qfrc_actuator[k] += (k == dof ? gear : 0.0) * force[r];
    }
  }

  // mj_fwdAcceleration: qfrc_smooth (qfrc_applied and xfrc_applied zero), qacc = M \ qfrc_smooth
  for (int i = 0; i < nv; ++i) {
    double f = qfrc_passive[i] - qfrc_bias[i];
    f += 0.0;  // qfrc_applied
    f += qfrc_actuator[i];
    qacc[i] = f;
  }
  // mj_solveLD, one vector
  for (int i = nv - 1; i >= 0; --i) {
    const double t = qacc[i];
    if (m->dof_simplenum[i] || t == 0) continue;
    int adr = m->dof_Madr[i] + 1;
    for (int j = m->dof_parentid[i]; j >= 0; j = m->dof_parentid[j]) qacc[j] -= qLD_[adr++] * t;
  }
  for (int i = 0; i < nv; ++i) qacc[i] *= qLDiagInv_[i];
  for (int i = 0; i < nv; ++i) {
    if (m->dof_simplenum[i]) continue;
    int adr = m->dof_Madr[i] + 1;
    double t = qacc[i];
    for (int j = m->dof_parentid[i]; j >= 0; j = m->dof_parentid[j]) t -= qLD_[adr++] * qacc[j];
    qacc[i] = t;
  }
  // mj_fwdConstraint with no rows: qacc = qacc_smooth
  return true;
}

bool Rk4Replay::Step(double* qpos, double* qvel, double* time, double* qacc_warmstart, const double* ctrl) {
  const int nv = nv_;
  const mjModel* m = m_;
  if (mjcb_control != nullptr || mjcb_passive != nullptr) return false;
  // mj_checkPos, mj_checkVel: a bad number resets mjData
  for (int i = 0; i < nv; ++i) {
    if (IsBad(qpos[i]) || IsBad(qvel[i])) return false;
  }
  // X[i] = (qpos, qvel) of stage i, F[i] its qacc (mj_RungeKutta with N = 4)
  double xq[4][kMaxJoints] = {}, xv[4][kMaxJoints] = {}, f[4][kMaxJoints], dx[2 * kMaxJoints];
  for (int i = 0; i < nv; ++i) {
    xq[0][i] = qpos[i];
    xv[0][i] = qvel[i];
  }
  if (!Forward(xq[0], xv[0], ctrl, f[0])) return false;  // mj_step's mj_forward
  for (int i = 0; i < nv; ++i) {
    if (IsBad(f[0][i])) return false;  // mj_checkAcc
  }
  const double h = m->opt.timestep;
  for (int s = 1; s < 4; ++s) {
    for (int k = 0; k < 2 * nv; ++k) dx[k] = 0;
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
    for (int j = 0; j < njnt_; ++j) xq[s][m->jnt_qposadr[j]] += h * dx[m->jnt_dofadr[j]];
    for (int k = 0; k < nv; ++k) xv[s][k] += dx[nv + k] * h;
    if (!Forward(xq[s], xv[s], ctrl, f[s])) return false;
  }
  for (int k = 0; k < 2 * nv; ++k) dx[k] = 0;
  for (int j = 0; j < 4; ++j) {
    for (int k = 0; k < nv; ++k) dx[k] += xv[j][k] * kRk4B[j];
    for (int k = 0; k < nv; ++k) dx[nv + k] += f[j][k] * kRk4B[j];
  }
  // mj_advance: velocities, then positions with the combined velocity dX, then time
  for (int k = 0; k < nv; ++k) qvel[k] = xv[0][k] + dx[nv + k] * h;
  for (int k = 0; k < nv; ++k) qpos[k] = xq[0][k];
  for (int j = 0; j < njnt_; ++j) qpos[m->jnt_qposadr[j]] += h * dx[m->jnt_dofadr[j]];
  *time += h;
  for (int k = 0; k < nv; ++k) qacc_warmstart[k] = f[3][k];  // mj_fwdConstraint's copy of the last stage
  return true;
}

}  // namespace symx
