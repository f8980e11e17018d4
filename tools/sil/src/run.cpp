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
//      observer -> residual -> detector -> isolation is core's CollisionPipeline (one step()
//      per cycle; ND runs outside it and hands it the velocity); a sample it rejects is not
//      decided on (detector and isolation held) and is counted in rejected_updates. The
//      elastic-joint residual r_EJ (elastic.h) has its own detector on the same thresholds;
//      a closed architecture replaces the detection by the motor-current one (closed_arch.h).
//   -> reaction (latched at the first detection: stop_hold, reflex τ = K_R r + g, zero_gravity)
//   -> controller command (trajectory at t_k; replaced by the reaction once engaged)
//   -> torque limits -> plant.set_command -> plant.advance(T) (integration_dt_s sub-steps).
// The trace row of cycle k holds the plant state at t_k, the command computed at t_k (held
// over [t_k, t_k+1)), the residuals and flags of t_k, and the contact force at t_k.
//
// Definitions used in summary.json (tests/sil/SCENARIO_FORMAT.md "Per-event evidence"):
//   t_contact_s: first control sample t_k with a contact force > 0 (a force that starts
//                inside an interval is dated at the next sample);
//   contact episode: from t_contact of one contact until its force has been 0 for the
//                episode window 5/K_I + 0.1 s (the residual decays below 1 %);
//   t_detect_s:  per episode, the first sample inside it whose detector output is
//                `detected` (contact or collision level); delay_ms = 1e3 (t_detect − t_contact)
//                of THAT episode;
//   min_delay_ms: the analytic minimum of the episode. The ideal residual r* is the seed's
//                r' = K_I (τ_ext − r) on the plant's true τ_ext (plant.tau_external(), the
//                sum of J_Kᵀ F_K), discretised exactly at T like MomentumResidual:
//                r*_k = a r*_{k−1} + (1 − a) ū_k, a = exp(−K_I T), ū_k the mean of τ_ext over
//                (t_{k−1}, t_k] by the trapezoid of the samples, taken as 0 when no contact
//                was active at t_{k−1} (the force is dated from its first sample, as in delay).
//                k* = the first sample of the episode with |r*_j| ≥ γ_j (the detector's contact
//                thresholds) for some j; t_min_detect = (k* + debounce_on − 1) T (the detector
//                asserts at the debounce_on-th consecutive sample over a threshold);
//                min_delay = t_min_detect − t_contact; none (-1 / null) if r* never gets there;
//   isolation window: n_iso = max(1, round(1/(K_I T))) samples, one residual time constant
//                (a step of τ_K is at 63 % of its value in r by then; later, the reaction's own
//                motion enters r through model and estimation errors);
//   isolated_link: the isolation rule (isolation.h) on the OR of the detector's
//                contact_joints over [k_detect, k_detect + n_iso) — decided at detection, not
//                over the episode; isolated_link_at_detection: the detection sample alone
//                (what ReactionManager latches);
//   isolable_link: the same rule on the truth, |τ_ext,j(t_k)| ≥ γ_j, OR over
//                [k_min_detect, k_min_detect + n_iso) ("none" without an analytic detection):
//                the link physics lets an isolation name (a force through joint i's axis
//                gives τ_ext,i = 0: joint i cannot see it);
//   closed architecture: no min_delay and no isolable_link (the current detector's high-pass
//                and ampere thresholds are not the residual's first-order response);
//   false_isolation: detected and isolated_link ≠ isolable_link (≠ true_link when nothing is
//                isolable); false_isolation_vs_true_link / _vs_isolable_link: both comparisons;
//   false positive: a rising edge of `detected` (after detector.ignore_before_s) outside
//                every episode window.
// Top level: delay_ms / t_detect_s / min_delay_ms / isolated_link are the FIRST event's own
// (null when it was not detected); worst_delay_ms, median_delay_ms over the detected events.
#include <momenta/sil_runner/run.h>
#include <momenta/sil_runner/closed_arch_loop.h>
#include <momenta/sil_runner/elastic.h>
#include <momenta/sil_runner/energy_phases_monitor.h>
#include <momenta/sil_runner/isolable.h>
#include <momenta/sil_runner/payload_id_monitor.h>
#include <momenta/sil_runner/suite_control.h>

