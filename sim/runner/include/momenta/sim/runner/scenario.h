// momenta-sil — a scenario as plain data (tests/sil/SCENARIO_FORMAT.md is the file format).
//
// load_scenario() reads a JSON file (comments allowed), validates every key against the
// format and against the named robot (joint count, link names, limits) and fills a
// Scenario. Nothing runs and nothing is written before it has succeeded: a bad file gives
// one line per problem, "FILE: key.path: reason".
//
// Host tool: the standard library is used freely (vectors, strings, exceptions inside the
// JSON parser, which are caught here).
#pragma once

#include <momenta/sim/runner/closed_arch.h>
#include <momenta/sim/runner/elastic_spec.h>
#include <momenta/sim/runner/energy_phases.h>
#include <momenta/sim/runner/methods.h>
#include <momenta/sim/runner/payload_id.h>
#include <momenta/sim/runner/phase_thresholds.h>
#include <momenta/sim/runner/reaction_checks.h>
#include <momenta/sim/runner/scenario_enums.h>
#include <momenta/sim/runner/vsa_spec.h>

#include <momenta/reaction/strategies.h>

#include <array>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace momenta::sil_runner {

using Vec3 = std::array<double, 3>;

// What the loader needs to know about a robot (filled from a generated model, robots.h).
struct RobotInfo {
  std::string name;
  int dof = 0;
  std::vector<std::string> joint_names;
  std::vector<std::string> body_link_names;  // link of each moving body (isolation reports these)
  // Every URDF link that moves with a body: name, body, offset (link frame in body frame).
  struct Link {
    std::string name;
    int body = -1;
    double R[3][3];
    double p[3];
  };
  std::vector<Link> links;
  std::vector<double> position_lower, position_upper, velocity_limit, effort_limit;
  std::vector<bool> has_position_limits;
};

// The truth the plant integrates where it differs from the controller's model
// (tests/sil/SCENARIO_FORMAT.md "plant.truth"; sim/plant rigid_body_model.h, plant.h).
// Defaults = the realistic mismatch every scenario runs with unless plant.ideal is true.
// The sigmas are stated assumptions of this project for an identified arm model (not
// measured on a robot): per-link mass 3 %, CoM 3 mm per axis, principal inertia 10 %, motor
// torque constant 2 %, torque ripple 0.5 % of the torque at 6 periods per motor revolution.
struct TruthSpec {
  unsigned long long seed = 1;
  double sigma_mass_rel = 0.03, sigma_com_m = 0.003, sigma_inertia_rel = 0.10;
  // explicit per-link errors on top of the draws (empty: none); one entry per chain body
  std::vector<double> mass_rel;
  std::vector<std::array<double, 3>> com_offset_m, inertia_rel;
  double sigma_torque_constant_rel = 0.02;
  std::vector<double> torque_constant_scale;  // explicit per joint (empty: drawn)
  double ripple_amplitude = 0.005, ripple_periods_per_rev = 6.0;
};

struct PlantSpec {
  double integration_dt_s = 0.0;  // 0: = control_dt_s / 4
  // ideal: the plant is the controller's model (no friction, no parameter or motor errors):
  // for analytic checks only; the demo table marks such scenarios "ideal".
  bool ideal = false;
  TruthSpec truth;
  double mass_scale = 1.0;        // on top of the truth: all masses and inertias x mass_scale
  bool friction = true;           // the drive friction of the robot config (kDrive) as the truth; off when ideal
  bool torque_limits = true;      // motor torque clipped to kDrive torque_limit_Nm
  // Elastic joints (plant.h: link M q'' + c + g = tau_J + tau_ext, motor B theta'' + tau_J =
  // tau_m - tau_F, tau_J = K (theta - q) + D (theta' - q')); K and B are required then.
  bool elastic = false;
  std::vector<double> stiffness_Nm_per_rad, damping_Nms_per_rad, motor_inertia_kgm2;
  double friction_scale = 1.0;    // the robot config's friction (fv, fc, fs) times this
};

