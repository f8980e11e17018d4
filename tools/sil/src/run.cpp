// momenta-sil — the per-cycle loop of a scenario (tests/sil/SCENARIO_FORMAT.md "Data flow").
//
// One control cycle k (t_k = k T, T = control_dt_s), in this order:
//   sensors.sample (platform/sil SensorModel: encoder noise + quantisation + delay, of the
//      plant state at t_k)
//   -> velocity estimate (reduced-order observer or numerical differentiation; fed with the
//      motor torque held over the interval just ended, ZOH)
//   -> momentum residual r (K_I, exact ZOH discretisation; seed "Momentum-based isolation")
//   -> collision detector (contact/collision thresholds, hysteresis, debounce)
//   -> isolation (last joint over its contact threshold; seed "Momentum-based isolation")
//   -> reaction (latched at the first detection: stop_hold, reflex τ = K_R r + g, zero_gravity)
//   -> controller command (trajectory at t_k; replaced by the reaction once engaged)
//   -> torque limits -> plant.set_command -> plant.advance(T) (integration_dt_s sub-steps).
// The trace row of cycle k holds the plant state at t_k, the command computed at t_k (held
// over [t_k, t_k+1)), the residuals and flags of t_k, and the contact force at t_k.
//
// Definitions used in summary.json:
//   t_contact_s: first plant sub-step time with a contact force > 0;
//   t_detect_s:  first control cycle at or after t_contact whose detector output is
//                `detected` (contact or collision level);  delay_ms = 1e3 (t_detect − t_contact);
//   contact episode: from t_contact of one contact until its force has been 0 for the
//                isolation window W = 5/K_I + 0.1 s (the residual decays below 1 %);
//   false positive: a rising edge of `detected` (after detector.ignore_before_s) outside
//                every episode window;
//   isolated link of an episode: the isolation rule (isolation.h) applied to the OR of the
//                detector's contact_joints masks over the episode window (as the seed's
//                comparison does), reported as the body's link name.
#include <momenta/sil_runner/run.h>
#include <momenta/sil_runner/closed_arch_loop.h>
#include <momenta/sil_runner/elastic.h>
#include <momenta/sil_runner/energy_phases_monitor.h>
#include <momenta/sil_runner/payload_id_monitor.h>
#include <momenta/sil_runner/suite_control.h>

#include <momenta/control/trajectory.h>
#include <momenta/detection/collision_detector.h>
#include <momenta/detection/isolation.h>
#include <momenta/estimation/numerical_differentiation.h>
#include <momenta/estimation/reduced_order_velocity_observer.h>
#include <momenta/residuals/momentum_residual.h>
#include <momenta/robots/panda.h>
#include <momenta/robots/planar2r.h>
#include <momenta/robots/ur5.h>

#include <Eigen/Dense>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>

#include <momenta/sil/plant.h>
#include <momenta/sil/sensors.h>

namespace momenta::sil_runner {
namespace {

constexpr double kPi = 3.14159265358979323846;

template <class Robot>
using Vec = typename Robot::template Vector<double>;

template <class Robot>
Vec<Robot> to_vec(const std::vector<double>& v) {
  Vec<Robot> out;
  for (int j = 0; j < Robot::kDof; ++j) out(j) = v[static_cast<std::size_t>(j)];
  return out;
}

// The joint reference (q_d, q̇_d, q̈_d) at time t, from the scenario's trajectory.
template <class Robot>
class Reference {
 public:
  using V = Vec<Robot>;
  using Jac = typename Robot::template Jacobian<double>;

  bool init(const TrajectorySpec& t, double control_dt_s, std::string& error) {
    spec_ = t;
    dt_ = control_dt_s;
    FaultWord faults;
    if (t.type == "joint_quintic") {
      if (quintic_.set(to_vec<Robot>(t.q0), to_vec<Robot>(t.q_goal), t.duration_s, &faults) != Status::kOk) {
        error = "trajectory: JointQuintic rejected the path (fault word " + std::to_string(faults.raw) + ")";
        return false;
      }
    } else if (t.type == "joint_waypoints") {
      waypoints_.reset(to_vec<Robot>(t.waypoints.front().q), &faults);
      for (std::size_t i = 1; i < t.waypoints.size(); ++i) {
        if (waypoints_.append(to_vec<Robot>(t.waypoints[i].q), t.waypoints[i].t_s - t.waypoints[i - 1].t_s, &faults) !=
            Status::kOk) {
          error = "trajectory.waypoints[" + std::to_string(i) + "]: JointWaypoints rejected it (capacity " +
                  std::to_string(kWaypointCapacity) + " segments; fault word " + std::to_string(faults.raw) + ")";
          return false;
        }
      }
    } else if (t.type == "cartesian_line") {
      // Resolved-rate tracking of the line: q̇_d = J⁺ (ẋ_d + K_ik e), 6-D (position and the
      // held orientation), damped least squares so a near-singular pose stays bounded.
      q_line_ = to_vec<Robot>(t.q0);
      typename Robot::template Pose<double> pose;
      Robot::tip_pose(q_line_, pose);
      const Eigen::Vector3d p0 = pose.p;
      const Eigen::Vector3d p1 = p0 + Eigen::Vector3d(t.displacement_m[0], t.displacement_m[1], t.displacement_m[2]);
      if (line_.set(p0, p1, pose.R, t.duration_s, &faults) != Status::kOk) {
        error = "trajectory: CartesianLine rejected the line";
        return false;
      }
      qd_line_.setZero();
    }
    return true;
  }