#include <momenta/control/trajectory.h>
#include <momenta/detection/collision_detector.h>
#include <momenta/detection/contact_point.h>
#include <momenta/detection/isolation.h>
#include <momenta/estimation/numerical_differentiation.h>
#include <momenta/pipeline/collision_pipeline.h>
#ifdef MOMENTA_SIL_EXTRA_ROBOT  // a runner built for a URDF robot, and only for it (robots.cpp, robot_variant.h)
#include MOMENTA_SIL_EXTRA_ROBOT_HEADER
#elif defined(MOMENTA_SIL_PLANAR2R_ONLY)
// The ASan + UBSan build's runner (tests/sanitize/README.md): the loop instantiated for
// planar2r alone, since each 7-DoF instantiation costs minutes of sanitizer compile time.
#include <momenta/robots/planar2r.h>
#else
#include <momenta/robots/panda.h>
#include <momenta/robots/planar2r.h>
#include <momenta/robots/ur5.h>
#endif

#include <Eigen/Dense>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <random>

#include <momenta/sil/plant.h>
#include <momenta/sil/sensors.h>
#include <momenta/sil_runner/can_path.h>

namespace momenta::sil_runner {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Isolation window (header comment): one residual time constant 1/K_I, in samples, at
// least the detection sample itself.
long long isolation_window_samples(double residual_gain_per_s, double T) {
  return std::max(1LL, static_cast<long long>(std::llround(1.0 / (residual_gain_per_s * T))));
}

// Figures over the events (run.h RunResult): the first event's own, and worst/median over
// the detected ones.
void summarise_events(RunResult& out) {
  out.detected = out.detected_events > 0;
  if (out.events.empty()) return;
  const ContactEvent& first = out.events.front();
  out.t_contact_s = first.t_contact_s;
  out.true_link = first.true_link;
  out.isolated_link = first.isolated_link;
  out.isolable_link = first.isolable_link;
  out.t_detect_s = first.t_detect_s;
  out.delay_ms = first.delay_ms;
  out.min_delay_ms = first.min_delay_ms;
  std::vector<double> delays;
  for (const ContactEvent& e : out.events) {
    if (!e.detected) continue;
    delays.push_back(e.delay_ms);
    if (e.min_delay_ms < 0.0) continue;
    const double over = e.delay_ms - e.min_delay_ms;
    out.worst_delay_over_min_ms = out.worst_delay_over_min_ms ? std::max(*out.worst_delay_over_min_ms, over) : over;
  }
  if (delays.empty()) return;
  std::sort(delays.begin(), delays.end());
  out.worst_delay_ms = delays.back();
  const std::size_t m = delays.size() / 2;
  out.median_delay_ms = delays.size() % 2 == 1 ? delays[m] : 0.5 * (delays[m - 1] + delays[m]);
}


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
  if (!s.plant.ideal) {
    // The truth (SCENARIO_FORMAT.md "plant.truth"): seeded per-link inertial errors (drawn by
    // the plant), motor torque constants drawn here from the same seed (another stream), ripple.
    const TruthSpec& t = s.plant.truth;
    constexpr int n = Robot::kDof;
    o.inertial_errors.seed = t.seed;
    o.inertial_errors.sigma_mass_rel = t.sigma_mass_rel;
    o.inertial_errors.sigma_com_m = t.sigma_com_m;
    o.inertial_errors.sigma_inertia_rel = t.sigma_inertia_rel;
    for (int i = 0; i < n; ++i) {
      const auto u = static_cast<std::size_t>(i);
      if (!t.mass_rel.empty()) o.inertial_errors.body[u].mass_rel = t.mass_rel[u];
      if (!t.com_offset_m.empty()) o.inertial_errors.body[u].com_offset_m = t.com_offset_m[u];
      if (!t.inertia_rel.empty()) o.inertial_errors.body[u].inertia_rel = t.inertia_rel[u];
    }
    std::mt19937_64 rng(t.seed ^ 0x6d6f746f72ULL);  // "motor": a stream apart from the plant's draws
    std::normal_distribution<double> kt(0.0, 1.0);
    std::uniform_real_distribution<double> phase(0.0, 2.0 * kPi);
    for (int i = 0; i < n; ++i) {
      const auto u = static_cast<std::size_t>(i);
      const double drawn = std::clamp(1.0 + t.sigma_torque_constant_rel * kt(rng), 0.5, 1.5);
      o.motor_errors.torque_constant_scale[u] = t.torque_constant_scale.empty() ? drawn : t.torque_constant_scale[u];
      o.motor_errors.ripple_amplitude[u] = t.ripple_amplitude;
      o.motor_errors.ripple_periods_per_rev[u] = t.ripple_periods_per_rev;
      o.motor_errors.ripple_phase_rad[u] = phase(rng);
    }
  }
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
    } else if (c.type == "human") {
      sil::HumanBody h;
      sil::body_region_from_name(c.region.c_str(), h.region);  // validated by the loader
      h.rest_position_m = center;
      h.radius_m = c.radius_m;
      h.clamped = c.clamped;
      h.mount_stiffness_N_per_m = c.mount_stiffness_N_m;
      h.mount_damping_Ns_per_m = c.mount_damping_Ns_m;
      h.tissue_damping_Ns_per_m = c.tissue_damping_Ns_m;
      h.contact_area_cm2 = c.contact_area_cm2;
      h.push = c.push;
      h.push_target_m = Eigen::Vector3d(c.push_target[0], c.push_target[1], c.push_target[2]);
      h.push_start_s = c.push_start_s;
      h.push_duration_s = c.push_duration_s;
      id = plant.contacts().add_human_body(h, &why);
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

// Per joint / per phase max |r_j| and max |sigma| of the counted samples (RunResult, run.h).
template <class V>
void record_block_maxima(const Scenario& s, double t, const V& r, double sigma, RunResult& out) {
  const auto n = static_cast<std::size_t>(r.size());
  out.max_abs_residual_Nm.resize(n, 0.0);
  out.phase_max_abs_residual_Nm.resize(s.phases.size(), std::vector<double>(n, 0.0));
  for (std::size_t j = 0; j < n; ++j) {
    const double a = std::fabs(r(static_cast<Eigen::Index>(j)));
    out.max_abs_residual_Nm[j] = std::max(out.max_abs_residual_Nm[j], a);
    for (std::size_t p = 0; p < s.phases.size(); ++p) {
      if (t >= s.phases[p].t_start_s && t < s.phases[p].t_end_s)
        out.phase_max_abs_residual_Nm[p][j] = std::max(out.phase_max_abs_residual_Nm[p][j], a);
    }
  }
  out.max_abs_sigma_W = std::max(out.max_abs_sigma_W, std::fabs(sigma));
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
  typename NumericalDifferentiation<Robot>::Params np;
  np.low_pass = s.estimator.low_pass;
  np.cutoff_rad_s = s.estimator.cutoff_rad_s;
  NumericalDifferentiation<Robot> nd(np);
  typename NumericalDifferentiation<Robot>::Params cp;
  cp.low_pass = true;
  cp.cutoff_rad_s = s.controller.velocity_filter_rad_s;
  NumericalDifferentiation<Robot> controller_velocity(cp);

  // Observer -> momentum residual -> detector -> isolator: core's CollisionPipeline
  // (pipeline/collision_pipeline.h), the same wiring as the controller node and the firmware,
  // on the scenario's parameters over the seed's defaults at T. Numerical differentiation stays
  // outside (step_with_velocity). Isolation significance = the contact thresholds: the same
  // answer as the isolation rule on the detector's contact_joints (isolation.h).
  typename CollisionDetector<Robot>::Params dp;
  dp.cruising.contact = to_vec<Robot>(s.detector.contact_Nm);
  dp.cruising.collision = to_vec<Robot>(s.detector.collision_Nm);
  dp.cruising.sigma_contact = 1.0;  // σ unused (momentum only) but validated
  dp.cruising.sigma_collision = 2.0;
  dp.accelerating = dp.cruising;
  dp.hysteresis_ratio = s.detector.hysteresis_ratio;
  dp.debounce_on_samples = s.detector.debounce_on_samples;
  dp.debounce_off_samples = s.detector.debounce_off_samples;
  using Pipeline = CollisionPipeline<Robot>;
  typename Pipeline::Params pp = default_params<Robot, double>(T);
  pp.observer.gain_per_s = s.estimator.gain_per_s;
  pp.residual = Pipeline::Residual::Params::uniform(s.detector.residual_gain_per_s);
  pp.detector = dp;
  pp.isolator.significance_threshold = dp.cruising.contact;
  pp.phase = MotionPhase::kCruising;
  Pipeline pipeline;
  FaultWord param_faults;
  if (pipeline.set_params(pp, param_faults) != Status::kOk) {
    error = "detector: CollisionPipeline rejected the estimator/residual/detector parameters (fault word " +
            std::to_string(param_faults.raw) + ")";
    return false;
  }
  pipeline.reset(qd0);  // the observer starts at the first sample with the initial velocity
  typename Pipeline::Output po;
  // Elastic-joint residual r_EJ (elastic.h): detected by its own detector on the same
  // thresholds; the pipeline's detector decides on the rigid momentum residual only.
  CollisionDetector<Robot> elastic_detector;
  if (elastic_detector.set_params(dp) != Status::kOk) {
    error = "detector: CollisionDetector rejected the thresholds";  // unreachable: the pipeline accepted dp
    return false;
  }

  sil::Measurement<Robot> meas = sensors.sample(plant);
  V q_m = meas.q;
  // sensors.through_can: q, the drive's q̇ and the held effort go through the catalogue's
  // drive frames (can_path.h); a refused sample is a rejected update and the last accepted
  // one stays (no clipping). The first sample anchors the estimators, so it goes too.
  CanSensorPath<Robot::kDof> can_path(s.sensors.through_can == "classic" ? CanPathMode::kClassic
                                      : s.sensors.through_can == "fd"    ? CanPathMode::kFd
                                                                         : CanPathMode::kOff);
  V tau_fed = V::Zero();
  auto through_can = [&](const V& q_true, const V& qd_true, const V& tau_true, double t_s) {
    if (!can_path.enabled()) {
      q_m = q_true;
      tau_fed = tau_true;
      return;
    }
    V q = q_true, qd = qd_true, tau = tau_true;
    std::string why;
    if (can_path.pass(q, qd, tau, t_s, why)) {
      q_m = q;
      tau_fed = tau;
    } else {
      ++out.rejected_updates;
      ++out.can_rejected_samples;
      faults.set(fault::kSensorRange);
      if (out.can_first_rejection.empty()) out.can_first_rejection = why + " (first at t = " + std::to_string(t_s) + " s)";
    }
    out.can_frames = can_path.frames();
  };
  through_can(meas.q, meas.qd, V::Zero(), 0.0);
  // elastic joints: motor-side controller and hold, r_EJ, metrics (elastic.h)
  ElasticArm<Robot> elastic;
  if (!elastic.init(s, plant.options(), qd0, meas, error)) return false;
  if (nd.reset(q_m, qd0, faults) != Status::kOk || controller_velocity.reset(q_m, qd0, faults) != Status::kOk) {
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
  // Isolation window: n_iso samples from the detection sample (header comment).
  const long long n_iso = isolation_window_samples(s.detector.residual_gain_per_s, T);
  struct Episode {
    ContactEvent event;
    long long k_detect = -1;      // detection sample of the detector
    long long k_min_detect = -1;  // analytic detection sample (ideal residual + debounce)
    std::uint32_t mask = 0;       // detector contact masks, OR over [k_detect, k_detect + n_iso)
    std::uint32_t mask_at_detection = 0;
    std::uint32_t truth_mask = 0;  // |tau_ext,j| >= threshold_j, OR over [k_min_detect, k_min_detect + n_iso)
    sil::BodyRegionMonitor iso;    // human body region contacts only
    bool open = true;
    double last_force_s = 0.0;
    V r_before = V::Zero();  // residual of the cycle before the contact (the tare)
  };
  // The ideal residual on the plant's true external torque (header comment "analytic
  // minimum delay"): exact ZOH of r' = K_I (tau_ext - r) at T, a = exp(-K_I T), the input of
  // each interval its trapezoidal mean, an interval that ends at a contact's first sample empty.
  // Closed architecture: the verdict comes from high-passed motor currents with thresholds in
  // A (closed_arch.h), not from the residual, so these figures would not bound it: none.
  const bool analytic = !closed.enabled();
  const double a_ideal = std::exp(-s.detector.residual_gain_per_s * T);
  const V threshold = dp.cruising.contact;
  V r_ideal = V::Zero(), tau_ext_prev = V::Zero();
  bool contact_prev = false;
  auto over_mask = [&](const V& x) { return over_threshold_mask<Robot::kDof>(x, threshold); };
  std::vector<Episode> episodes;
  std::vector<std::uint32_t> episode_latches;  // per episode: manager event count at its detection
  std::vector<int> open_episode(s.contacts.size(), -1);

  // Model-less friction compensation (seed, "Other uses of residuals": with joint torque
  // sensors the residual of the motor side, B thetadd + tau_J = tau + tau_F, gives
  // r_F' = K_F (tau_F - r_F), and tau = tau_any - r_F). Rigid joints (checked by the loader):
  // no separate motor momentum, so tau_F = tau_J - tau_m, the measured joint torque minus what
  // the drive commanded over the interval (it then also absorbs torque-constant errors and
  // ripple); discretised exactly at T: r_F,k = a r_F,k-1 + (1 - a) (tau_J,k - tau_m,k-1),
  // a = exp(-K_F T).
  const double K_F = s.controller.friction_compensation_gain_per_s;
  const double a_F = K_F > 0.0 ? std::exp(-K_F * T) : 1.0;
  V r_F = V::Zero(), tau_m_prev = V::Zero();

  // Contact point on the isolated link (core detection/contact_point.h), momentum residual
  // only (rigid joints, not the closed architecture: there r is not J_pᵀ F).
  ContactPointEstimator<Robot> contact_point;
  V r_previous_cycle = V::Zero();
  auto estimate_contact_point = [&](ContactEvent& ev, const sil::ContactReport& rep, const V& r_tared, int body,
                                    bool momentum_residual, double t_s) {
    ev.contact_point_t_s = t_s;
    ev.contact_point_error_m = -1.0;
    if (!momentum_residual) {
      ev.contact_point_outcome = "not_momentum_residual";
      return;
    }
    FaultWord own;  // its refusals are reported in the event, not in the run's fault word
    contact_point.estimate(r_tared, body, q_m, own);
    const ContactPointOutcome o = contact_point.result().outcome;
    static constexpr const char* kNames[] = {"ok", "chain_too_short", "ill_conditioned", "no_force",
                                             "no_geometry", "misses_geometry", "invalid_input"};
    ev.contact_point_outcome = kNames[static_cast<int>(o)];
    if (o != ContactPointOutcome::kOk) return;
    if (body != rep.body) {
      ev.contact_point_outcome = "other_link";
      return;
    }
    // the true point in the true body frame (plant's kinematics at its true q)
    typename Robot::template BodyPoses<double> poses;
    Robot::forward_kinematics(plant.q(), poses);
    const auto& pose = poses[static_cast<std::size_t>(rep.body)];
    const Eigen::Vector3d truth = pose.R.transpose() * (rep.point_root_m - pose.p);
    ev.contact_point_error_m = (contact_point.result().point_in_body - truth).norm();
  };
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
      through_can(meas.q, meas.qd, tau_prev, t);
      if (K_F > 0.0) r_F = a_F * r_F + (1.0 - a_F) * (meas.tau_joint - tau_m_prev);
    }
    // velocity estimate, residual, detection, isolation (the pipeline; the first sample
    // k = 0 starts the observer and anchors the residual at r = 0)
    // known torque: the identified payload after the model update (zero before; payload_id.h),
    // at the velocity the residual uses: ND's of this sample; the observer's of the previous
    // sample (the pipeline gives the observer tau + known, so known precedes this estimate)
    if (k > 0) {
      if (!use_observer) count(nd.update(q_m, T, faults));
      count(controller_velocity.update(q_m, T, faults));
    }
    const V known_tau = payload.known_torque(q_m, use_observer ? pipeline.velocity() : nd.velocity(), qdd_d, tau_fed);
    count(use_observer ? pipeline.step(q_m, tau_fed, known_tau, po, faults)
                       : pipeline.step_with_velocity(q_m, nd.velocity(), tau_fed, known_tau, po, faults));
    const V& v = pipeline.velocity();
    count(phases.update_sigma(q_m, v, tau_fed, known_tau, T, faults));
    elastic.update_measurements(meas, q_m, v, known_tau, k == 0, T, out.rejected_updates, faults);
    const bool rigid = !elastic.elastic_residual();
    const V& r = rigid ? pipeline.residual() : elastic.residual();
    count(payload.update(t, q_m, v, r, faults));
    payload.observe_velocity(t, plant.qd(), v);
    if (!rigid) count(elastic_detector.update(r, MotionPhase::kCruising, faults));
    typename CollisionDetector<Robot>::Output d = rigid ? pipeline.detection() : elastic_detector.output();
    // closed architecture: the verdict comes from the motor currents (thresholds from the
    // desired motion of the previous cycle: the reference is evaluated below)
    count(closed.detect(meas.motor_current_A, q_d, qd_d, qdd_d, T, faults));
    count(closed.unknown_sign_update(t, q_m, controller_velocity.velocity(), meas.motor_current_A, tau_m_prev,
                                     plant.tau_external(), T, faults));
    closed.override_detection(d);
    // the pipeline's isolation when its detection stands (= the rule on d.contact_joints),
    // else the rule on the detection that replaced it (r_EJ, motor currents)
    const IsolationResult iso = rigid && !closed.enabled() ? pipeline.isolation()
                                                           : CollisionIsolator<Robot>::isolate_from_mask(d.contact_joints);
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
        e.r_before = r_previous_cycle;
        if (rep.body_region >= 0) {
          const auto region = static_cast<sil::BodyRegion>(rep.body_region);
          e.event.body_region = sil::body_region_data(region).name;
          e.iso.reset(region, s.contacts[c].contact_area_cm2);
        }
        open_episode[c] = static_cast<int>(episodes.size());
        episodes.push_back(e);
        episode_latches.push_back(~0u);
      }
      if (open_episode[c] >= 0) {
        Episode& e = episodes[static_cast<std::size_t>(open_episode[c])];
        e.event.peak_force_N = std::max(e.event.peak_force_N, rep.force_N);
        if (!e.event.body_region.empty()) {
          e.iso.sample(t, rep.force_N);
          e.event.iso = e.iso.verdict();
          e.event.peak_pressure_N_per_cm2 = std::max(e.event.peak_pressure_N_per_cm2, rep.pressure_N_per_cm2);
        }
        if (rep.active && e.event.detected && rep.force_N >= e.event.peak_force_N)
          estimate_contact_point(e.event, rep, V(r - e.r_before), iso.body, rigid && !closed.enabled(), t);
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
    r_previous_cycle = r;
    // the ideal residual at t_k (its input: the true tau_ext over (t_{k-1}, t_k])
    const V tau_ext = plant.tau_external();
    if (k > 0) {
      const V u = contact_prev ? V(0.5 * (tau_ext_prev + tau_ext)) : V(V::Zero());
      r_ideal = a_ideal * r_ideal + (1.0 - a_ideal) * u;
    }
    tau_ext_prev = tau_ext;
    contact_prev = any_active;
    const bool ideal_over = over_mask(r_ideal) != 0u;
    const std::uint32_t truth_over = over_mask(tau_ext);
    bool in_episode = false;
    for (Episode& e : episodes) {
      if (e.open) {
        in_episode = true;
        if (d.detected && !e.event.detected) {
          e.event.detected = true;
          e.event.t_detect_s = t;
          e.event.delay_ms = 1e3 * (t - e.event.t_contact_s);
          e.k_detect = k;
          e.mask_at_detection = d.contact_joints;
          e.event.classification = intent.intentional() ? "intentional" : "collision";
          e.event.reaction = "pending";  // filled after this cycle's reaction (below)
        }
        if (analytic && ideal_over && e.k_min_detect < 0) {
          // first sample over a threshold, then debounce_on - 1 more samples over it
          e.k_min_detect = k + (s.detector.debounce_on_samples - 1);
          e.event.t_min_detect_s = static_cast<double>(e.k_min_detect) * T;
          e.event.min_delay_ms = 1e3 * (e.event.t_min_detect_s - e.event.t_contact_s);
        }
      }
      if (e.k_detect >= 0 && k < e.k_detect + n_iso) e.mask |= d.contact_joints;
      if (e.k_min_detect >= 0 && k >= e.k_min_detect && k < e.k_min_detect + n_iso) e.truth_mask |= truth_over;
    }
    const bool false_positive_onset = d.detected && !was_detected && !in_episode && t >= s.detector.ignore_before_s;
    if (false_positive_onset) ++out.false_positives;
    if (t >= s.detector.ignore_before_s) {  // block maxima and collision-free time (run.h)
      record_block_maxima(s, t, r, phases.sigma(), out);
      if (!in_episode && k < cycles) out.collision_free_s += T;
    }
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
    if (K_F > 0.0) plant_command -= r_F;  // tau = tau_any - r_F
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
    tau_m_prev = plant.tau_motor();
  }

  // results
  out.cycles = cycles + 1;
  out.fault_word = faults.raw;
  out.reaction = reaction.first_strategy().empty() ? "none" : reaction.first_strategy();
  out.t_reaction_s = reaction.t_first_s();
  out.strategy_sequence = reaction.sequence();
  out.supervisor_sequence = reaction.supervisor_sequence();
  auto link_of = [](std::uint32_t mask) { return link_of_mask<Robot>(mask); };
  for (Episode& e : episodes) {
    ContactEvent& ev = e.event;
    ev.isolated_link = ev.detected ? link_of(e.mask) : "none";
    ev.isolated_link_at_detection = ev.detected ? link_of(e.mask_at_detection) : "none";
    ev.isolable_link = e.k_min_detect >= 0 ? link_of(e.truth_mask) : "none";
    ev.false_isolation_vs_true_link = ev.detected && ev.isolated_link != ev.true_link;
    ev.false_isolation_vs_isolable_link =
        ev.detected && ev.isolable_link != "none" && ev.isolated_link != ev.isolable_link;
    ev.false_isolation = ev.isolable_link != "none" ? ev.false_isolation_vs_isolable_link : ev.false_isolation_vs_true_link;
    out.false_isolations += ev.false_isolation ? 1 : 0;
    out.false_isolations_vs_true_link += ev.false_isolation_vs_true_link ? 1 : 0;
    out.detected_events += ev.detected ? 1 : 0;
    out.peak_contact_force_N = std::max(out.peak_contact_force_N, ev.peak_force_N);
    out.events.push_back(ev);
  }
  summarise_events(out);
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

// expect.events (SCENARIO_FORMAT.md "Per-event expectations"). Two kinds of failure per
// event: `physics` (the expectation contradicts the analytic figures: it can never be right,
// known_miss or not) and `code` (the run did not meet it; with known_miss these become
// known misses, and a known miss that no longer misses is a failure).
void evaluate_event_expectations(const std::vector<EventExpect>& expected, RunResult& out, std::vector<std::string>& f) {
  if (expected.empty()) return;
  if (expected.size() != out.events.size()) {
    f.push_back("events: expected " + std::to_string(expected.size()) + " contact events, got " +
                std::to_string(out.events.size()));
  }
  for (std::size_t i = 0; i < expected.size() && i < out.events.size(); ++i) {
    const EventExpect& x = expected[i];
    const ContactEvent& ev = out.events[i];
    const std::string at = "events[" + std::to_string(i) + "].";
    const std::string links =
        " (isolated " + ev.isolated_link + ", isolable " + ev.isolable_link + ", true " + ev.true_link + ")";
    std::vector<std::string> physics, code;
    if (x.detected) {
      if (*x.detected && ev.min_delay_ms < 0.0) {
        physics.push_back(at + "detected: expected true, which is physically impossible: the ideal residual of the true "
                               "tau_ext never reaches a contact threshold in this episode");
      } else if (*x.detected != ev.detected) {
        code.push_back(at + "detected: expected " + (*x.detected ? "true" : "false") + ", got " +
                       (ev.detected ? "true (delay " + fmt(ev.delay_ms) + " ms)" : "false"));
      }
    }
    if (x.isolated_link) {
      const std::string& want = *x.isolated_link;
      if (want == "isolable") {
        if (ev.isolable_link == "none") {
          physics.push_back(at + "isolated_link: expected the isolable link, but none is isolable (no analytic detection)");
        } else if (ev.isolated_link != ev.isolable_link) {
          code.push_back(at + "isolated_link: expected the isolable link " + ev.isolable_link + ", got " + ev.isolated_link + links);
        }
      } else if (want != "none") {
        const std::string name = want == "true_link" ? ev.true_link : want;
        if (ev.isolable_link != name) {
          physics.push_back(at + "isolated_link: expected " + name + ", which is not physically isolable here: the isolable "
                                 "link is " + ev.isolable_link + links);
        } else if (ev.isolated_link != name) {
          code.push_back(at + "isolated_link: expected " + name + ", got " + ev.isolated_link + links);
        }
      } else if (ev.isolated_link != "none") {
        code.push_back(at + "isolated_link: expected none, got " + ev.isolated_link + links);
      }
    }
    if (x.false_isolation && *x.false_isolation != ev.false_isolation) {
      code.push_back(at + "false_isolation: expected " + (*x.false_isolation ? "true" : "false") + ", got " +
                     (ev.false_isolation ? "true" : "false") + links);
    }
    if (x.max_delay_ms) {
      if (ev.min_delay_ms > *x.max_delay_ms) {
        physics.push_back(at + "max_delay_ms: expected <= " + fmt(*x.max_delay_ms) + " ms, below the analytic minimum delay " +
                          fmt(ev.min_delay_ms) + " ms: physically impossible");
      } else if (!ev.detected) {
        code.push_back(at + "max_delay_ms: expected a detection within " + fmt(*x.max_delay_ms) + " ms, nothing detected");
      } else if (ev.delay_ms > *x.max_delay_ms) {
        code.push_back(at + "max_delay_ms: expected <= " + fmt(*x.max_delay_ms) + " ms, got " + fmt(ev.delay_ms) + " ms");
      }
    }
    if (x.max_delay_over_min_ms) {
      if (ev.min_delay_ms < 0.0) {
        physics.push_back(at + "max_delay_over_min_ms: no analytic minimum delay (the ideal residual never reaches a threshold)");
      } else if (!ev.detected) {
        code.push_back(at + "max_delay_over_min_ms: expected a detection within " + fmt(*x.max_delay_over_min_ms) +
                       " ms of the minimum " + fmt(ev.min_delay_ms) + " ms, nothing detected");
      } else if (ev.delay_ms - ev.min_delay_ms > *x.max_delay_over_min_ms) {
        code.push_back(at + "max_delay_over_min_ms: expected <= " + fmt(*x.max_delay_over_min_ms) + " ms, got " +
                       fmt(ev.delay_ms - ev.min_delay_ms) + " ms (delay " + fmt(ev.delay_ms) + " ms, minimum " +
                       fmt(ev.min_delay_ms) + " ms)");
      }
    }
    if (x.max_contact_point_error_m) {
      if (ev.contact_point_error_m < 0.0) {
        // too few joints up to the link, or a link without geometry: no code can estimate it
        const bool impossible = ev.contact_point_outcome == "chain_too_short" || ev.contact_point_outcome == "no_geometry";
        (impossible ? physics : code)
            .push_back(at + "max_contact_point_error_m: expected a contact point estimate, got none (" +
                       ev.contact_point_outcome + ")");
      } else if (ev.contact_point_error_m > *x.max_contact_point_error_m) {
        code.push_back(at + "max_contact_point_error_m: expected <= " + fmt(1e3 * *x.max_contact_point_error_m) +
                       " mm, got " + fmt(1e3 * ev.contact_point_error_m) + " mm");
      }
    }
    if (x.within_iso_limits) {
      if (ev.body_region.empty()) {
        physics.push_back(at + "within_iso_limits: the contact is not a human body region (type human)");
      } else if (*x.within_iso_limits != ev.iso.within_limits) {
        const sil::BodyRegionVerdict& v = ev.iso;
        code.push_back(at + "within_iso_limits: expected " + (*x.within_iso_limits ? "true" : "false") + ", got " +
                       (v.within_limits ? "true" : "false") + " (" + ev.body_region + ": transient " +
                       fmt(v.peak_force_transient_N) + " N / limit " + fmt(v.limit_force_transient_N) + " N, " +
                       fmt(v.peak_pressure_transient_N_per_cm2) + " / " + fmt(v.limit_pressure_transient_N_per_cm2) +
                       " N/cm^2; quasi-static " + fmt(v.peak_force_quasi_static_N) + " N / " +
                       fmt(v.limit_force_quasi_static_N) + " N, " + fmt(v.peak_pressure_quasi_static_N_per_cm2) + " / " +
                       fmt(v.limit_pressure_quasi_static_N_per_cm2) + " N/cm^2)");
      }
    }
    f.insert(f.end(), physics.begin(), physics.end());
    if (x.known_miss.empty()) {
      f.insert(f.end(), code.begin(), code.end());
    } else if (code.empty() && physics.empty()) {
      f.push_back(at + "known_miss: every expectation of the event held, so it is no longer a miss: remove known_miss ('" +
                  x.known_miss + "')");
    } else {
      for (const std::string& c : code) out.known_misses.push_back("known miss (" + x.known_miss + "): " + c);
    }
  }
}

}  // namespace

