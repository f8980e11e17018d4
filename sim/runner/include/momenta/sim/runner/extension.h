// momenta-sil — the scenario extensions behind one interface (run.cpp's loop calls them).
//
// An extension is an experiment that needs more than the rigid-arm loop: elastic joints
// (elastic.h), the energy residual and its phases (energy_phases_monitor.h), the payload
// identification (payload_id_monitor.h), a closed architecture (closed_arch_loop.h), the
// phase-dependent thresholds (phase_thresholds.h), the "methods" block (methods_monitor.h:
// contact force, industrial baselines, r/σ combinations, Theorem 1's observer gain). Variable-stiffness joints and the motor-side
// friction compensation (vsa.h) ride in the elastic extension: the stiffness estimate sets the
// elastic controller's K between two of its steps. Each is
// a ScenarioExtension: the loop calls every registered extension at each hook, in the
// registry's order (make_extensions below), and an extension the scenario does not use does
// nothing at its hooks. run_robot therefore has no "if (elastic)" branches; it reads the few
// facts an extension changes for it from the Cycle (residual or detection replaced) and the
// set-up answers (position_controlled, analytic_minimum).
//
// A new scenario kind: add an ExtensionKind, a class implementing the hooks it needs, and one
// line in make_extensions. Hook order inside one control cycle k (run.cpp header):
//   known_torque -> [pipeline step] -> after_pipeline -> [isolation, episodes, false positives]
//   -> after_detection -> [reference, controller] -> nominal -> [reaction manager]
//   -> adjust_command -> [tau, friction compensation] -> to_drive -> [trace] -> trace_row
//   -> observe -> [plant advance] -> link_torque.
#pragma once

#include <momenta/sim/runner/closed_arch_loop.h>
#include <momenta/sim/runner/elastic.h>
#include <momenta/sim/runner/energy_phases_monitor.h>
#include <momenta/sim/runner/episode_tracker.h>
#include <momenta/sim/runner/methods_monitor.h>
#include <momenta/sim/runner/payload_id_monitor.h>
#include <momenta/sim/runner/phase_thresholds.h>
#include <momenta/sim/runner/run.h>
#include <momenta/sim/runner/scenario.h>
#include <momenta/sim/runner/suite_control.h>
#include <momenta/sim/runner/vsa.h>

#include <momenta/detection/collision_detector.h>
#include <momenta/estimation/reduced_order_velocity_observer.h>
#include <momenta/sim/plant/plant.h>
#include <momenta/sim/plant/sensors.h>

#include <array>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace momenta::sil_runner {

enum class ExtensionKind { kElastic, kPhases, kPayload, kClosedArchitecture, kPhaseThresholds, kMethods };

// The per-cycle state the loop shares with the extensions (run.cpp owns it).
template <class Robot>
struct Cycle {
  using V = typename Robot::template Vector<double>;
  long long k = 0;
  double t = 0.0, T = 0.0;
  const sil::Plant<Robot>* plant = nullptr;
  sil::Measurement<Robot> meas;
  V q_m = V::Zero();         // measured position (after the CAN path, if any)
  V tau_fed = V::Zero();     // the torque fed to the residuals, held over the interval just ended
  V tau_m_prev = V::Zero();  // the motor torque held over the interval just ended
  V q_d = V::Zero(), qd_d = V::Zero(), qdd_d = V::Zero();  // reference (of the previous cycle until re-evaluated)
  V controller_velocity = V::Zero();
  V known_tau = V::Zero();   // known external torque fed with tau (identified payload)
  V v = V::Zero();           // the residual's velocity estimate
  // The residual and detection decided on: the pipeline's unless an extension replaced them
  // (r_EJ of elastic joints; the motor-current detection of a closed architecture).
  V r = V::Zero();
  typename CollisionDetector<Robot>::Output d;
  bool residual_replaced = false, detection_replaced = false;
  double sigma = 0.0;  // energy residual σ (0 when disabled)
  bool false_positive_onset = false;
  bool in_episode = false;  // a contact episode is open at t (episode_tracker.h)
  double residual_ratio = 0.0;
  Command<Robot> nominal, command;
  ElasticJointState<Robot> elastic_state;
  Strategy strategy = Strategy::kNone;
  bool reaction_active = false;
  V plant_command = V::Zero();
  double contact_force_N = 0.0;
  const std::vector<int>* open_episodes = nullptr;  // open contact episodes at t (episode_tracker.h)
  const ReducedOrderVelocityObserver<Robot>* observer = nullptr;  // the pipeline's (gain, switches)
  FaultWord* faults = nullptr;
  long long* rejected = nullptr;  // RunResult::rejected_updates
  void count(Status st) { *rejected += st != Status::kOk ? 1 : 0; }
};