  // Called once per control cycle with increasing t.
  void eval(double t, V& q, V& qd, V& qdd) {
    FaultWord faults;
    const TrajectorySpec& s = spec_;
    if (s.type == "hold") {
      q = to_vec<Robot>(s.q0);
      qd.setZero();
      qdd.setZero();
    } else if (s.type == "joint_sinusoid") {
      for (int j = 0; j < Robot::kDof; ++j) {
        const auto u = static_cast<std::size_t>(j);
        const double w = 2.0 * kPi / s.period_s[u];
        const double a = w * t + s.phase_rad[u];
        q(j) = s.q0[u] + s.amplitude_rad[u] * std::sin(a);
        qd(j) = s.amplitude_rad[u] * w * std::cos(a);
        qdd(j) = -s.amplitude_rad[u] * w * w * std::sin(a);
      }
    } else if (s.type == "joint_quintic") {
      typename JointQuintic<Robot>::Sample p;
      quintic_.evaluate(t - s.t_start_s, p, faults);
      q = p.position;
      qd = p.d_ds;
      qdd = p.d2_ds2;
    } else if (s.type == "joint_waypoints") {
      typename JointWaypoints<Robot, double, kWaypointCapacity>::Sample p;
      waypoints_.evaluate(t - s.waypoints.front().t_s, p, faults);
      q = p.position;
      qd = p.d_ds;
      qdd = p.d2_ds2;
    } else {
      cartesian_step(t, q, qd, qdd);
    }
  }

  static constexpr int kWaypointCapacity = 32;

 private:
  void cartesian_step(double t, V& q, V& qd, V& qdd) {
    typename CartesianLine<Robot>::Sample x;
    FaultWord faults;
    line_.evaluate(t - spec_.t_start_s, x, faults);
    const bool moving = t >= spec_.t_start_s && t <= spec_.t_start_s + spec_.duration_s;
    typename Robot::template Pose<double> pose;
    Jac J;
    Robot::tip_pose_and_jacobian(q_line_, pose, J);
    Eigen::Matrix<double, 6, 1> v;
    const Eigen::Matrix3d Re = x.rotation * pose.R.transpose();
    const Eigen::AngleAxisd aa(Re);
    v.template head<3>() = (moving ? x.d_ds : Eigen::Vector3d::Zero()) + spec_.ik_gain_per_s * (x.position - pose.p);
    v.template tail<3>() = spec_.ik_gain_per_s * aa.angle() * aa.axis();
    const Eigen::Matrix<double, 6, 6> JJt = J * J.transpose() + 1e-6 * Eigen::Matrix<double, 6, 6>::Identity();
    const V qd_new = J.transpose() * JJt.ldlt().solve(v);
    q = q_line_;
    qdd = (qd_new - qd_line_) / dt_;
    if (first_) qdd.setZero();
    first_ = false;
    qd = qd_new;
    qd_line_ = qd_new;
    q_line_ += dt_ * qd_new;  // the reference for the next cycle
  }

