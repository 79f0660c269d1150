// MuJoCo 2.2.2's mj_step with the RK4 integrator, replayed inline for small
// torque-driven trees of hinge and slide joints (the reacher).
//
// mj_step is four mj_forward passes and an RK4 combination; for a model this
// small most of its time goes to ~40 tiny library calls a pass and the stages
// that have nothing to do here (collision, tendons, constraints, sensors).
// The replay does only the stages this kind of model needs (kinematics,
// composite inertia, its LDL factor, velocities, passive forces, the bias
// forces, motors) with the same IEEE operations in the same order as MuJoCo's
// engine_forward.c, engine_core_smooth.c and engine_util_*.c (its file is
// compiled without FMA contraction), so it gives the same bits:
// tests/mujoco_rk4_test.cc compares it with mj_step on the reacher and on a
// model with no zero in its geometry, and a joint limit or a bad number hands
// the step back to mj_step.
#pragma once

#include <string>

struct mjModel_;

namespace symx {

class Rk4Replay {
 public:
  static constexpr int kMaxBodies = 16, kMaxJoints = 16, kMaxActuators = 8;

  // Empty if Step can replay mj_step on m; otherwise the first thing it
  // cannot (a joint type, a constraint kind, a stage that is switched on).
  static std::string Unsupported(const mjModel_* m);

  // m must stay alive; throws std::invalid_argument with Unsupported's reason.
  explicit Rk4Replay(const mjModel_* m);

  // One mj_step from (qpos, qvel, time, ctrl), with qfrc_applied and
  // xfrc_applied zero (what mjData starts with). True: qpos, qvel, time and
  // qacc_warmstart hold what mj_step leaves in mjData, and xpos() the bodies'
  // positions it leaves there (those of its last RK4 stage). False, with
  // nothing written: mj_step would do what the replay does not (a joint
  // limit within its margin, a bad number's reset or warning, a control or
  // passive callback installed): run mj_step on this state instead.
  bool Step(double* qpos, double* qvel, double* time, double* qacc_warmstart, const double* ctrl);

  // Every body's position (3 numbers a body, world first) after the last
  // Step that returned true.
  const double* xpos() const { return xpos_; }

 private:
  // One forward pass (mj_forward's arithmetic for this kind of model): qacc
  // from (qpos, qvel, ctrl); false where a joint limit would be instantiated
  // or the inertia's factor would warn.
  bool Forward(const double* qpos, const double* qvel, const double* ctrl, double* qacc);
  bool LimitActive(const double* qpos) const;

  const mjModel_* m_;
  int nbody_, njnt_, nv_, nu_;
  // a forward pass's intermediate arrays, as mjData names them
  double xpos_[3 * kMaxBodies], xquat_[4 * kMaxBodies], xmat_[9 * kMaxBodies];
  double xipos_[3 * kMaxBodies], ximat_[9 * kMaxBodies];
  double xanchor_[3 * kMaxJoints], xaxis_[3 * kMaxJoints];
  double subtree_com_[3 * kMaxBodies], cinert_[10 * kMaxBodies], crb_[10 * kMaxBodies];
  double cdof_[6 * kMaxJoints], cvel_[6 * kMaxBodies], cdof_dot_[6 * kMaxJoints];
  double qM_[kMaxJoints * (kMaxJoints + 1) / 2], qLD_[kMaxJoints * (kMaxJoints + 1) / 2];
  double qLDiagInv_[kMaxJoints];
};

}  // namespace symx