template <class Robot>
class ScenarioExtension {
 public:
  using V = typename Robot::template Vector<double>;
  using PlantOptions = typename sil::Plant<Robot>::Options;
  using SensorOptions = typename sil::SensorModel<Robot>::Options;
  using Detector = CollisionDetector<Robot>;
  using ObserverParams = typename ReducedOrderVelocityObserver<Robot>::Params;
  using ReferenceSampler = std::function<void(double, V&, V&, V&)>;  // t -> q_d, q̇_d, q̈_d
  virtual ~ScenarioExtension() = default;

  // ---- set-up, in this order ----
  virtual bool init(const Scenario&, std::string&) { return true; }      // before the plant exists
  virtual void plant_options(const Scenario&, PlantOptions&) const {}    // before the plant's init
  virtual bool attach(sil::Plant<Robot>&, std::string&) { return true; }  // after the plant's init and contacts
  virtual void sensor_options(SensorOptions&) const {}
  virtual void controller_spec(ControllerSpec&) const {}                  // the nominal controller's spec
  virtual void configure_reaction(const Scenario&, const PlantOptions&, suite::ReactionPath<Robot>&) const {}
  // Before the pipeline's set_params (run.cpp setup_pipeline): the observer's parameters and
  // an offset added to the observer's initial estimate q̇(0) (zero unless an extension asks).
  virtual bool configure_observer(const Scenario&, const typename Detector::Params&, const ReferenceSampler&,
                                  ObserverParams&, V& /*qd0_offset*/, std::string&) {
    return true;
  }
  // After the first sample: the loop's first Cycle (k = 0 not yet run) and the detector's params.
  virtual bool on_start(const Scenario&, const PlantOptions&, const V& /*qd0*/, const Cycle<Robot>&,
                        const typename Detector::Params&, std::string&) {
    return true;
  }
  virtual void trace_columns(std::vector<std::string>&) const {}
  // false: the detection is not the momentum residual's first-order response, so the
  // analytic minimum delay / isolable link do not bound it (run.cpp header)
  virtual bool analytic_minimum() const { return true; }

  // ---- each control cycle, in this order ----
  virtual void known_torque(Cycle<Robot>&) const {}
  virtual void after_pipeline(Cycle<Robot>&) {}
  virtual void after_detection(Cycle<Robot>&) {}
  virtual void nominal(Cycle<Robot>&) {}
  virtual void adjust_command(Cycle<Robot>&) {}
  virtual void to_drive(Cycle<Robot>&) {}
  virtual void trace_row(const Cycle<Robot>&, std::vector<double>&) const {}
  virtual void observe(Cycle<Robot>&) {}
  virtual void link_torque(const Cycle<Robot>&, V& /*tau*/) const {}
  // contact episodes (episode_tracker.h listeners), inside EpisodeTracker::contacts()
  virtual void episode_opened(int /*episode*/, double /*t_contact_s*/) {}
  virtual void contact_sample(const EpisodeContactSample<Robot>&) {}

  // ---- after the run ----
  virtual void finish(RunResult&) {}
};

// ---- the extensions -------------------------------------------------------------