struct SensorSpec {
  double encoder_resolution_rad = 0.0;  // 0: ideal positions
  double encoder_noise_counts = 0.0;    // Gaussian, sigma in counts (in rad when resolution is 0)
  int delay_samples = 0;                // measurement delay in control cycles
  unsigned seed = 1;
  double joint_torque_noise_Nm = 0.0;   // Gaussian sigma of the joint torque sensors (tau_J)
  CanBus through_can = CanBus::kOff;    // off | classic | fd: q, qd, effort through the
                                        // catalogue's drive frames (can_path.h)
};

struct WaypointSpec {
  double t_s = 0.0;
  std::vector<double> q;
};

struct TrajectorySpec {
  TrajectoryType type = TrajectoryType::kHold;
  std::vector<double> q0;                         // hold / joint_sinusoid / quintic start / line start
  std::vector<double> amplitude_rad, period_s, phase_rad;  // joint_sinusoid
  std::vector<double> q_goal;                      // joint_quintic
  double t_start_s = 0.0, duration_s = 1.0;        // joint_quintic, cartesian_line
  std::vector<WaypointSpec> waypoints;             // joint_waypoints (quintic blends between)
  Vec3 displacement_m{{0.0, 0.0, 0.0}};            // cartesian_line: tip displacement, root frame
  double ik_gain_per_s = 50.0;                     // cartesian_line: resolved-rate correction
};

struct ControllerSpec {
  // position_loop: a closed architecture (kp, kd are the drive's; closed_arch.h)
  ControllerType type = ControllerType::kPdGravity;
  std::vector<double> kp, kd;   // per joint (pd_gravity: Nm/rad, Nms/rad; computed_torque: 1/s^2, 1/s)
  double bandwidth_rad_s = 0.0, damping_ratio = 1.0;  // decentralised: Kp = m w^2, Kd = 2 zeta m w
  double velocity_filter_rad_s = 150.0;  // controller's own velocity: ND + low-pass
  // elastic_pd only: the gravity handling (elastic.h): model (g(q_d) feedforward, default) |
  // quasi_static (ḡ(θ), elastic_gravity.h) | exact (De Luca & Flacco, elastic_gravity_cancellation.h)
  ElasticGravityLaw elastic_gravity = ElasticGravityLaw::kModel;
  // Model-less friction compensation (seed, "Other uses of residuals"): K_F [1/s] of the
  // friction residual r_F on the measured joint torques; 0 = off. Rigid torque-controlled
  // plants (run.cpp, τ_F = τ_J − τ_m) and elastic_pd arms (vsa.h, the motor-side r_F).
  double friction_compensation_gain_per_s = 0.0;
  // cartesian_impedance (control/cartesian_impedance.h; suite_control.h)
  double stiffness_lin_N_m = 0.0, stiffness_rot_Nm_rad = 0.0;
  double damping_lin_Ns_m = 0.0, damping_rot_Nms_rad = 0.0;
  double null_stiffness_Nm_rad = 0.0, null_damping_Nms_rad = 0.0;  // posture = start posture
};

struct ProfileSpec {
  ProfileShape shape = ProfileShape::kStep;
  double t0_s = 0.0;          // start
  double peak_N = 0.0;        // magnitude (step, pulse, ramp end value)
  double rise_s = 0.0;        // ramp: 0 -> peak_N over rise_s
  double duration_s = 0.0;    // pulse: length (> 0); step/ramp: end after duration_s (0 = never)
  std::vector<std::array<double, 2>> table;  // (t_s, N), piecewise linear, end values held
};

