// Compile check: every control/ class instantiated for every shipped robot in double and
// float, built with the product flags plus the cross build's stricter warnings
// (-Wconversion -Wsign-conversion -Wdouble-promotion -Wold-style-cast, no exceptions/RTTI).
// It fails at compile time; the tests depend on it, so it is built with them.
#include <momenta/control/cartesian_impedance.h>
#include <momenta/control/joint_controllers.h>
#include <momenta/control/null_space.h>
#include <momenta/control/trajectory.h>
#include <momenta/robots/panda.h>
#include <momenta/robots/planar2r.h>
#include <momenta/robots/ur5.h>

namespace momenta_control_check {

template <class Robot, class S>
int exercise() {
  using V = typename Robot::template Vector<S>;
  using momenta::scalar::from_double;
  const V q = V::Constant(from_double<S>(0.1));
  const S dt = from_double<S>(0.001);
  momenta::FaultWord faults;
  int failures = 0;

  momenta::JointQuintic<Robot, S> quintic;
  failures += quintic.set(q, V(q * from_double<S>(2.0)), from_double<S>(1.0), &faults) != momenta::Status::kOk;
  typename momenta::JointQuintic<Robot, S>::Sample sample;
  failures += quintic.evaluate(from_double<S>(0.5), sample, faults) != momenta::Status::kOk;
  momenta::JointWaypoints<Robot, S, 4> waypoints;
  failures += waypoints.reset(q, &faults) != momenta::Status::kOk;
  failures += waypoints.append(V(-q), from_double<S>(1.0), &faults) != momenta::Status::kOk;
  failures += waypoints.evaluate(from_double<S>(0.5), sample, faults) != momenta::Status::kOk;
  V qd_d, qdd_d;
  momenta::scale_in_time(sample, from_double<S>(0.5), from_double<S>(0.1), qd_d, qdd_d);
  momenta::CartesianLine<Robot, S> line;
  using V3 = typename Robot::template Vector3<S>;
  failures += line.set(V3::Zero(), V3::Ones(), Eigen::Matrix<S, 3, 3>::Identity(), from_double<S>(1.0), &faults) !=
              momenta::Status::kOk;
  typename momenta::CartesianLine<Robot, S>::Sample line_sample;
  failures += line.evaluate(from_double<S>(0.5), line_sample, faults) != momenta::Status::kOk;

  const auto gains = momenta::JointGains<Robot, S>::uniform(from_double<S>(100.0), from_double<S>(10.0));
  V tau;
  momenta::JointPdGravity<Robot, S> pd(gains);
  failures += pd.compute(q, q, q, q, tau, faults) != momenta::Status::kOk;
  momenta::ComputedTorque<Robot, S> ct(gains);
  failures += ct.compute(q, q, q, q, q, tau, faults) != momenta::Status::kOk;
  typename momenta::ElasticJointPd<Robot, S>::Params ep;
  ep.gains = gains;
  ep.elastic = momenta::ElasticGravity<Robot, S>::Params::uniform(from_double<S>(1e4));
  momenta::ElasticJointPd<Robot, S> elastic_pd(ep);
  failures += elastic_pd.compute(q, q, q, tau, faults) != momenta::Status::kOk;
  momenta::PositionReference<Robot, S> reference(momenta::PositionReference<Robot, S>::Params::from_model());
  V q_ref;
  failures += reference.compute(q, dt, q_ref, faults) != momenta::Status::kOk;
  reference.freeze();

  auto ip = momenta::CartesianImpedance<Robot, S>::Params::uniform(from_double<S>(500.0), from_double<S>(50.0),
                                                                    from_double<S>(50.0), from_double<S>(5.0));
  ip.use_null_space_posture = true;
  ip.posture = q;
  ip.null_stiffness = V::Constant(from_double<S>(10.0));
  ip.null_damping = V::Constant(from_double<S>(1.0));
  ip.projection_damping = from_double<S>(0.01);
  momenta::CartesianImpedance<Robot, S> impedance(ip);
  failures += impedance.compute(q, q, V3::Zero(), Eigen::Matrix<S, 3, 3>::Identity(),
                                Robot::template Vector6<S>::Zero(), tau, faults) == momenta::Status::kInvalidInput;
  return failures;
}

int exercise_all() {
  return exercise<momenta::robots::panda, double>() + exercise<momenta::robots::panda, float>() +
         exercise<momenta::robots::ur5, double>() + exercise<momenta::robots::ur5, float>() +
         exercise<momenta::robots::planar2r, double>() + exercise<momenta::robots::planar2r, float>();
}

}  // namespace momenta_control_check