// Elastic joints (elastic.h ElasticArm): motor-side controller and hold, r_EJ with its own
// detector on the same thresholds, metrics. Always registered: on a rigid arm it only
// records the contact metrics and hands the (rigid) ElasticJointState to the reaction.
template <class Robot>
class ElasticExtension final : public ScenarioExtension<Robot> {
 public:
  using Base = ScenarioExtension<Robot>;
  using V = typename Base::V;
  void plant_options(const Scenario& s, typename Base::PlantOptions& o) const override {
    ElasticArm<Robot>::plant_options(s, o);
    VsaArm<Robot>::plant_options(s, o);  // variable-stiffness joints (vsa.h)
  }
  void configure_reaction(const Scenario& s, const typename Base::PlantOptions& o,
                          suite::ReactionPath<Robot>& reaction) const override {
    if (s.plant.elastic && s.controller.type == ControllerType::kElasticPd) {
      reaction.set_elastic_joints(ElasticArm<Robot>::reaction_params(s, o));
    }
  }
  bool on_start(const Scenario& s, const typename Base::PlantOptions& o, const V& qd0, const Cycle<Robot>& c,
                const typename Base::Detector::Params& dp, std::string& error) override {
    s_ = &s;
    if (detector_.set_params(dp) != Status::kOk) {
      error = "detector: CollisionDetector rejected the thresholds";  // unreachable: the pipeline accepted dp
      return false;
    }
    if (!arm_.init(s, o, qd0, c.meas, error)) return false;
    // residuals as estimators of a missing term: VSA stiffness, motor-side friction (vsa.h)
    return vsa_.init(s, o, c.meas, error);
  }
  void trace_columns(std::vector<std::string>& c) const override {
    arm_.add_columns(c);
    vsa_.add_columns(c);
  }
  void after_pipeline(Cycle<Robot>& c) override {
    arm_.update_measurements(c.meas, c.q_m, c.v, c.known_tau, c.k == 0, c.T, *c.rejected, *c.faults);
    vsa_.update(c.meas, c.tau_m_prev, c.k == 0, c.T, *c.rejected, *c.faults);  // tau_m held over (t - T, t]
    if (vsa_.controls_with_estimate() &&
        !arm_.set_controller_stiffness(vsa_.controller_stiffness(c.plant->options().stiffness_Nm_per_rad)))
      ++*c.rejected;
    if (!arm_.elastic_residual()) return;
    c.r = arm_.residual();
    c.residual_replaced = true;
    c.count(detector_.update(c.r, MotionPhase::kCruising, *c.faults));
    c.d = detector_.output();
  }
  void nominal(Cycle<Robot>& c) override {
    arm_.nominal(c.meas, c.q_d, c.nominal, *c.rejected, *c.faults);  // elastic_pd: motor torque
    c.elastic_state = arm_.state(c.meas, c.r);
  }
  void adjust_command(Cycle<Robot>& c) override {
    arm_.hold_on_motor_side(c.strategy, c.meas, c.command, *c.rejected, *c.faults);
  }
  // elastic: tau = tau_any - r_F on the motor side (vsa.h), before a closed architecture's drive
  void to_drive(Cycle<Robot>& c) override { vsa_.compensate(c.plant_command); }
  void trace_row(const Cycle<Robot>& c, std::vector<double>& row) const override {
    arm_.add_row(row, *c.plant);
    vsa_.add_row(row, *c.plant);
  }
  void observe(Cycle<Robot>& c) override {
    arm_.observe(c.t, c.T, *c.plant, c.contact_force_N, c.r);
    vsa_.observe(c.t, *c.plant, c.q_d);
  }
  // elastic joints: the measured τ_J that drives the link (elastic.h link_torque)
  void link_torque(const Cycle<Robot>& c, V& tau) const override { tau = arm_.link_torque(*s_, c.meas, tau); }
  void finish(RunResult& out) override {
    arm_.finish(out);
    vsa_.finish(out);
  }

 private:
  const Scenario* s_ = nullptr;
  ElasticArm<Robot> arm_;
  VsaArm<Robot> vsa_;
  CollisionDetector<Robot> detector_;
};

// Energy residual σ and the scenario's phases (energy_phases_monitor.h).
template <class Robot>
class PhasesExtension final : public ScenarioExtension<Robot> {
 public:
  bool init(const Scenario& s, std::string& error) override { return phases_.init(s, error); }
  void trace_columns(std::vector<std::string>& c) const override { phases_.trace_columns(c); }
  void after_pipeline(Cycle<Robot>& c) override {
    c.count(phases_.update_sigma(c.q_m, c.v, c.tau_fed, c.known_tau, c.T, *c.faults));
    c.sigma = phases_.sigma();
  }
  void after_detection(Cycle<Robot>& c) override {
    phases_.record(c.t, c.T, c.d.detected, c.false_positive_onset, c.residual_ratio, c.plant->qd());
  }
  void trace_row(const Cycle<Robot>&, std::vector<double>& row) const override { phases_.trace_row(row); }
  void finish(RunResult& out) override { out.phases = phases_.results(); }

 private:
  PhaseMonitor<Robot> phases_;
};

// Payload identification (payload_id_monitor.h): the truth's payload, the known torque
// after the model update, the identification on the residual decided on.
template <class Robot>
class PayloadExtension final : public ScenarioExtension<Robot> {
 public:
  bool init(const Scenario& s, std::string& error) override { return payload_.init(s, error); }
  bool attach(sil::Plant<Robot>& plant, std::string& error) override { return payload_.add_to_plant(plant, error); }
  // at the velocity the residual uses: ND's of this sample; the observer's of the previous
  // sample (the pipeline gives the observer tau + known, so known precedes this estimate)
  // identification.method "dynamic" (payload_dynamic_id.h): the implicit known torque from tau_fed
  void known_torque(Cycle<Robot>& c) const override {
    c.known_tau = payload_.known_torque(c.q_m, c.v, c.qdd_d, c.tau_fed);
  }
  void after_pipeline(Cycle<Robot>& c) override {
    c.count(payload_.update(c.t, c.q_m, c.v, c.r, *c.faults));
    payload_.observe_velocity(c.t, c.plant->qd(), c.v);  // velocity error windows (dynamic method)
  }
  void finish(RunResult& out) override { out.payload = payload_.result(); }

