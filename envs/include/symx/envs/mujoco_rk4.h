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
  static constexpr int kLanes = 4;  // states stepped together (SIMD lanes)

  // Empty if Step can replay mj_step on m; otherwise the first thing it
  // cannot (a joint type, a constraint kind, a stage that is switched on).
  static std::string Unsupported(const mjModel_* m);

  // m must stay alive; throws std::invalid_argument with Unsupported's reason.
  // The lanes run on AVX2 where the CPU has it, unless allow_avx2 is false
  // (the tests run both; the bits are the same).
  explicit Rk4Replay(const mjModel_* m, bool allow_avx2 = true);

  bool uses_avx2() const { return avx2_; }

  // What a step reads and writes of one state: nv numbers each, nu controls.
  struct State {
    double* qpos;
    double* qvel;
    double* time;
    double* qacc_warmstart;
    const double* ctrl;
  };

  // One mj_step from (qpos, qvel, time, ctrl), with qfrc_applied and
  // xfrc_applied zero (what mjData starts with). True: qpos, qvel, time and
  // qacc_warmstart hold what mj_step leaves in mjData, and xpos() the bodies'
  // positions it leaves there (those of its last RK4 stage). False, with
  // nothing written: mj_step would do what the replay does not (a joint
  // limit within its margin, a bad number's reset or warning, a control or
  // passive callback installed): run mj_step on this state instead.
  bool Step(double* qpos, double* qvel, double* time, double* qacc_warmstart, const double* ctrl);

  // Step on 1 to kLanes states at once, one per SIMD lane (the same
  // operations per lane, so each lane's bits are Step's). Bit i of the result
  // is set where states[i] was stepped (and xpos(i) is its bodies'); a state
  // whose bit is clear was left as it was, for mj_step.
  unsigned StepLanes(const State* states, int n);

  // Every body's position (3 numbers a body, world first) for lane `lane` of
  // the last step, valid where that step stepped it.
  const double* xpos(int lane = 0) const { return xpos_[lane]; }

 private:
  const mjModel_* m_;
  bool avx2_;
  double xpos_[kLanes][3 * kMaxBodies] = {};
};

}  // namespace symx