void evaluate_expectations(const Scenario& s, RunResult& out) {
  const ExpectSpec& e = s.expect;
  std::vector<std::string>& f = out.failed_expectations;
  f.clear();
  out.known_misses.clear();
  if (e.detected && *e.detected != out.detected) {
    f.push_back(std::string("detected: expected ") + (*e.detected ? "true" : "false") + ", got " +
                (out.detected ? "true" : "false"));
  }
  if (e.isolated_link) {
    // the first event's isolation; a named link must also be the physically isolable one
    if (*e.isolated_link != "none" && out.isolable_link != "none" && out.isolable_link != *e.isolated_link) {
      f.push_back("isolated_link: expected " + *e.isolated_link + ", which is not physically isolable for the first event: " +
                  "the isolable link is " + out.isolable_link + " (true link " + out.true_link + ")");
    } else if (*e.isolated_link != out.isolated_link) {
      f.push_back("isolated_link: expected " + *e.isolated_link + ", got " + out.isolated_link + " (true link " +
                  out.true_link + ", isolable link " + out.isolable_link + ")");
    }
  }
  if (e.max_delay_ms) {
    if (!out.detected) {
      f.push_back("max_delay_ms: expected a detection within " + fmt(*e.max_delay_ms) + " ms, nothing detected");
    } else if (out.worst_delay_ms > *e.max_delay_ms) {
      f.push_back("max_delay_ms: expected <= " + fmt(*e.max_delay_ms) + " ms, got " + fmt(out.worst_delay_ms) +
                  " ms (worst of " + std::to_string(out.detected_events) + " detected events)");
    }
  }
  evaluate_event_expectations(e.events, out, f);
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
  if (out.can_rejected_samples > 0) {
    f.push_back("sensors.through_can: " + out.can_first_rejection + "; " + std::to_string(out.can_rejected_samples) +
                " samples refused by the CAN codec");
  }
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
#ifdef MOMENTA_SIL_EXTRA_ROBOT
  if (!s.robot_description.urdf.empty() && s.robot == robots::MOMENTA_SIL_EXTRA_ROBOT::kName) {
    ran = run_robot<robots::MOMENTA_SIL_EXTRA_ROBOT>(s, trace, out, error);
  } else {
#elif defined(MOMENTA_SIL_PLANAR2R_ONLY)
  if (s.robot == "planar2r") {
    ran = run_robot<robots::planar2r>(s, trace, out, error);
  } else {
#else
  if (s.robot == "panda") {
    ran = run_robot<robots::panda>(s, trace, out, error);
  } else if (s.robot == "ur5") {
    ran = run_robot<robots::ur5>(s, trace, out, error);
  } else if (s.robot == "planar2r") {
    ran = run_robot<robots::planar2r>(s, trace, out, error);
  } else {
#endif
    std::string names;
#ifdef MOMENTA_SIL_PLANAR2R_ONLY
    names = "planar2r only, in the sanitizer build's runner";
#else
    for (const auto& r : known_robots()) names += (names.empty() ? "" : ", ") + r.name;
#endif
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