 private:
  PayloadIdentification<Robot> payload_;
};

// Closed architecture (closed_arch_loop.h): the drive's position loop, motor currents, the
// current-based detection in place of the residual's, q_ref out.
template <class Robot>
class ClosedArchitectureExtension final : public ScenarioExtension<Robot> {
 public:
  using Base = ScenarioExtension<Robot>;
  bool init(const Scenario& s, std::string& error) override { return closed_.init(s, error); }
  bool attach(sil::Plant<Robot>& plant, std::string& error) override {
    if (!closed_.enabled()) return true;
    typename Base::PlantOptions o = plant.options();
    closed_.plant_options(o);
    if (!plant.init(o, &error)) {
      error = "plant: " + error;
      return false;
    }
    return true;
  }
  void sensor_options(typename Base::SensorOptions& o) const override { closed_.sensor_options(o); }
  // no torque is ever sent; the drive's PD gains stand for the joint gains the reaction
  // manager validates (its commands are position references there)
  void controller_spec(ControllerSpec& c) const override {
    if (closed_.enabled()) c.type = ControllerType::kPdGravity;
  }
  void configure_reaction(const Scenario&, const typename Base::PlantOptions&,
                          suite::ReactionPath<Robot>& reaction) const override {
    reaction.set_position_controlled(closed_.enabled());
  }
  void trace_columns(std::vector<std::string>& c) const override { closed_.trace_columns(c); }
  bool analytic_minimum() const override { return !closed_.enabled(); }
  // the verdict comes from the motor currents (thresholds from the desired motion of the
  // previous cycle: the loop evaluates the reference later in the cycle)
  void after_pipeline(Cycle<Robot>& c) override {
    c.count(closed_.detect(c.meas.motor_current_A, c.q_d, c.qd_d, c.qdd_d, c.T, *c.faults));
    c.count(closed_.unknown_sign_update(c.t, c.q_m, c.controller_velocity, c.meas.motor_current_A, c.tau_m_prev,
                                        c.plant->tau_external(), c.T, *c.faults));
    closed_.override_detection(c.d);
    c.detection_replaced = c.detection_replaced || closed_.enabled();
  }
  void nominal(Cycle<Robot>& c) override { closed_.nominal(c.q_d, c.nominal); }  // the nominal command is q_d
  // the drive gets q_ref (PositionReference following the manager's position command, frozen
  // by kStopHold), never a torque
  void to_drive(Cycle<Robot>& c) override {
    if (closed_.enabled()) c.count(closed_.to_drive(c.command, c.reaction_active, c.T, c.plant_command, *c.faults));
    closed_.observe(c.t, c.plant->qd(), c.reaction_active);
  }
  void trace_row(const Cycle<Robot>& c, std::vector<double>& row) const override {
    closed_.trace_row(c.plant_command, c.meas.motor_current_A, row);
  }
  void finish(RunResult& out) override { out.closed_arch = closed_.result(); }

 private:
  ClosedArchitecture<Robot> closed_;
};

// Phase-dependent thresholds (phase_thresholds.h, detector.accelerating): on the rigid
// momentum residual, the accelerating set while the reference accelerates (phase from the
// previous cycle's q̈_d: the loop evaluates the reference later), replacing the pipeline's
// verdict; a shadow cruising-only detector counts the false positives the switch avoided.
// Registered after the extensions that replace the residual or the detection: it stands back
// when either did (r_EJ, motor currents).
template <class Robot>
class PhaseThresholdsExtension final : public ScenarioExtension<Robot> {
 public:
  using Base = ScenarioExtension<Robot>;
  using V = typename Base::V;
  bool on_start(const Scenario& s, const typename Base::PlantOptions&, const V&, const Cycle<Robot>& c,
                const typename Base::Detector::Params& dp, std::string& error) override {
    s_ = &s;
    return thresholds_.init(s.detector.accelerating, dp, c.T, error);
  }
  void after_pipeline(Cycle<Robot>& c) override {
    if (!thresholds_.enabled() || c.residual_replaced || c.detection_replaced) return;
    thresholds_.update(c.r, c.qdd_d, c.d, *c.faults, [&c](Status st) { c.count(st); }, result_);
    c.detection_replaced = true;  // the isolation follows the phased detector's contact joints
  }
  void after_detection(Cycle<Robot>& c) override {
    thresholds_.count_shadow(!c.in_episode && c.t >= s_->detector.ignore_before_s, result_);
  }
  void finish(RunResult& out) override { out.phase_thresholds = result_; }