  TrajectorySpec spec_;
  double dt_ = 1e-3;
  JointQuintic<Robot> quintic_;
  JointWaypoints<Robot, double, kWaypointCapacity> waypoints_;
  CartesianLine<Robot> line_;
  V q_line_ = V::Zero(), qd_line_ = V::Zero();
  bool first_ = true;
};

// The controllers and reactions are core's (suite_control.h: NominalController,
// ReactionPath, IntentClassifier).

// Plant options and contacts from the scenario (platform/sil: momenta::sil::Plant).
template <class Robot>
bool setup_plant(const Scenario& s, const Reference<Robot>& reference, sil::Plant<Robot>& plant, std::string& error) {
  using V = Vec<Robot>;
  typename sil::Plant<Robot>::Options o;
  o.integration_dt_s = s.plant.integration_dt_s;
  o.mass_scale = s.plant.mass_scale;
  o.friction = s.plant.friction;
  if (!s.plant.torque_limits) o.torque_limit_Nm.setZero();
  ElasticArm<Robot>::plant_options(s, o);  // elastic joints K, D, B (elastic.h)
  if (!plant.init(o, &error)) {
    error = "plant: " + error;
    return false;
  }
  for (std::size_t i = 0; i < s.contacts.size(); ++i) {
    const ContactSpec& c = s.contacts[i];
    const std::string where = "contacts[" + std::to_string(i) + "]";
    std::string why;
    int id = -1;
    const Eigen::Vector3d center(c.center[0], c.center[1], c.center[2]);
    const sil::Penalty penalty{c.stiffness_N_m, c.damping_Ns_m};
    if (c.type == "force") {
      sil::ScriptedForce f;
      f.link = c.link;
      f.point_in_body_m = Eigen::Vector3d(c.point_in_link[0], c.point_in_link[1], c.point_in_link[2]);
      f.direction_root = Eigen::Vector3d(c.direction[0], c.direction[1], c.direction[2]);
      if (c.direction_mode == "loading") {
        // The direction that loads joint `body` most from the point: the point's velocity
        // direction for that joint (Jacobian column), at the reference pose at t0.
        Reference<Robot> ahead = reference;
        V q_d, qd_d, qdd_d;
        for (long long k = 0; static_cast<double>(k) * s.control_dt_s <= c.profile.t0_s + 1e-12; ++k) {
          ahead.eval(static_cast<double>(k) * s.control_dt_s, q_d, qd_d, qdd_d);
        }
        // the point in body coordinates: link offset applied
        const auto& links = Robot::kLinks;
        Eigen::Vector3d p_body = f.point_in_body_m;
        for (const auto& l : links) {
          if (c.link == l.name) {
            Eigen::Matrix3d R;
            for (int a = 0; a < 3; ++a) {
              for (int b = 0; b < 3; ++b) R(a, b) = l.offset.R[a][b];
            }
            p_body = R * f.point_in_body_m + Eigen::Vector3d(l.offset.p[0], l.offset.p[1], l.offset.p[2]);
          }
        }
        typename Robot::template Jacobian<double> J;
        Robot::point_jacobian(c.body, p_body, q_d, J);
        const Eigen::Vector3d d = J.template block<3, 1>(0, c.body);
        if (!(d.norm() > 1e-9)) {
          error = where + ".direction_mode: 'loading' is undefined here: the point lies on the axis of joint " +
                  std::to_string(c.body + 1);
          return false;
        }
        f.direction_root = c.loading_sign * d.normalized();
      }
      const ProfileSpec& p = c.profile;
      f.profile.magnitude_N = p.peak_N;
      f.profile.start_s = p.t0_s;
      f.profile.duration_s = p.duration_s;
      f.profile.rise_s = p.rise_s;
      if (p.shape == "step") f.profile.kind = sil::ProfileKind::kStep;
      if (p.shape == "ramp") f.profile.kind = sil::ProfileKind::kRamp;
      if (p.shape == "pulse") f.profile.kind = sil::ProfileKind::kPulse;
      if (p.shape == "table") {
        f.profile.kind = sil::ProfileKind::kTable;
        for (const auto& pt : p.table) f.profile.table.emplace_back(pt[0], pt[1]);
      }
      id = plant.contacts().add_scripted_force(f, &why);
    } else if (c.type == "dummy_head" || c.type == "balloon") {
      id = ElasticArm<Robot>::add_contact(c, plant.contacts(), &why);
    } else if (c.shape == "sphere") {
      id = plant.contacts().add_sphere_obstacle(center, c.radius_m, penalty, &why);
    } else if (c.shape == "box") {
      const Eigen::Matrix3d R = (Eigen::AngleAxisd(c.rpy_rad[2], Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(c.rpy_rad[1], Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(c.rpy_rad[0], Eigen::Vector3d::UnitX()))
                                    .toRotationMatrix();
      id = plant.contacts().add_box_obstacle(
          center, R, Eigen::Vector3d(c.half_extents_m[0], c.half_extents_m[1], c.half_extents_m[2]), penalty, &why);
    } else {
      id = plant.contacts().add_plane_obstacle(center, Eigen::Vector3d(c.normal[0], c.normal[1], c.normal[2]), penalty,
                                               &why);
    }
    if (id != static_cast<int>(i)) {
      error = where + ": the plant rejected it: " + why;
      return false;
    }
  }
  return true;
}

template <class Robot>
std::vector<std::string> trace_columns() {
  std::vector<std::string> c = {"t_s"};
  const int n = Robot::kDof;
  auto add = [&](const char* prefix) {
    for (int j = 1; j <= n; ++j) c.push_back(prefix + std::to_string(j));
  };
  add("q");
  add("qd");
  add("qd_est");
  add("tau");
  add("r");
  add("th_contact");
  add("th_collision");
  c.insert(c.end(), {"detected", "level", "severity", "isolated_body", "reaction_active", "contact_active",
                     "contact_force_N", "strategy", "intentional", "task_error_m", "supervisor"});
  return c;
}

template <class Robot>
bool run_robot(const Scenario& s, TraceSink* trace, RunResult& out, std::string& error) {
  using V = Vec<Robot>;
  const auto wall_start = std::chrono::steady_clock::now();
  const double T = s.control_dt_s;
  const long long cycles = static_cast<long long>(std::llround(s.duration_s / T));

  Reference<Robot> reference;
  if (!reference.init(s.trajectory, T, error)) return false;
  V q_d, qd_d, qdd_d;
  reference.eval(0.0, q_d, qd_d, qdd_d);
  const V q0 = s.q_initial.empty() ? q_d : to_vec<Robot>(s.q_initial);
  const V qd0 = s.qd_initial.empty() ? qd_d : to_vec<Robot>(s.qd_initial);

  sil::Plant<Robot> plant;
  if (!setup_plant(s, reference, plant, error)) return false;
  // Phases + energy residual σ, closed architecture, payload (energy_phases.h, closed_arch.h,
  // payload_id.h); a closed architecture changes the plant's drive to its position loop.
  PhaseMonitor<Robot> phases;
  ClosedArchitecture<Robot> closed;
  PayloadIdentification<Robot> payload;
  if (!phases.init(s, error) || !closed.init(s, error) || !payload.init(s, error) ||
      !payload.add_to_plant(plant, error)) {
    return false;
  }
  if (closed.enabled()) {
    typename sil::Plant<Robot>::Options o = plant.options();
    closed.plant_options(o);
    if (!plant.init(o, &error)) {
      error = "plant: " + error;
      return false;
    }
  }
  plant.reset(q0, qd0);
  // Encoders (platform/sil SensorModel): Gaussian noise of encoder_noise_counts counts, then
  // quantisation to encoder_resolution_rad, delayed by delay_samples control cycles.
  sil::SensorModel<Robot> sensors;
  typename sil::SensorModel<Robot>::Options so;
  so.encoder_resolution_rad = s.sensors.encoder_resolution_rad;
  so.position_noise_std_rad =
      s.sensors.encoder_noise_counts * (s.sensors.encoder_resolution_rad > 0.0 ? s.sensors.encoder_resolution_rad : 1.0);
  so.delay_samples = s.sensors.delay_samples;
  so.seed = s.sensors.seed;
  so.joint_torque_noise_std_Nm = s.sensors.joint_torque_noise_Nm;
  closed.sensor_options(so);  // motor currents: k_t, noise, sign (closed_arch.h)
  if (!sensors.init(so, &error)) {
    error = "sensors: " + error;
    return false;
  }
  // Controller, reaction portfolio and intent classifier: core's product code (suite_control.h).
  suite::NominalController<Robot> controller;
  // closed architecture: no torque is ever sent; the drive's PD gains stand for the joint
  // gains the reaction manager validates (its commands are position references there)
  ControllerSpec nominal_spec = s.controller;
  if (closed.enabled()) nominal_spec.type = "pd_gravity";
  if (!controller.init(nominal_spec, s.trajectory, q0, error)) return false;
  suite::ReactionPath<Robot> reaction;
  reaction.set_position_controlled(closed.enabled());
  if (s.plant.elastic && s.controller.type == "elastic_pd") {
    reaction.set_elastic_joints(ElasticArm<Robot>::reaction_params(s, plant.options()));
  }
  if (!reaction.init(s.reaction, controller, s.duration_s, error)) return false;
  suite::IntentClassifier<Robot> intent;
  if (!intent.init(s.intent, s.detector, error)) return false;

  FaultWord faults;
  auto count = [&](Status st) { out.rejected_updates += st != Status::kOk ? 1 : 0; };

  // Velocity sources: the estimator under test feeds the residual; the controller has its
  // own ND + low-pass (a controller's velocity, not the one being evaluated).
  const bool use_observer = s.estimator.type == "observer";
  typename ReducedOrderVelocityObserver<Robot>::Params op;
  op.gain_per_s = s.estimator.gain_per_s;
  ReducedOrderVelocityObserver<Robot> observer(op);
  typename NumericalDifferentiation<Robot>::Params np;
  np.low_pass = s.estimator.low_pass;
  np.cutoff_rad_s = s.estimator.cutoff_rad_s;
  NumericalDifferentiation<Robot> nd(np);
  typename NumericalDifferentiation<Robot>::Params cp;
  cp.low_pass = true;
  cp.cutoff_rad_s = s.controller.velocity_filter_rad_s;
  NumericalDifferentiation<Robot> controller_velocity(cp);

  MomentumResidual<Robot> residual(MomentumResidual<Robot>::Params::uniform(s.detector.residual_gain_per_s));
  typename CollisionDetector<Robot>::Params dp;
  dp.cruising.contact = to_vec<Robot>(s.detector.contact_Nm);
  dp.cruising.collision = to_vec<Robot>(s.detector.collision_Nm);
  dp.cruising.sigma_contact = 1.0;  // σ unused (momentum only) but validated
  dp.cruising.sigma_collision = 2.0;
  dp.accelerating = dp.cruising;
  dp.hysteresis_ratio = s.detector.hysteresis_ratio;
  dp.debounce_on_samples = s.detector.debounce_on_samples;
  dp.debounce_off_samples = s.detector.debounce_off_samples;
  CollisionDetector<Robot> detector;
  FaultWord param_faults;
  if (detector.set_params(dp) != Status::kOk) {
    error = "detector: CollisionDetector rejected the thresholds (fault word " + std::to_string(param_faults.raw) + ")";
    return false;
  }

  sil::Measurement<Robot> meas = sensors.sample(plant);
  V q_m = meas.q;
  // elastic joints: motor-side controller and hold, r_EJ, metrics (elastic.h)
  ElasticArm<Robot> elastic;
  if (!elastic.init(s, plant.options(), qd0, meas, error)) return false;
  if (observer.reset(q_m, qd0, faults) != Status::kOk || nd.reset(q_m, qd0, faults) != Status::kOk ||
      controller_velocity.reset(q_m, qd0, faults) != Status::kOk) {
    error = "estimator: reset rejected (fault word " + std::to_string(faults.raw) + ")";
    return false;
  }

  if (trace != nullptr) {
    std::vector<std::string> columns = trace_columns<Robot>();
    elastic.add_columns(columns);
    phases.trace_columns(columns);
    closed.trace_columns(columns);
    trace->columns(columns);
  }
  std::vector<double> row;
  const int n = Robot::kDof;

  // Episode bookkeeping (header comment).
  const double window_s = 5.0 / s.detector.residual_gain_per_s + 0.1;
  struct Episode {
    ContactEvent event;
    std::uint32_t mask = 0;
    bool open = true;
    double last_force_s = 0.0;
  };
  std::vector<Episode> episodes;
  std::vector<std::uint32_t> episode_latches;  // per episode: manager event count at its detection
  std::vector<int> open_episode(s.contacts.size(), -1);

  V tau_prev = V::Zero();
  bool was_detected = false;
  bool reaction_active = false;
  Eigen::Vector3d tip_previous = Eigen::Vector3d::Zero();
  std::uint32_t last_flags = 0;
  for (long long k = 0; k <= cycles; ++k) {
    const double t = static_cast<double>(k) * T;
    // sensors
    if (k > 0) {
      meas = sensors.sample(plant);
      q_m = meas.q;
    }
    // velocity estimate
    if (k > 0) {
      count(use_observer ? observer.update(q_m, tau_prev, T, faults) : nd.update(q_m, T, faults));
      count(controller_velocity.update(q_m, T, faults));
    }
    const V& v = use_observer ? observer.velocity() : nd.velocity();
    // residual, detection, isolation
    // known torque: the identified payload after the model update (zero before; payload_id.h)
    const V known_tau = payload.known_torque(q_m, v, qdd_d);
    count(residual.update(q_m, v, tau_prev, known_tau, T, faults));
    count(phases.update_sigma(q_m, v, tau_prev, known_tau, T, faults));
    elastic.update_measurements(meas, q_m, v, k == 0, T, out.rejected_updates, faults);
    const V& r = elastic.elastic_residual() ? elastic.residual() : residual.residual();
    count(payload.update(t, q_m, v, r, faults));
    count(detector.update(r, MotionPhase::kCruising, faults));
    typename CollisionDetector<Robot>::Output d = detector.output();
    // closed architecture: the verdict comes from the motor currents (thresholds from the
    // desired motion of the previous cycle: the reference is evaluated below)
    count(closed.detect(meas.motor_current_A, q_d, qd_d, qdd_d, T, faults));
    closed.override_detection(d);
    const IsolationResult iso = CollisionIsolator<Robot>::isolate_from_mask(d.contact_joints);
    count(intent.update(q_m, meas.wrist_wrench, r, T, faults));
    double residual_ratio = 0.0;
    for (int j = 0; j < n; ++j) residual_ratio = std::max(residual_ratio, std::fabs(r(j)) / dp.cruising.contact(j));
    out.max_abs_residual_ratio = std::max(out.max_abs_residual_ratio, residual_ratio);

    // contact episodes: open at the first force > 0, close W after the force ended
    double force_now = 0.0;
    bool any_active = false;
    for (std::size_t c = 0; c < s.contacts.size(); ++c) {
      const sil::ContactReport& rep = plant.contacts().report(static_cast<int>(c));
      force_now += rep.force_N;
      any_active = any_active || rep.active;
      if (rep.active && open_episode[c] < 0) {
        Episode e;
        e.event.contact_index = static_cast<int>(c);
        e.event.true_link = Robot::kBodyLinkNames[static_cast<std::size_t>(rep.body)];
        e.event.t_contact_s = t;
        e.event.t_release_s = s.duration_s;
        open_episode[c] = static_cast<int>(episodes.size());
        episodes.push_back(e);
        episode_latches.push_back(~0u);
      }
      if (open_episode[c] >= 0) {
        Episode& e = episodes[static_cast<std::size_t>(open_episode[c])];
        e.event.peak_force_N = std::max(e.event.peak_force_N, rep.force_N);
        if (rep.active) {
          e.last_force_s = t;
          e.event.t_release_s = s.duration_s;
        } else if (e.event.t_release_s >= s.duration_s) {
          e.event.t_release_s = t;
        }
        if (!rep.active && t - e.last_force_s > window_s) {
          e.open = false;
          open_episode[c] = -1;
        }
      }
    }
    bool in_episode = false;
    for (Episode& e : episodes) {
      if (!e.open) continue;
      in_episode = true;
      e.mask |= d.contact_joints;
      if (d.detected && !e.event.detected) {
        e.event.detected = true;
        e.event.t_detect_s = t;
        e.event.delay_ms = 1e3 * (t - e.event.t_contact_s);
        e.event.classification = intent.intentional() ? "intentional" : "collision";
        e.event.reaction = "pending";  // filled after this cycle's reaction (below)
      }
    }
    const bool false_positive_onset = d.detected && !was_detected && !in_episode && t >= s.detector.ignore_before_s;
    if (false_positive_onset) ++out.false_positives;
    phases.record(t, T, d.detected, false_positive_onset, residual_ratio, plant.qd());
    was_detected = d.detected;

    // controller command, then the reaction manager (core ReactionManager: severity →
    // strategy, intentional → collaboration, latching/escalation/release). Flags before
    // detector.ignore_before_s do not reach it (estimator start-up).
    const bool use_s = reaction.uses_time_scaling();
    if (use_s) {
      // time scaling: the path at s, q̇_d = q′ṡ, q̈_d = q″ṡ² + q′s̈ (reaction/time_scaling.h)
      const TimeScaling<double>& ts = reaction.manager().time_scaling();
      reference.eval(ts.s(), q_d, qd_d, qdd_d);
      qdd_d = qdd_d * ts.s_dot() * ts.s_dot() + qd_d * ts.s_ddot();
      qd_d *= ts.s_dot();
    } else {
      reference.eval(t, q_d, qd_d, qdd_d);
    }
    typename suite::ReactionPath<Robot>::Manager::Inputs rin;
    rin.q = q_m;
    rin.qd = controller_velocity.velocity();
    rin.residual_Nm = r;
    rin.nominal.kind = Command<Robot>::kTorque;
    count(controller.compute(t, q_m, controller_velocity.velocity(), q_d, qd_d, qdd_d, rin.nominal.value, faults));
    closed.nominal(q_d, rin.nominal);  // closed architecture: the nominal command is q_d
    elastic.nominal(meas, q_d, rin.nominal, out.rejected_updates, faults);  // elastic_pd: motor torque
    rin.elastic = elastic.state(meas, r);
    const bool counted = t >= s.detector.ignore_before_s;
    rin.detected = counted && d.detected;
    rin.severity = counted ? d.severity : 0;
    rin.intentional_contact = intent.intentional();
    rin.isolated_link = iso.body;
    rin.task_torque_Nm = rin.nominal.value;
    rin.task_error_m = controller.task_error_m();
    Command<Robot> command;
    const Status reaction_status = reaction.compute(rin, T, t, command, faults);
    elastic.hold_on_motor_side(reaction.strategy(), meas, command, out.rejected_updates, faults);
    count(reaction_status == Status::kIllConditioned ? Status::kOk : reaction_status);
    // task preservation: the task controller drops its orientation spring in relax/abort
    controller.relax_orientation(reaction.strategy() == Strategy::kTaskPreserving &&
                                 reaction.supervisor() != TaskSupervisorState::kIdle);
    const V tau = command.value;  // kTorque (kBrake is emulated as a hold torque in ReactionPath)
    reaction_active = reaction.active();
    // closed architecture: the drive gets q_ref (PositionReference following the manager's
    // position command, frozen by kStopHold), never a torque
    V plant_command = tau;
    if (closed.enabled()) count(closed.to_drive(command, reaction_active, T, plant_command, faults));
    closed.observe(t, plant.qd(), reaction_active);
    // An episode's reaction: the strategy latched by the first manager event during the
    // episode from its detection on (an escalation counts), else the one already engaged.
    for (std::size_t i = 0; i < episodes.size(); ++i) {
      Episode& e = episodes[i];
      if (e.event.reaction == "pending") {
        e.event.reaction = to_string(reaction.strategy());
        episode_latches[i] = reaction.manager().state().event_count;
      } else if (e.open && e.event.detected && episode_latches[i] != ~0u &&
                 reaction.manager().state().event_count != episode_latches[i]) {
        e.event.reaction = to_string(reaction.strategy());
        episode_latches[i] = ~0u;  // settled
      }
    }
    if (reaction_active && controller.cartesian())
      out.max_task_error_m = std::max(out.max_task_error_m, controller.task_error_m());
    if (intent.enabled()) {
      // manual guidance: tip travel along the measured push direction while collaborating
      typename Robot::template Pose<double> tip;
      Robot::tip_pose(q_m, tip);
      const double f = meas.wrist_wrench.template head<3>().norm();
      if (reaction.strategy() == Strategy::kCollaboration && f > 1e-9 && k > 0)
        out.guided_displacement_m += (tip.p - tip_previous).dot(meas.wrist_wrench.template head<3>() / f);
      tip_previous = tip.p;
    }

    // trace
    const std::uint32_t flags = (d.detected ? 1u : 0u) | (reaction_active ? 2u : 0u) | (any_active ? 4u : 0u) |
                                (static_cast<std::uint32_t>(d.level) << 3);
    if (trace != nullptr && (k % s.output.trace_decimation == 0 || flags != last_flags || k == cycles)) {
      row.clear();
      row.push_back(t);
      for (int j = 0; j < n; ++j) row.push_back(plant.q()(j));
      for (int j = 0; j < n; ++j) row.push_back(plant.qd()(j));
      for (int j = 0; j < n; ++j) row.push_back(v(j));
      for (int j = 0; j < n; ++j) row.push_back(tau(j));
      for (int j = 0; j < n; ++j) row.push_back(r(j));
      for (int j = 0; j < n; ++j) row.push_back(dp.cruising.contact(j));
      for (int j = 0; j < n; ++j) row.push_back(dp.cruising.collision(j));
      row.push_back(d.detected ? 1.0 : 0.0);
      row.push_back(static_cast<double>(d.level));
      row.push_back(d.severity);
      row.push_back(iso.body >= 0 ? iso.body + 1 : 0);
      row.push_back(reaction_active ? 1.0 : 0.0);
      row.push_back(any_active ? 1.0 : 0.0);
      row.push_back(force_now);
      row.push_back(static_cast<double>(reaction.strategy()));  // reaction/strategies.h enum value
      row.push_back(intent.intentional() ? 1.0 : 0.0);
      row.push_back(controller.task_error_m());
      row.push_back(static_cast<double>(reaction.supervisor()));  // 0 idle, 1 relax, 2 abort
      elastic.add_row(row, plant);
      phases.trace_row(row);
      closed.trace_row(plant_command, meas.motor_current_A, row);
      trace->row(row);
    }
    last_flags = flags;
    elastic.observe(t, T, plant, force_now, r);
    if (k == cycles) break;

    // command -> plant
    plant.set_command(plant_command);
    plant.advance(T);
    // after the torque limits: what the motors produced; elastic joints: the measured τ_J
    // that drives the link (elastic.h link_torque), held over the interval
    tau_prev = elastic.link_torque(s, meas, plant.tau_motor());
  }

  // results
  out.cycles = cycles + 1;
  out.fault_word = faults.raw;
  out.reaction = reaction.first_strategy().empty() ? "none" : reaction.first_strategy();
  out.t_reaction_s = reaction.t_first_s();
  out.strategy_sequence = reaction.sequence();
  out.supervisor_sequence = reaction.supervisor_sequence();
  for (Episode& e : episodes) {
    const IsolationResult iso = CollisionIsolator<Robot>::isolate_from_mask(e.mask);
    e.event.isolated_link = iso.body >= 0 && e.event.detected ? iso.link_name : "none";
    e.event.false_isolation = e.event.detected && e.event.isolated_link != e.event.true_link;
    out.false_isolations += e.event.false_isolation ? 1 : 0;
    out.detected_events += e.event.detected ? 1 : 0;
    out.peak_contact_force_N = std::max(out.peak_contact_force_N, e.event.peak_force_N);
    out.events.push_back(e.event);
  }
  out.detected = out.detected_events > 0;
  if (!out.events.empty()) {
    const ContactEvent& first = out.events.front();
    out.t_contact_s = first.t_contact_s;
    out.true_link = first.true_link;
    out.isolated_link = first.isolated_link;
    for (const ContactEvent& e : out.events) {
      if (e.detected) {
        out.t_detect_s = e.t_detect_s;
        out.delay_ms = 1e3 * (e.t_detect_s - first.t_contact_s);
        break;
      }
    }
  }
  out.phases = phases.results();
  out.closed_arch = closed.result();
  out.payload = payload.result();
  out.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  elastic.finish(out);
  evaluate_expectations(s, out);
  // A diverged plant (non-finite state; the plant froze its last finite one) makes every
  // figure above meaningless: the run fails with that reason whatever the expectations say.
  if (plant.diverged()) {
    out.failure_reason = "plant diverged: its state became non-finite (inputs far beyond the physical range, or "
                         "plant.integration_dt_s too large for the stiffness); the results are not valid";
    out.passed = false;
  }
  return true;
}

std::string fmt(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

}  // namespace

void evaluate_expectations(const Scenario& s, RunResult& out) {
  const ExpectSpec& e = s.expect;
  std::vector<std::string>& f = out.failed_expectations;
  f.clear();
  if (e.detected && *e.detected != out.detected) {
    f.push_back(std::string("detected: expected ") + (*e.detected ? "true" : "false") + ", got " +
                (out.detected ? "true" : "false"));
  }
  if (e.isolated_link && *e.isolated_link != out.isolated_link) {
    f.push_back("isolated_link: expected " + *e.isolated_link + ", got " + out.isolated_link + " (true link " +
                out.true_link + ")");
  }
  if (e.max_delay_ms) {
    if (!out.detected) {
      f.push_back("max_delay_ms: expected a detection within " + fmt(*e.max_delay_ms) + " ms, nothing detected");
    } else if (out.delay_ms > *e.max_delay_ms) {
      f.push_back("max_delay_ms: expected <= " + fmt(*e.max_delay_ms) + " ms, got " + fmt(out.delay_ms) + " ms");
    }
  }
  if (e.max_false_positives && out.false_positives > *e.max_false_positives) {
    f.push_back("max_false_positives: expected <= " + std::to_string(*e.max_false_positives) + ", got " +
                std::to_string(out.false_positives));
  }
  if (e.max_false_isolations && out.false_isolations > *e.max_false_isolations) {
    f.push_back("max_false_isolations: expected <= " + std::to_string(*e.max_false_isolations) + ", got " +
                std::to_string(out.false_isolations));
  }
  if (e.min_false_isolations && out.false_isolations < *e.min_false_isolations) {
    f.push_back("min_false_isolations: expected >= " + std::to_string(*e.min_false_isolations) + ", got " +
                std::to_string(out.false_isolations));
  }
  if (e.min_detected_events && out.detected_events < *e.min_detected_events) {
    f.push_back("min_detected_events: expected >= " + std::to_string(*e.min_detected_events) + ", got " +
                std::to_string(out.detected_events) + " of " + std::to_string(out.events.size()));
  }
  if (e.min_peak_contact_force_N && out.peak_contact_force_N < *e.min_peak_contact_force_N) {
    f.push_back("min_peak_contact_force_N: expected >= " + fmt(*e.min_peak_contact_force_N) + " N, got " +
                fmt(out.peak_contact_force_N) + " N");
  }
  if (e.max_peak_contact_force_N && out.peak_contact_force_N > *e.max_peak_contact_force_N) {
    f.push_back("max_peak_contact_force_N: expected <= " + fmt(*e.max_peak_contact_force_N) + " N, got " +
                fmt(out.peak_contact_force_N) + " N");
  }
  if (e.reaction && *e.reaction != out.reaction) {
    f.push_back("reaction: expected " + *e.reaction + ", got " + out.reaction);
  }
  evaluate_suite_expectations(s, out, f);  // suite.cpp: per-event, sequences, task error
  elastic::evaluate(s, out, f);            // elastic.cpp: head acceleration, joint velocity, versus
  if (out.rejected_updates > 0) {
    f.push_back("core updates rejected: " + std::to_string(out.rejected_updates) + " (fault word 0x" + [&] {
      char b[16];
      std::snprintf(b, sizeof b, "%x", out.fault_word);
      return std::string(b);
    }() + ")");
  }
  evaluate_phase_expectations(e.phases, out.phases, f);              // energy_phases.h
  evaluate_closed_arch_expectations(e.closed_arch, out.closed_arch, f);  // closed_arch.h
  evaluate_payload_expectations(e.payload, out.payload, f);           // payload_id.h
  out.passed = f.empty();
}

bool run_scenario(const Scenario& s, TraceSink* trace, RunResult& out, std::string& error) {
  out = RunResult{};
  bool ran = false;
  if (s.robot == "panda") {
    ran = run_robot<robots::panda>(s, trace, out, error);
  } else if (s.robot == "ur5") {
    ran = run_robot<robots::ur5>(s, trace, out, error);
  } else if (s.robot == "planar2r") {
    ran = run_robot<robots::planar2r>(s, trace, out, error);
  } else {
    std::string names;
    for (const auto& r : known_robots()) names += (names.empty() ? "" : ", ") + r.name;
    error = "robot: unknown robot '" + s.robot + "' (known: " + names + ")";
    return false;
  }
  // expect.elastic.versus: the same scenario under another strategy, for the ratios (elastic.cpp)
  if (ran && s.expect.elastic.versus_reaction) {
    if (!elastic::run_versus(s, out, error)) return false;
    evaluate_expectations(s, out);
  }
  return ran;
}

}  // namespace momenta::sil_runner
