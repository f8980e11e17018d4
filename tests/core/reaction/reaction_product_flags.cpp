// Compile check: every reaction/ class instantiated for every shipped robot in double and
// float, built with the product flags plus the cross build's stricter warnings
// (-Wconversion -Wsign-conversion -Wdouble-promotion -Wold-style-cast, no exceptions/RTTI).
// It fails at compile time; the tests depend on it, so it is built with them.
#include <momenta/identification/current_sign_retrieval.h>
#include <momenta/control/elastic_gravity.h>
#include <momenta/reaction/elastic_gravity_cancellation.h>
#include <momenta/reaction/impedance_reaction.h>
#include <momenta/residuals/unsigned_current_residual.h>
#include <momenta/reaction/reaction_manager.h>
#include <momenta/reaction/strategies.h>
#include <momenta/reaction/strategy_sequence.h>
#include <momenta/reaction/task_preservation.h>
#include <momenta/reaction/time_scaling.h>
#include <momenta/robots/panda.h>
#include <momenta/robots/planar2r.h>
#include <momenta/robots/ur5.h>

namespace momenta_reaction_check {

template <class Robot, class S>
int exercise() {
  using V = typename Robot::template Vector<S>;
  using momenta::scalar::from_double;
  const V q = V::Constant(from_double<S>(0.1));
  const S dt = from_double<S>(0.001);
  momenta::FaultWord faults;
  int failures = 0;

  momenta::ElasticGravity<Robot, S> gravity(momenta::ElasticGravity<Robot, S>::Params::uniform(from_double<S>(1e5)));
  V q_bar, g_bar;
  failures += gravity.link_position_and_gravity(q, q_bar, g_bar, faults) != momenta::Status::kOk;
  failures += gravity.motor_reference(q, q_bar, faults) != momenta::Status::kOk;

  // Exact elastic gravity cancellation and the unknown-sign current tools (issue 15: they
  // live in reaction/, residuals/, identification/ and are checked here with the same flags).
  typename momenta::ElasticGravityCancellation<Robot, S>::Params cp;
  cp.stiffness_Nm_per_rad = V::Constant(from_double<S>(1e4));
  cp.motor_inertia_kgm2 = V::Constant(from_double<S>(0.1));
  const momenta::ElasticGravityCancellation<Robot, S> exact(cp);
  typename momenta::ElasticGravityCancellation<Robot, S>::Output eo;
  failures += exact.compute(q, q, q, q, eo, faults) != momenta::Status::kOk;
  failures += exact.compute_with_acceleration(q, q, q, q, q, eo, faults) != momenta::Status::kOk;
  typename momenta::UnsignedCurrentResidual<Robot, S>::Params up;
  up.residual = momenta::MomentumResidual<Robot, S>::Params::uniform(from_double<S>(50.0));
  up.threshold_Nm = V::Ones();
  momenta::UnsignedCurrentResidual<Robot, S> unsigned_residual(up);
  failures += unsigned_residual.update(q, q, q, V::Zero(), dt, faults) != momenta::Status::kOk;
  failures += unsigned_residual.isolated_body() < -1;
  typename momenta::CurrentSignRetrieval<Robot, S, 8>::Params sp;
  sp.zero_level_Nm = V::Ones();
  sp.start_level_Nm = V::Constant(from_double<S>(2.0));
  momenta::CurrentSignRetrieval<Robot, S, 8> retrieval(sp);
  failures += retrieval.update(q, q, faults) != momenta::Status::kOk;

  momenta::Command<Robot, S> command;
  failures += momenta::reaction::reflex<Robot, S>(q, q, V::Ones(), command, faults) != momenta::Status::kOk;
  failures += momenta::reaction::zero_gravity<Robot, S>(q, command, faults) != momenta::Status::kOk;
  failures += momenta::reaction::collaboration<Robot, S>(q, q, V::Ones(), command, faults) != momenta::Status::kOk;
  momenta::StopHold<Robot, S> hold(momenta::JointGains<Robot, S>::uniform(from_double<S>(1000.0), from_double<S>(50.0)));
  failures += hold.engage(q, faults) != momenta::Status::kOk;
  failures += hold.compute_torque(q, q, command, faults) != momenta::Status::kOk;
  failures += hold.compute_reference(command, faults) != momenta::Status::kOk;

  typename momenta::ElasticReaction<Robot, S>::Params ep;
  ep.gravity = momenta::ElasticGravity<Robot, S>::Params::uniform(from_double<S>(1e5));
  ep.kd = ep.kp_admittance = ep.reflex_gain = ep.admittance_gain = V::Ones();
  momenta::ElasticReaction<Robot, S> elastic(ep);
  momenta::ElasticJointState<Robot, S> x;
  failures += elastic.compute(momenta::Strategy::kAdmittance, x, dt, command, faults) != momenta::Status::kOk;

  momenta::TimeScaling<S> scaling;
  failures += scaling.step(dt, faults) != momenta::Status::kOk;

  typename momenta::TaskPreservingReflex<Robot, S>::Params tp;
  tp.reflex_gain = V::Ones();
  tp.relax_off_Nm = from_double<S>(1.0);
  tp.relax_on_Nm = from_double<S>(2.0);
  tp.abort_off_Nm = from_double<S>(3.0);
  tp.abort_on_Nm = from_double<S>(4.0);
  tp.abort_task_error_off_m = from_double<S>(0.01);
  tp.abort_task_error_m = from_double<S>(0.02);
  momenta::TaskPreservingReflex<Robot, S> task(tp);
  failures += task.compute(q, q, q, S(0), command, faults) == momenta::Status::kInvalidInput;

  typename momenta::ReactionManager<Robot, S>::Params mp;
  mp.reflex_gain = V::Ones();
  mp.hold_gains = momenta::JointGains<Robot, S>::uniform(from_double<S>(1000.0), from_double<S>(50.0));
  mp.collaboration_quiet_residual_Nm = from_double<S>(1.0);
  mp.collaboration_quiet_time_s = from_double<S>(0.5);
  mp.time_scaling_quiet_time_s = from_double<S>(0.5);
  mp.time_scaling.s_end = from_double<S>(2.0);
  // impedance reaction (both laws) and a two-phase sequence through the manager
  typename momenta::ImpedanceReaction<Robot, S>::Params ip;
  ip.stiffness = ip.inertia = V::Ones();
  momenta::ImpedanceReaction<Robot, S> impedance(ip);
  failures += impedance.engage(q, q, faults) != momenta::Status::kOk;
  failures += impedance.compute(q, q, q, command, faults) != momenta::Status::kOk;
  mp.impedance.stiffness = V::Ones();
  mp.portfolio.by_severity[2] = momenta::Strategy::kImpedance;
  mp.sequence.count = 2;
  mp.sequence.phases[0].strategy = momenta::Strategy::kImpedance;
  mp.sequence.phases[0].until = momenta::SequenceTransition::kResidualBelow;
  mp.sequence.phases[0].residual_below_Nm = from_double<S>(1.0);
  mp.sequence.phases[1].strategy = momenta::Strategy::kZeroGravity;
  momenta::ReactionManager<Robot, S> manager(mp);
  typename momenta::ReactionManager<Robot, S>::Inputs in;
  in.q = q;
  failures += manager.compute(in, dt, command, faults) != momenta::Status::kOk;
  failures += momenta::to_string(manager.state().strategy)[0] == '\0';
  return failures;
}

int exercise_all() {
  return exercise<momenta::robots::panda, double>() + exercise<momenta::robots::panda, float>() +
         exercise<momenta::robots::ur5, double>() + exercise<momenta::robots::ur5, float>() +
         exercise<momenta::robots::planar2r, double>() + exercise<momenta::robots::planar2r, float>();
}

}  // namespace momenta_reaction_check
