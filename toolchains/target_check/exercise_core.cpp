// Target check for core/: the per-cycle classes of core/include/momenta, instantiated for
// the default robot in the target's scalar (MOMENTA_SCALAR: double on cortex-m7, float on
// cortex-m4f) and run as one cycle of the pipeline the controller will run:
//   CollisionPipeline (velocity observer -> momentum residual -> detection -> isolation,
//   with its default_params), the other residuals, detectors and identification on its
//   velocity and residual -> reaction -> control.
// Inputs come from volatile objects and results go to one, so nothing folds away; the
// build proves core/ compiles with product flags, links, and pulls in no heap
// (check_elf.cmake) and, on cortex-m4f, no software double arithmetic.
#include MOMENTA_ROBOT_HEADER

#include <momenta/detection/collision_detector.h>
#include <momenta/detection/contact_wrench.h>
#include <momenta/detection/current_signal_detector.h>
#include <momenta/detection/industrial_baselines.h>
#include <momenta/detection/isolation.h>
#include <momenta/detection/wrist_ft_fusion.h>
#include <momenta/estimation/numerical_differentiation.h>
#include <momenta/estimation/reduced_order_velocity_observer.h>
#include <momenta/identification/payload.h>
#include <momenta/pipeline/collision_pipeline.h>
#include <momenta/residuals/residuals.h>
#include <momenta/control/cartesian_impedance.h>
#include <momenta/control/joint_controllers.h>
#include <momenta/reaction/reaction_manager.h>
#include <momenta/reaction/task_preservation.h>