struct ContactSpec {
  ContactType type = ContactType::kForce;
  // force: applied at a point fixed on a link
  std::string link;     // URDF link the point is fixed to
  int body = -1;        // its chain body
  Vec3 point_in_link{{0.0, 0.0, 0.0}};
  DirectionMode direction_mode = DirectionMode::kFixed;  // fixed: root-frame direction; loading: along joint `body`'s motion
  Vec3 direction{{1.0, 0.0, 0.0}};
  double loading_sign = 1.0;
  ProfileSpec profile;
  // obstacle (fixed in the root frame, touched by the robot's collision primitives)
  ObstacleShape shape = ObstacleShape::kSphere;
  Vec3 center{{0.0, 0.0, 0.0}};       // sphere/box centre, a point of the plane
  double radius_m = 0.0;              // sphere
  Vec3 half_extents_m{{0.0, 0.0, 0.0}};  // box
  Vec3 rpy_rad{{0.0, 0.0, 0.0}};      // box orientation (roll-pitch-yaw, root frame)
  Vec3 normal{{0.0, 0.0, 1.0}};       // plane: into free space
  double stiffness_N_m = 2.0e4, damping_Ns_m = 50.0;  // penalty F = max(0, k d + c d')
  // dummy_head (center = rest position of the head sphere, radius_m its radius; the
  // penalty above is the skin against the robot): m x'' = -k_n (x - x_rest) - d_n x' + F
  double head_mass_kg = 4.5, neck_stiffness_N_m = 2.0e4, neck_damping_Ns_m = 60.0;
  // human (sim/plant HumanBody, body_regions.h): an ISO/TS 15066 body region at `center`
  // (sphere of radius_m), free on its mount or clamped; optionally a push towards push_target
  std::string region;                 // body_regions.h names, e.g. hand_finger, chest
  int region_index = -1;              // its index in sil::kBodyRegions (= the BodyRegion value)
  bool clamped = false;
  double mount_stiffness_N_m = -1.0, mount_damping_Ns_m = -1.0, tissue_damping_Ns_m = -1.0;  // < 0: defaults
  double contact_area_cm2 = 1.0;
  bool push = false;
  Vec3 push_target{{0.0, 0.0, 0.0}};
  double push_start_s = 0.0, push_duration_s = 1.0;
};

struct EstimatorSpec {
  VelocitySource type = VelocitySource::kObserver;
  double gain_per_s = 50.0;       // observer k0
  bool low_pass = true;           // numerical_differentiation
  double cutoff_rad_s = 50.0;
};

struct DetectorSpec {
  double residual_gain_per_s = 25.0;  // K_I
  ResidualKind residual = ResidualKind::kMomentum;  // momentum (commanded tau), elastic_joint (measured tau_J: r_EJ)
  std::vector<double> contact_Nm, collision_Nm;  // per joint
  double hysteresis_ratio = 0.8;
  int debounce_on_samples = 1, debounce_off_samples = 1;
  double ignore_before_s = 0.0;  // start-up transient: flags before this are not counted
  // "thresholds_file": a calibration file (./momenta calibrate, calibrate.h) that gave
  // contact_Nm / collision_Nm; the path as resolved (relative to the scenario file). Empty:
  // the thresholds were given in the scenario.
  std::string thresholds_file;
  PhaseThresholdSpec accelerating;  // detector.accelerating (phase_thresholds.h)
};