 private:
  const Scenario* s_ = nullptr;
  PhaseThresholds<Robot> thresholds_;
  PhaseThresholdResult result_;
};

// The "methods" block (methods_monitor.h): contact-force identification at the scripted
// contacts' known points, the four industrial baselines and the r/σ combinations beside the
// momentum residual, Theorem 1's observer gain. Registered after the phases extension: the
// combinations read its σ.
template <class Robot>
class MethodsExtension final : public ScenarioExtension<Robot> {
 public:
  using Base = ScenarioExtension<Robot>;
  using V = typename Base::V;
  // the baselines' thresholds are multiples of the detector's contact thresholds
  bool configure_observer(const Scenario& s, const typename Base::Detector::Params& dp,
                          const typename Base::ReferenceSampler& reference, typename Base::ObserverParams& op,
                          V& qd0_offset, std::string& error) override {
    if (!methods_.init(s, dp.cruising.contact, error) || !methods_.configure_observer(s, reference, op, error))
      return false;
    qd0_offset += methods_.initial_observer_offset();  // q̂̇(0) = q̇(0) − e0
    return true;
  }
  void after_pipeline(Cycle<Robot>& c) override {
    methods_.observe_velocity(c.t, c.plant->qd(), c.v);
    if (c.observer != nullptr) methods_.observer_gain(c.observer->gain_per_s(), c.observer->switch_count());
  }
  // the torque held over the interval just ended and the previous cycle's reference that
  // produced it (the loop evaluates the reference later in the cycle)
  void after_detection(Cycle<Robot>& c) override {
    static const std::vector<int> kNone;
    methods_.update_baselines(c.t, c.q_m, c.v, c.tau_fed, c.q_d, c.qd_d, c.qdd_d, c.r, c.sigma, c.T,
                              c.open_episodes != nullptr ? *c.open_episodes : kNone, *c.rejected);
  }
  void episode_opened(int episode, double t_contact_s) override { methods_.episode_opened(episode, t_contact_s); }
  void contact_sample(const EpisodeContactSample<Robot>& x) override {
    methods_.contact_sample(x.contact, x.peak_force_N, *x.report, x.r_tared, x.q_m, x.q_true, x.momentum_residual,
                            x.t);
  }
  void finish(RunResult& out) override { out.methods = methods_.finish(out); }

 private:
  MethodsMonitor<Robot> methods_;
};

// The registry: every extension, keyed by kind, in the order the hooks are called.
template <class Robot>
class Extensions {
 public:
  static constexpr std::array<ExtensionKind, 6> kOrder = {{ExtensionKind::kElastic, ExtensionKind::kPhases,
                                                            ExtensionKind::kPayload, ExtensionKind::kClosedArchitecture,
                                                            ExtensionKind::kPhaseThresholds, ExtensionKind::kMethods}};

  Extensions() {
    for (const ExtensionKind kind : kOrder) all_.push_back(make(kind));
  }
  // for (auto& e : extensions) e->hook(...)
  auto begin() { return all_.begin(); }
  auto end() { return all_.end(); }
  auto begin() const { return all_.begin(); }
  auto end() const { return all_.end(); }

 private:
  static std::unique_ptr<ScenarioExtension<Robot>> make(ExtensionKind kind) {
    switch (kind) {
      case ExtensionKind::kElastic: return std::make_unique<ElasticExtension<Robot>>();
      case ExtensionKind::kPhases: return std::make_unique<PhasesExtension<Robot>>();
      case ExtensionKind::kPayload: return std::make_unique<PayloadExtension<Robot>>();
      case ExtensionKind::kClosedArchitecture: return std::make_unique<ClosedArchitectureExtension<Robot>>();
      case ExtensionKind::kPhaseThresholds: return std::make_unique<PhaseThresholdsExtension<Robot>>();
      case ExtensionKind::kMethods: return std::make_unique<MethodsExtension<Robot>>();
    }
    return nullptr;  // unreachable: every kind has a case
  }
  std::vector<std::unique_ptr<ScenarioExtension<Robot>>> all_;
};

}  // namespace momenta::sil_runner
