// reaction/task_preservation.h on the 7R panda (redundant for a 6D task).
//
//  - J M⁻¹ N τ = 0: the reflex adds no task acceleration (to round-off, 1e-12 relative);
//  - closed loop: a Cartesian impedance holds the tip while a contact pushes link 4 (body 3).
//    With the reaction τ_task + N K_R r (r from the momentum residual) the tip error stays
//    that of no reflex at all (within 20 %), the unprojected reflex τ_task + K_R r adds its
//    own error (> 1.5× the projected one), and the elbow yields more than without reflex;
//  - supervisor: idle ⇔ relax ⇔ abort with hysteresis, one step per cycle, NaN → abort.
#include <Eigen/Dense>

#include <momenta/control/cartesian_impedance.h>
#include <momenta/reaction/task_preservation.h>
#include <momenta/residuals/momentum_residual.h>
#include <momenta/robots/panda.h>

#include <cmath>
#include <cstdio>

#include "rigid_arm_sim.h"

#include <CppUTest/TestHarness.h>

using momenta::Command;
using momenta::FaultWord;
using momenta::Status;
using momenta::TaskSupervisorState;
using momenta::robots::panda;

namespace {

constexpr double kT = 1e-3;
using V = panda::Vector<double>;

V panda_pose() { return (V() << 0.1, -0.4, 0.1, -2.0, 0.1, 1.7, 0.6).finished(); }

template <class S>
typename momenta::TaskPreservingReflex<panda, S>::Params task_params() {
  typename momenta::TaskPreservingReflex<panda, S>::Params p;
  p.reflex_gain = panda::Vector<S>::Constant(static_cast<S>(2.0));
  p.relax_off_Nm = static_cast<S>(5.0);
  p.relax_on_Nm = static_cast<S>(10.0);
  p.abort_off_Nm = static_cast<S>(20.0);
  p.abort_on_Nm = static_cast<S>(30.0);
  p.abort_task_error_off_m = static_cast<S>(0.02);
  p.abort_task_error_m = static_cast<S>(0.05);
  p.torque_limit_Nm = panda::Vector<S>::Constant(static_cast<S>(1e6));
  return p;
}

TEST_GROUP(TaskPreservation){};

template <class S>
void check_no_task_acceleration(double tolerance) {
  using VS = panda::Vector<S>;
  momenta::TaskPreservingReflex<panda, S> reflex(task_params<S>());
  FaultWord faults;
  Command<panda, S> out;
  const VS q = panda_pose().template cast<S>();
  const VS r = V::LinSpaced(-3.0, 4.0).template cast<S>();  // ‖r‖ ≈ 7.5 < relax_on: idle
  VS g = VS::Zero();
  panda::gravity_torque(q, g);
  {
    momenta_test::NoHeapScope no_heap;
    CHECK(reflex.compute(q, r, g, S(0), out, faults) == Status::kOk);
  }
  CHECK(reflex.state() == TaskSupervisorState::kIdle);
  // out − g = N K_R r: independent check of its task acceleration in double.
  panda::Matrix<double> M;
  panda::mass_matrix(V(q.template cast<double>()), M);
  panda::Jacobian<double> J;
  panda::tip_jacobian(V(q.template cast<double>()), J);
  const Eigen::Matrix<double, 6, 1> a = J * M.ldlt().solve((out.value - g).template cast<double>());
  const Eigen::Matrix<double, 6, 1> a_unprojected = J * M.ldlt().solve(2.0 * r.template cast<double>());
  CHECK(a.norm() < tolerance * a_unprojected.norm());
  CHECK((out.value - g).template cast<double>().norm() > 0.1 * (2.0 * r.template cast<double>()).norm());  // not all removed
  CHECK_FALSE(faults.any());
}

TEST(TaskPreservation, ProjectedReflexAddsNoTaskAccelerationDouble) { check_no_task_acceleration<double>(1e-12); }
TEST(TaskPreservation, ProjectedReflexAddsNoTaskAccelerationFloat) { check_no_task_acceleration<float>(1e-3); }

// Closed loop: returns the peak tip position error and the final displacement of the
// contact point along the force.
struct LoopResult {
  double peak_tip_error_m;
  double contact_yield_m;
};

enum class Reaction { kNone, kProjected, kUnprojected };

LoopResult run_contact(Reaction reaction) {
  const V q0 = panda_pose();
  panda::Pose<double> tip0;
  panda::tip_pose(q0, tip0);
  auto ip = momenta::CartesianImpedance<panda, double>::Params::uniform(1500.0, 150.0, 80.0, 8.0);
  ip.use_null_space_posture = true;
  ip.posture = q0;
  ip.null_stiffness = V::Constant(5.0);
  ip.null_damping = V::Constant(2.0);
  ip.torque_limit_Nm = V::Constant(1e6);
  momenta::CartesianImpedance<panda, double> impedance(ip);
  auto tp = task_params<double>();
  tp.relax_on_Nm = 1e3;  // stay idle: this test compares the projection itself
  tp.relax_off_Nm = 500.0;
  tp.abort_on_Nm = 2e3;
  tp.abort_off_Nm = 1.5e3;
  momenta::TaskPreservingReflex<panda, double> reflex(tp);
  momenta::MomentumResidual<panda, double> residual(momenta::MomentumResidual<panda, double>::Params::uniform(50.0));
  // Contact on body 3 (the elbow), 0.05 m along its z, pushing for 0.5 s.
  const int body = 3;
  const Eigen::Vector3d point(0.0, 0.0, 0.05), force(0.0, 25.0, 0.0);
  auto contact = [&](double t, const V& q, const V&) {
    return t < 0.5 ? V(momenta_test::RigidArmSim<panda>::joint_torque_of_force(body, point, force, q)) : V(V::Zero());
  };
  auto contact_point = [&](const V& q) {
    panda::BodyPoses<double> poses;
    panda::forward_kinematics(q, poses);
    return Eigen::Vector3d(poses[body].p + poses[body].R * point);
  };
  const Eigen::Vector3d c0 = contact_point(q0);
  momenta_test::RigidArmSim<panda> sim(q0, V::Zero());
  FaultWord faults;
  V tau = V::Zero(), tau_task = V::Zero();
  Command<panda, double> out;
  double peak = 0.0;
  for (int k = 0; k < 1000; ++k) {
    CHECK(residual.update(sim.q(), sim.qd(), tau, kT, faults) == Status::kOk);
    CHECK(impedance.compute(sim.q(), sim.qd(), tip0.p, tip0.R, panda::Vector6<double>::Zero(), tau_task, faults) ==
          Status::kOk);
    if (reaction == Reaction::kProjected) {
      CHECK(reflex.compute(sim.q(), residual.residual(), tau_task, 0.0, out, faults) == Status::kOk);
      tau = out.value;
    } else if (reaction == Reaction::kUnprojected) {
      tau = tau_task + tp.reflex_gain.cwiseProduct(residual.residual());
    } else {
      tau = tau_task;
    }
    sim.step(kT, tau, contact);
    panda::Pose<double> tip;
    panda::tip_pose(sim.q(), tip);
    peak = std::fmax(peak, (tip.p - tip0.p).norm());
  }
  CHECK_FALSE(faults.any());
  return {peak, (contact_point(sim.q()) - c0).dot(force.normalized())};
}

TEST(TaskPreservation, ClosedLoopKeepsTheTipWhileTheArmYields) {
  const LoopResult none = run_contact(Reaction::kNone);
  const LoopResult projected = run_contact(Reaction::kProjected);
  const LoopResult plain = run_contact(Reaction::kUnprojected);
  std::printf("\ntask preservation: peak tip error none %.3g m, projected %.3g m, unprojected %.3g m; "
              "elbow yield %.3g / %.3g / %.3g m\n",
              none.peak_tip_error_m, projected.peak_tip_error_m, plain.peak_tip_error_m, none.contact_yield_m,
              projected.contact_yield_m, plain.contact_yield_m);
  // The contact itself pushes the tip (the impedance resists it); the projected reflex adds
  // (almost) nothing to that — only through Λ(q), μ(q, q̇) changing with the self-motion —
  // while the unprojected one adds its own task error.
  CHECK(projected.peak_tip_error_m < 1.2 * none.peak_tip_error_m);
  CHECK(plain.peak_tip_error_m > 1.5 * projected.peak_tip_error_m);
  CHECK(projected.contact_yield_m > 1.1 * none.contact_yield_m);  // the reflex makes the elbow give way
}

TEST(TaskPreservation, SupervisorMovesIdleRelaxAbortWithHysteresis) {
  momenta::TaskPreservingReflex<panda, double> reflex(task_params<double>());
  CHECK(reflex.state() == TaskSupervisorState::kIdle);
  reflex.update_supervisor(9.0, 0.0);
  CHECK(reflex.state() == TaskSupervisorState::kIdle);
  reflex.update_supervisor(35.0, 0.0);  // above abort, but one step per cycle
  CHECK(reflex.state() == TaskSupervisorState::kRelax);
  reflex.update_supervisor(35.0, 0.0);
  CHECK(reflex.state() == TaskSupervisorState::kAbort);
  reflex.update_supervisor(25.0, 0.0);  // between abort_off and abort_on: stays
  CHECK(reflex.state() == TaskSupervisorState::kAbort);
  reflex.update_supervisor(15.0, 0.03);  // residual low, task error still above its off level
  CHECK(reflex.state() == TaskSupervisorState::kAbort);
  reflex.update_supervisor(15.0, 0.01);
  CHECK(reflex.state() == TaskSupervisorState::kRelax);
  reflex.update_supervisor(7.0, 0.0);  // between relax_off and relax_on: stays
  CHECK(reflex.state() == TaskSupervisorState::kRelax);
  reflex.update_supervisor(12.0, 0.06);  // task error alone aborts
  CHECK(reflex.state() == TaskSupervisorState::kAbort);
  reflex.update_supervisor(1.0, 0.0);
  reflex.update_supervisor(1.0, 0.0);
  CHECK(reflex.state() == TaskSupervisorState::kIdle);
  reflex.update_supervisor(std::nan(""), 0.0);
  CHECK(reflex.state() == TaskSupervisorState::kAbort);
}

// In relax only the position rows are preserved; in abort the plain reflex K_R r + g.
TEST(TaskPreservation, RelaxKeepsPositionOnlyAndAbortIsThePlainReflex) {
  momenta::TaskPreservingReflex<panda, double> reflex(task_params<double>());
  FaultWord faults;
  Command<panda, double> out;
  const V q = panda_pose();
  V g = V::Zero();
  panda::gravity_torque(q, g);
  const V r = V::Constant(5.0);  // ‖r‖ = 13.2: relax
  CHECK(reflex.compute(q, r, g, 0.0, out, faults) == Status::kOk);
  CHECK(reflex.state() == TaskSupervisorState::kRelax);
  panda::Matrix<double> M;
  panda::mass_matrix(q, M);
  panda::Jacobian<double> J;
  panda::tip_jacobian(q, J);
  const Eigen::Matrix<double, 6, 1> a = J * M.ldlt().solve(out.value - g);
  CHECK(a.head<3>().norm() < 1e-12 * a.norm());
  CHECK(a.tail<3>().norm() > 1e-3);
  const V big = V::Constant(20.0);  // ‖r‖ = 53: abort on the next cycle
  CHECK(reflex.compute(q, big, g, 0.0, out, faults) == Status::kOk);
  CHECK(reflex.state() == TaskSupervisorState::kAbort);
  CHECK((out.value - (2.0 * big + g)).cwiseAbs().maxCoeff() < 1e-12);
  CHECK_FALSE(faults.any());
}

TEST(TaskPreservation, BadThresholdOrderingIsRejected) {
  auto p = task_params<double>();
  p.relax_off_Nm = 12.0;  // above relax_on
  FaultWord faults;
  momenta::TaskPreservingReflex<panda, double> reflex;
  CHECK(reflex.set_params(p, &faults) == Status::kInvalidParameter);
  CHECK(faults.has(momenta::fault::kBadThreshold));
  Command<panda, double> out;
  faults.raw = 0;
  CHECK(reflex.compute(panda_pose(), V::Zero(), V::Zero(), 0.0, out, faults) == Status::kInvalidParameter);
  CHECK(faults.has(momenta::fault::kBadThreshold));
}

}  // namespace