struct ReactionSpec {
  // core ReactionManager (reaction/reaction_manager.h); names = reaction/strategies.h to_string
  // one strategy for every severity (strategy = by_severity[1..4] = intentional), or a portfolio
  bool portfolio = false;
  Strategy strategy = Strategy::kNone;  // the one strategy (not a portfolio)
  std::array<Strategy, 5> by_severity{{Strategy::kNone, Strategy::kNone, Strategy::kNone, Strategy::kNone,
                                       Strategy::kNone}};  // [1..4] used
  Strategy intentional = Strategy::kNone;  // an intentional contact (intent block) -> this
  Strategy after_collaboration = Strategy::kStopHold;
  double reflex_gain = 1.0;       // K_R of tau = K_R r + g (reflex, task_preserving), of tau_J,d = K_R r_EJ + g_bar (reflex_torque)
  // elastic strategies 2-4 (ElasticReaction, motor side; elastic.h reaction_params)
  double motor_damping_Nms = 0.0;  // K_D (0: the elastic_pd controller's kd)
  double torque_kp = 0.0;          // K_Ptau (joint torque feedback), >= 0
  double admittance_gain = 0.0;    // K_R,theta [rad/(s Nm)] of theta'_d = K_R,theta r_EJ
  double admittance_kp = 0.0;      // K_P of strategy 4 (0: the elastic_pd controller's kp)
  double hold_kp = 0.0, hold_kd = 0.0;  // stop_hold gains (0: the controller's)
  double collaboration_damping_Nms_rad = 5.0;
  double collaboration_quiet_residual_Nm = 1.0, collaboration_quiet_time_s = 0.5;
  TimeScalingAction time_scaling_action = TimeScalingAction::kStop;
  double time_scaling_quiet_time_s = 1.0, time_scaling_max_acceleration_per_s = 2.0;
  // task_preserving supervisor (reaction/task_preservation.h)
  double task_relax_on_Nm = 10.0, task_relax_off_Nm = 5.0, task_abort_on_Nm = 40.0, task_abort_off_Nm = 20.0;
  double task_abort_error_m = 0.05, task_abort_error_off_m = 0.02;
  std::vector<SequencePhaseSpec> sequence;  // reaction.sequence (reaction_checks.h); empty: none
  ImpedanceSpec impedance;                  // reaction.impedance (kImpedance)
};

// Intentional contact vs collision (suite_control.h IntentClassifier).
struct IntentSpec {
  IntentMethod method = IntentMethod::kNone;
  double force_threshold_N = 5.0, moment_threshold_Nm = 2.0;
  double max_force_N = 1000.0, max_moment_Nm = 200.0;  // sensor range
};

struct OutputSpec {
  int trace_decimation = 1;     // every n-th control cycle (and every row where a flag changes)
  bool plots = true;
  PlotFormat plot_format = PlotFormat::kSvg;
};

// expect.events[i]: one contact episode, in order (tests/sil/SCENARIO_FORMAT.md
// "Per-event expectations"). Every key optional.
struct EventExpect {
  std::optional<bool> detected;
  // "isolable" (= the event's isolable_link, which must exist), "true_link", a body link name
  // (which must also BE the isolable link: a name physics does not allow fails), or "none"
  std::optional<std::string> isolated_link;
  std::optional<bool> false_isolation;  // judged against the physical answer (isolable_link)
  std::optional<double> max_delay_ms;           // this event's delay
  std::optional<double> max_delay_over_min_ms;  // delay - analytic minimum delay
  // human body region events: peak force and pressure within the region's ISO/TS 15066
  // limits (true) or beyond them (false: e.g. the case without a reaction)
  std::optional<bool> within_iso_limits;
  // the contact point estimate exists and is within this distance of the true point [m]
  std::optional<double> max_contact_point_error_m;
  // Non-empty: the keys above are the seed's result and the code is known not to reproduce
  // it (the reason). Their failures are reported as a known miss, not a failure; if they
  // all hold the run fails ("remove known_miss"), so a fixed miss cannot go unnoticed.
  std::string known_miss;
};

struct ExpectSpec {
  std::optional<bool> detected;
  std::optional<std::string> isolated_link;
  std::optional<double> max_delay_ms;
  std::optional<int> max_false_positives;
  std::optional<int> max_false_isolations, min_false_isolations;
  std::optional<int> min_detected_events;
  std::optional<double> min_peak_contact_force_N, max_peak_contact_force_N;
  std::optional<std::string> reaction;
  // suite: per contact episode (in order), strategy sequence, task preservation
  std::vector<std::string> event_classifications;  // "intentional" | "collision" | "none"
  std::vector<std::string> event_reactions;        // strategy latched at the episode's detection
  std::optional<std::vector<std::string>> strategy_sequence, supervisor_sequence;
  std::optional<double> max_task_error_m, min_task_error_m;  // over the time a reaction is active
  std::optional<double> min_guided_displacement_m;           // tip travel along the push in collaboration
  std::vector<EventExpect> events;  // expect.events (empty: no per-event check)
  ElasticExpect elastic;  // elastic-joint experiments (elastic_spec.h)
  std::vector<PhaseExpect> phases;  // expect.phases (energy_phases.h)
  ClosedArchExpect closed_arch;     // expect.closed_architecture (closed_arch.h)
  PayloadExpect payload;            // expect.payload (payload_id.h)
  MethodsExpect methods;            // expect.methods (methods.h)
  ReactionChecksExpect reaction_checks;
  PhaseThresholdExpect phase_thresholds;  // expect.phase_thresholds (phase_thresholds.h)  // expect.sequence / floating / impedance / time_scaling (reaction_checks.h)
  VsaExpect vsa;                    // expect.missing_terms (vsa_spec.h)
};