namespace {

using Robot = momenta::robots::MOMENTA_ROBOT;
using S = MOMENTA_SCALAR;
using V = Robot::Vector<S>;
constexpr int N = Robot::kDof;

volatile S g_input[3 * N + 1];
volatile S g_sink;
volatile int g_sink_int;

V read(int offset) {
  V v;
  for (int i = 0; i < N; ++i) v(i) = g_input[offset + i];
  return v;
}
void sink(const V& v) {
  for (int i = 0; i < N; ++i) g_sink = v(i);
}

__attribute__((noinline)) int one_cycle() {
  const V q = read(0), tau = read(N), tau_j = read(2 * N);
  const S dt = g_input[3 * N];
  momenta::FaultWord faults;
  int bad = 0;

  // The collision pipeline: the initial sample, then one cycle.
  momenta::CollisionPipeline<Robot, S> pipeline;
  typename momenta::CollisionPipeline<Robot, S>::Output out;
  bad += pipeline.set_params(momenta::default_params<Robot, S>(dt), &faults) != momenta::Status::kOk;
  bad += pipeline.step(q, tau, out, faults) != momenta::Status::kOk;
  bad += pipeline.step(q, tau, out, faults) != momenta::Status::kOk;
  const V qd = pipeline.velocity();
  const V& r_momentum = pipeline.residual();
  momenta::NumericalDifferentiation<Robot, S> nd;
  bad += nd.reset(q, q, faults) != momenta::Status::kOk;
  bad += nd.update(q, q, dt, faults) != momenta::Status::kOk;

  const S k_i = momenta::scalar::from_double<S>(25.0);
  momenta::EnergyResidual<Robot, S> energy(momenta::EnergyResidual<Robot, S>::Params::uniform(
      k_i, momenta::scalar::from_double<S>(0.1), momenta::EnergyForm::kTotalEnergy));
  bad += energy.update(q, qd, tau, dt, faults) != momenta::Status::kOk;
  momenta::ElasticJointResidual<Robot, S> elastic(momenta::ElasticJointResidual<Robot, S>::Params::uniform(k_i));
  bad += elastic.update(q, qd, tau_j, dt, faults) != momenta::Status::kOk;
  momenta::FrictionResidual<Robot, S> friction(momenta::FrictionResidual<Robot, S>::Params::uniform(k_i, q));
  bad += friction.update(q, qd, tau, tau_j, dt, faults) != momenta::Status::kOk;
  V compensated;
  momenta::compensate_friction(friction, tau, compensated);
  sink(compensated);

  typename momenta::TorqueVariationDetector<Robot, S>::Params tp;
  tp.threshold = tau_j;
  momenta::TorqueVariationDetector<Robot, S> variation(tp);
  bad += variation.update(tau, faults) != momenta::Status::kOk;

  // Identification: contact force at a point on the tip body, payload from static samples.
  const Eigen::Matrix<S, 3, 1> point(momenta::scalar::from_double<S>(0.05), momenta::scalar::from_double<S>(0.03),
                                     momenta::scalar::from_double<S>(0.04));
  momenta::ContactWrenchEstimator<Robot, S, momenta::ContactModel::kForce> wrench;
  const momenta::Status ws = wrench.estimate(r_momentum, Robot::kTipBody, point, q, faults);
  bad += ws != momenta::Status::kOk && ws != momenta::Status::kIllConditioned;
  momenta::PayloadEstimator<Robot, S> payload;
  bad += payload.add_static_sample(q, V::Zero(), r_momentum, faults) != momenta::Status::kOk;
  g_sink_int = static_cast<int>(payload.estimate(faults));
  momenta::PayloadCompensation<Robot, S> compensation;
  compensation.set(momenta::scalar::from_double<S>(1.2), point, Robot::kTipBody, faults);
  V payload_tau;
  compensation.known_torque(q, payload_tau);
  sink(payload_tau);

  // Closed architectures and wrist F/T.
  typename momenta::CurrentSignalDetector<Robot, S>::Params cp;
  cp.high_pass_cutoff_rad_s.setConstant(momenta::scalar::from_double<S>(30.0));
  cp.low_pass_cutoff_rad_s.setConstant(momenta::scalar::from_double<S>(2.0));
  cp.collision_base_A.setConstant(momenta::scalar::from_double<S>(0.5));
  cp.contact_base_A.setConstant(momenta::scalar::from_double<S>(0.3));
  cp.max_current_A.setConstant(momenta::scalar::from_double<S>(10.0));
  momenta::CurrentSignalDetector<Robot, S> currents(cp);
  bad += currents.update(tau, tau_j, q, qd, dt, faults) != momenta::Status::kOk;
  typename momenta::WristFtFusion<Robot, S>::Params wp;
  wp.residual_threshold_Nm.setConstant(momenta::scalar::from_double<S>(2.0));
  wp.force_threshold_N = momenta::scalar::from_double<S>(3.0);
  wp.moment_threshold_Nm = momenta::scalar::from_double<S>(1.0);
  wp.max_force_N = momenta::scalar::from_double<S>(100.0);
  wp.max_moment_Nm = momenta::scalar::from_double<S>(10.0);
  momenta::WristFtFusion<Robot, S> fusion(wp);
  bad += fusion.update(q, Robot::Vector6<S>::Zero(), dt, faults) != momenta::Status::kOk;
  bad += fusion.classify(r_momentum, faults) != momenta::Status::kOk;

  // Control and reaction: the nominal controller, then the reaction manager's command.
  using Gains = momenta::JointGains<Robot, S>;
  const Gains gains = Gains::uniform(momenta::scalar::from_double<S>(100.0), momenta::scalar::from_double<S>(20.0));
  V tau_nominal;
  momenta::JointPdGravity<Robot, S> pd(gains);
  bad += pd.compute(q, qd, tau_j, V::Zero(), tau_nominal, faults) != momenta::Status::kOk;
  sink(tau_nominal);
  momenta::ComputedTorque<Robot, S> computed(gains);
  bad += computed.compute(q, qd, tau_j, V::Zero(), V::Zero(), tau_nominal, faults) != momenta::Status::kOk;
  sink(tau_nominal);
  momenta::CartesianImpedance<Robot, S> impedance(momenta::CartesianImpedance<Robot, S>::Params::uniform(
      momenta::scalar::from_double<S>(500.0), momenta::scalar::from_double<S>(50.0),
      momenta::scalar::from_double<S>(40.0), momenta::scalar::from_double<S>(4.0)));
  typename Robot::Pose<S> tip;
  Robot::tip_pose(q, tip);
  V tau_impedance;
  const momenta::Status is = impedance.compute(q, qd, tip.p, tip.R, Robot::Vector6<S>::Zero(), tau_impedance, faults);
  bad += is != momenta::Status::kOk && is != momenta::Status::kIllConditioned;
  sink(tau_impedance);

  using Manager = momenta::ReactionManager<Robot, S>;
  typename Manager::Params mp;
  mp.portfolio.by_severity = {{momenta::Strategy::kNone, momenta::Strategy::kReflex, momenta::Strategy::kReflex,
                               momenta::Strategy::kStopHold, momenta::Strategy::kStopHold}};
  mp.reflex_gain.setConstant(momenta::scalar::from_double<S>(1.0));
  mp.hold_gains = gains;
  Manager manager(mp);
  typename Manager::Inputs in;
  in.q = q;
  in.qd = qd;
  in.residual_Nm = r_momentum;
  in.nominal.kind = Manager::CommandType::kTorque;
  in.nominal.value = tau_nominal;
  in.detected = pipeline.detection().detected;
  in.severity = pipeline.detection().severity;
  in.isolated_link = pipeline.isolation().body;
  typename Manager::CommandType command;
  bad += manager.compute(in, dt, command, faults) != momenta::Status::kOk;
  sink(command.value);
  g_sink_int = static_cast<int>(command.kind);

  momenta::TaskPreservingReflex<Robot, S> task(typename momenta::TaskPreservingReflex<Robot, S>::Params{});
  typename Manager::CommandType task_command;
  const momenta::Status ts = task.compute(q, r_momentum, tau_nominal, S(0), task_command, faults);
  bad += ts != momenta::Status::kOk && ts != momenta::Status::kIllConditioned;
  sink(task_command.value);

  sink(r_momentum);
  g_sink = energy.residual();
  g_sink_int = static_cast<int>(faults.raw);
  return bad;
}

}  // namespace

int main() { return one_cycle() > 1000 ? 1 : 0; }