// A robot given by its URDF instead of a shipped name: "robot": {"urdf": FILE, "root": LINK,
// "tip": LINK, "config": FILE, "lock": {JOINT: VALUE}, "name": ID} (SCENARIO_FORMAT.md "robot").
// Paths are relative to the scenario file (absolute here). The runner that runs it has the
// generated model compiled in (robot_variant.h); `key` identifies the description.
struct RobotDescription {
  std::string urdf, root, tip, config;                 // config empty: none
  std::vector<std::pair<std::string, double>> locks;   // sorted by joint name
  std::string name;  // C++ identifier of the generated model (default: the URDF file's stem)
  std::string key;   // 16 hex digits: FNV-1a 64 over the URDF and config bytes and the other fields
};

struct Scenario {
  std::string file;
  std::string name, description;
  std::string robot;                   // the robot's name (for a URDF robot: robot_description.name)
  RobotId robot_id = RobotId::kPanda;  // the same as an enum (what the runner dispatches on)
  RobotDescription robot_description;  // urdf empty: a shipped robot
  double duration_s = 0.0;
  double control_dt_s = 1e-3;
  std::vector<double> q_initial, qd_initial;  // empty: from the trajectory at t = 0
  PlantSpec plant;
  SensorSpec sensors;
  TrajectorySpec trajectory;
  ControllerSpec controller;
  std::vector<ContactSpec> contacts;
  EstimatorSpec estimator;
  DetectorSpec detector;
  ReactionSpec reaction;
  IntentSpec intent;
  OutputSpec output;
  ExpectSpec expect;
  EnergyResidualSpec energy_residual;  // energy_phases.h
  std::vector<PhaseSpec> phases;       // energy_phases.h
  ClosedArchSpec closed_arch;          // closed_arch.h (controller.type = position_loop)
  PayloadSpec payload;                 // payload_id.h
  MethodsSpec methods;                 // methods.h
  VsaSpec vsa;                         // variable_stiffness (vsa_spec.h)
};

// The robots this build knows (panda, ur5, planar2r; in a runner built for a URDF robot,
// robot_variant.h, only that robot), in a fixed order.
const std::vector<RobotInfo>& known_robots();
const RobotInfo* find_robot(const std::string& name);
// The URDF robot compiled into this runner (robot_variant.h): its description key, empty in
// the ordinary runner; extra_robot() is null there.
const std::string& extra_robot_key();
const RobotInfo* extra_robot();

// Reads only the "robot" object of a scenario's text (no other key is checked): true and `d`
// filled when it is a valid URDF description; false when "robot" is not an object (`errors`
// untouched) or when the object has problems (one line each in `errors`).
bool read_robot_description(const std::string& text, const std::string& file, RobotDescription& d,
                            std::vector<std::string>& errors);

// Reads and validates `path`. On success fills `out` and returns true; otherwise returns
// false with one "FILE: key.path: reason" line per problem in `errors` (out unspecified).
bool load_scenario(const std::string& path, Scenario& out, std::vector<std::string>& errors);
// The same on text already in memory (`file` names it in the messages).
bool parse_scenario(const std::string& text, const std::string& file, Scenario& out,
                    std::vector<std::string>& errors);

}  // namespace momenta::sil_runner
