// Momenta SIL — the simulated arm (sim/plant/README.md).
//
// Rigid joints (seed: robot dynamics with a collision):
//     M(q) qdd + c(q, qd) + g(q) = tau_m - tau_F(qd) + tau_ext
// Elastic joints (seed: flexible-joint model, link side / motor side):
//     M(q) qdd + c(q, qd) + g(q) = tau_J + tau_ext
//     B thetadd + tau_J          = tau_m - tau_F(thetad)
//     tau_J = K (theta - q) + D (thetad - qd)
//     (variable-stiffness joints, Options::variable_stiffness: K (theta - q) replaced by
//      k(t) (theta - q) + k3 (theta - q)^3, variable_stiffness.h)
// Friction (momenta/model_types.h, JointDriveParameters):
//     tau_F = fv v + (fc + (fs - fc) exp(-(v/vs)^2)) tanh(v / v_eps)
// tau_ext = sum_K J_K(q)^T F_K over the contacts (contacts.h); a payload is part of M, c, g.
//
// Truth, not the model: M, c, g, the forward dynamics and the energies come from a run-time
// RigidBodyModel (rigid_body_model.h: its own RNEA / CRBA, parameters as data), never from
// the generated functions the observer uses. Options::truth_model (default: the nominal
// parameters of the robot header) is changed at init() by Options::inertial_errors
// (explicit per link and/or seeded draws) and then by mass_scale (all masses and inertias
// times s, the scenario files' older knob). An active payload (a point mass on the tip
// body, contacts.h) is merged into the tip body of the truth model. No kinematic error is
// modelled: joint origins and axes are the header's, and contacts, the wrist wrench and
// the flange position use the generated forward kinematics / point Jacobians.
// Motor (Options::motor_errors): the drive reports tau_m (tau_motor(): the command after
// the position loop and saturation = current x nominal k_t); the joint receives
//   tau_applied = k_scale * tau_m * (1 + a sin(n_rip * gear * pos + phase))
// (torque-constant error k_scale, ripple of amplitude fraction a with n_rip periods per
// motor revolution, gear from Robot::kDrive, pos = theta (elastic) or q), tau_motor_applied().
// The position loop's gravity feedforward is the controller's model (generated g).
//
// Time: t = n * T exactly while every advance() has the same duration T (n counted since
// reset() or the last change of duration), so a contact scheduled at k T is seen at k T.
//
// Cost: the truth model is evaluated through a RigidBodyDynamics kept per model (rebuilt when
// the truth or the payload changes), and the derivative refresh_outputs() computes at the
// committed state is reused as the next RK4 step's first stage when nothing but payloads is
// in the contact set (bit-identical; tests/sil_plant test_truth.cpp).
//
// Integration: classic RK4 with a fixed substep <= integration_dt_s; the command is held
// over one advance() (zero-order hold, the controller period); contacts, the position loop
// and friction are evaluated at every RK4 stage. The work done by the actuators, by
// dissipation and by the contacts is integrated with the same RK4 stages, so the energy
// balance  E(t) - E(0) = actuator_work - dissipated + external_work  closes to the
// integration error (tests/sil_plant).
//
// No exceptions; setup (init, contacts().add_*) may allocate, advance() never does.
#pragma once

#include <Eigen/Dense>

#include <array>
#include <cmath>
#include <string>

#include <momenta/model_types.h>
#include <momenta/sim/plant/contacts.h>
#include <momenta/sim/plant/rigid_body_model.h>
#include <momenta/sim/plant/variable_stiffness.h>

namespace momenta::sil {

// Link-side (rigid) or motor-side (elastic) friction of one joint; field meaning as in
// JointDriveParameters: fv [Nms/rad], fc [Nm], fs [Nm], vs [rad/s], v_eps [rad/s].
struct FrictionJoint {
  double fv = 0.0;
  double fc = 0.0;
  double fs = 0.0;
  double vs = 0.1;
  double v_eps = 0.01;
};

// Motor truth errors (see the header comment); defaults = an ideal motor. Per joint.
template <int N>
struct MotorErrors {
  std::array<double, N> torque_constant_scale = filled(1.0);  // true k_t / nominal, > 0
  std::array<double, N> ripple_amplitude = filled(0.0);       // fraction of tau_m, [0, 1)
  std::array<double, N> ripple_periods_per_rev = filled(6.0); // per motor revolution, >= 0
  std::array<double, N> ripple_phase_rad = filled(0.0);
  bool any() const {
    for (int i = 0; i < N; ++i) {
      const auto k = static_cast<std::size_t>(i);
      if (torque_constant_scale[k] != 1.0 || ripple_amplitude[k] != 0.0) return true;
    }
    return false;
  }
  static std::array<double, N> filled(double v) {
    std::array<double, N> a{};
    a.fill(v);
    return a;
  }
};

// kTorque: the command is the motor torque tau_m. kPositionLoop: the command is a joint
// position reference q_ref and the drive closes its own stiff PD loop (a "closed
// architecture" industrial controller) at the integration rate:
//   tau_m = Kp (q_ref - x) - Kd x_dot + g_model(q_ref)   (x = theta when elastic, else q).
enum class DriveMode : unsigned char { kTorque = 0, kPositionLoop = 1 };

template <class Robot>
class Plant {
 public:
  static constexpr int N = Robot::kDof;
  using Vec = Eigen::Matrix<double, N, 1>;
  using Vec3 = Eigen::Vector3d;
  using Vec6 = Eigen::Matrix<double, 6, 1>;
  using Mat = Eigen::Matrix<double, N, N>;
  using Jac = typename Robot::template Jacobian<double>;
  using BodyPoses = typename Robot::template BodyPoses<double>;

  struct Options {  // defaults from Robot::kDrive where it has them
    double integration_dt_s = 1e-4;  // largest RK4 substep
    // Truth rigid-body model: nominal (= the header's parameters) unless replaced; then
    // inertial_errors, then mass_scale (all masses and inertias times s) at init().
    RigidBodyModel<N> truth_model = RigidBodyModel<N>::template from_robot<Robot>();
    InertialErrors<N> inertial_errors{};
    double mass_scale = 1.0;
    MotorErrors<N> motor_errors{};
    bool friction = false;
    std::array<FrictionJoint, N> friction_params = default_friction();
    bool elastic = false;
    Vec stiffness_Nm_per_rad = drive_column(&JointDriveParameters::stiffness);
    Vec damping_Nms_per_rad = drive_column(&JointDriveParameters::damping);
    Vec motor_inertia_kgm2 = drive_column(&JointDriveParameters::motor_inertia);
    VariableStiffness<N> variable_stiffness{};  // VSA joints (elastic only); none by default
    Vec torque_limit_Nm = drive_column(&JointDriveParameters::torque_limit_Nm);  // 0 = none
    DriveMode drive = DriveMode::kTorque;
    Vec position_kp = Vec::Zero();  // [Nm/rad], kPositionLoop only (> 0 there)
    Vec position_kd = Vec::Zero();  // [Nms/rad], kPositionLoop only (>= 0)
    bool position_gravity_feedforward = true;  // kPositionLoop: add g_model(q_ref)
  };

  // A plant is usable as constructed (default options, at q = qd = 0).
  Plant() {
    std::string ignored;
    init(Options{}, &ignored);
  }

  // Checks every option (finite; > 0 where a division or a stiffness needs it; the RK4
  // stability of the elastic joints). On failure returns false, says which field and why,
  // and keeps the previous options. On success the plant is reset to q = qd = 0.
  bool init(const Options& options, std::string* error) {
    std::string why;
    if (!validate(options, why)) {
      if (error != nullptr) *error = "sil::Plant<" + std::string(Robot::kName) + ">::init: " + why;
      return false;
    }
    RigidBodyModel<N> truth = options.truth_model;
    int redraws = 0;
    if (!apply_inertial_errors(options.inertial_errors, truth, &why, &redraws)) {
      if (error != nullptr) *error = "sil::Plant<" + std::string(Robot::kName) + ">::init: " + why;
      return false;
    }
    truth.scale_inertia(options.mass_scale);
    if (!truth.validate(&why)) {
      if (error != nullptr) {
        *error = "sil::Plant<" + std::string(Robot::kName) + ">::init: truth model: " + why;
      }
      return false;
    }
    options_ = options;
    truth_ = truth;
    truth_dyn_ = RigidBodyDynamics<N>(truth);
    truth_active_ = truth;
    truth_redraws_ = redraws;
    motor_errors_any_ = options.motor_errors.any();
    vsa_any_ = options.variable_stiffness.any();
    reset(Vec::Zero(), Vec::Zero());
    return true;
  }
  const Options& options() const { return options_; }
  // The truth model in use (after errors and mass_scale; without payloads) and how many
  // rejected draws it took (apply_inertial_errors).
  const RigidBodyModel<N>& truth_model() const { return truth_; }
  int truth_redraws() const { return truth_redraws_; }

  // Start state; time and the energy ledger restart from zero, dummy heads go to rest.
  // Elastic: theta0 = q0 + K^-1 g_true(q0) (springs hold the arm), thetad0 = qd0.
  // Non-finite input: the state is set to zero and false is returned.
  bool reset(const Vec& q0, const Vec& qd0) {
    const bool ok = detail::all_finite(q0) && detail::all_finite(qd0);
    x_.q = ok ? q0 : Vec::Zero();
    x_.qd = ok ? qd0 : Vec::Zero();
    t_s_ = 0.0;
    t_base_s_ = 0.0;
    period_s_ = 0.0;
    periods_ = 0;
    contacts_.reset_heads();
    payload_state_ = payload_mask(t_s_);
    rebuild_active_model();
    if (options_.elastic) {
      Vec g;
      true_gravity(x_.q, g);
      x_.theta = x_.q + g.cwiseQuotient(options_.stiffness_Nm_per_rad);
      for (int i = 0; i < N; ++i) {
        if (options_.variable_stiffness.active(i)) x_.theta(i) = x_.q(i) + options_.variable_stiffness.deflection_for(i, 0.0, g(i));
      }
      x_.theta_dot = x_.qd;
    } else {
      x_.theta = x_.q;
      x_.theta_dot = x_.qd;
    }
    x_.actuator_work = x_.dissipated = x_.external_work = 0.0;
    command_.setZero();
    if (options_.drive == DriveMode::kPositionLoop) command_ = x_.q;
    refresh_gravity_feedforward();
    diverged_ = false;
    rejected_commands_ = 0;
    refresh_outputs();
    initial_energy_ = kinetic_energy() + potential_energy();
    return ok;
  }

  // Command held over the next advance(): tau_m [Nm] (kTorque) or q_ref [rad] (kPositionLoop).
  // The outputs (qdd, tau_*, reports) are refreshed for the new command at once.
  // A non-finite command is refused (false, the previous command stays, counted).
  bool set_command(const Vec& u) {
    if (!detail::all_finite(u)) {
      ++rejected_commands_;
      return false;
    }
    command_ = u;
    refresh_gravity_feedforward();
    refresh_outputs();
    return true;
  }
  int rejected_commands() const { return rejected_commands_; }

  // Integrates over duration_s (> 0, finite) with ceil(duration / integration_dt_s) equal
  // RK4 substeps. Payloads attach/detach at substep boundaries. If the state ever becomes
  // non-finite (e.g. a far too stiff contact), the last finite state is kept, time still
  // advances, and diverged() turns true for good (until reset()).
  // Time is counted, not summed: while the duration stays bit-identical, after the n-th such
  // call time_s() = t_b + n * duration (t_b = 0 after reset(); the time of the last change
  // of duration otherwise), so with a fixed controller period T, time_s() == k * T exactly
  // and substep j of cycle k starts at k T + j h. (A running sum t += T drifts: after 1500
  // steps of 1 ms it is 1.4999999999999456 s and an event at 1.5 s lands one cycle late.)
  void advance(double duration_s) {
    if (!std::isfinite(duration_s) || !(duration_s > 0.0)) return;
    const double n_real = std::ceil(duration_s / options_.integration_dt_s - 1e-9);
    const long steps = n_real < 1.0 ? 1L : static_cast<long>(n_real);
    const double h = duration_s / static_cast<double>(steps);
    if (duration_s != period_s_) {
      t_base_s_ = t_s_;
      period_s_ = duration_s;
      periods_ = 0;
    }
    const double t0 = t_s_;
    for (long k = 0; k < steps; ++k) {
      const double t = t0 + static_cast<double>(k) * h;
      update_payload_state(t);
      if (!diverged_) rk4_step(t, h);
    }
    ++periods_;
    t_s_ = t_base_s_ + static_cast<double>(periods_) * period_s_;
    update_payload_state(t_s_);
    refresh_outputs();
  }

  double time_s() const { return t_s_; }
  const Vec& q() const { return x_.q; }
  const Vec& qd() const { return x_.qd; }
  const Vec& qdd() const { return out_.qdd; }
  const Vec& theta() const { return x_.theta; }          // = q when rigid
  const Vec& theta_dot() const { return x_.theta_dot; }  // = qd when rigid
  // Elastic joints: the spring's linear coefficient k(t) (K, or a VSA joint's preset now) and
  // its tangent stiffness d tau_e / d delta at the current deflection (variable_stiffness.h).
  double joint_stiffness(int i) const {
    return options_.variable_stiffness.active(i) ? options_.variable_stiffness.stiffness(i, t_s_)
                                                 : options_.stiffness_Nm_per_rad(i);
  }
  double joint_tangent_stiffness(int i) const {
    return options_.variable_stiffness.active(i)
               ? options_.variable_stiffness.tangent_stiffness(i, t_s_, x_.theta(i) - x_.q(i))
               : options_.stiffness_Nm_per_rad(i);
  }
  bool diverged() const { return diverged_; }

  // What a link-side joint torque sensor reads: elastic K(theta-q)+D(thetad-qd); rigid
  // tau_m - tau_F.
  Vec tau_joint() const { return out_.tau_joint; }
  Vec tau_motor() const { return out_.tau_motor; }        // after the loop and saturation
  // What the motor really applies: tau_motor() with the torque-constant error and ripple.
  Vec tau_motor_applied() const { return out_.tau_motor_applied; }
  Vec tau_friction() const { return out_.tau_friction; }  // tau_F (opposes the motion)
  Vec tau_external() const { return out_.tau_external; }  // sum J_K^T F_K, ground truth
  // Joint torque the payload exerts on the arm (-(M_p qdd + b_p)); 0 without payload.
  Vec tau_payload() const { return out_.tau_payload; }
  // Wrench (force; torque about the flange origin; root frame) of everything beyond the
  // flange = Robot::kTipBody pose * kTipOffset: contacts there and the payload's
  // m (gravity - a_com).
  Vec6 wrist_wrench() const { return out_.wrist; }
  // Tip link (flange) position in the root frame.
  Vec3 flange_position() const { return out_.flange_p; }

  // Energies [J] of the truth model (incl. active payloads; root-frame gravity).
  // kinetic: T_truth(q,qd) + (elastic) 1/2 thetad^T B thetad
  double kinetic_energy() const {
    double e = truth_active_dyn_.kinetic_energy(x_.q, x_.qd);
    if (options_.elastic) {
      e += 0.5 * x_.theta_dot.dot(options_.motor_inertia_kgm2.cwiseProduct(x_.theta_dot));
    }
    return e;
  }
  // potential: U_truth(q) + (elastic) 1/2 (theta-q)^T K (theta-q)
  double potential_energy() const {
    double e = truth_active_dyn_.potential_energy(x_.q);
    if (options_.elastic) {
      const Vec d = x_.theta - x_.q;
      for (int i = 0; i < N; ++i) {
        e += options_.variable_stiffness.active(i) ? options_.variable_stiffness.energy(i, t_s_, d(i))
                                                    : 0.5 * options_.stiffness_Nm_per_rad(i) * d(i) * d(i);
      }
    }
    return e;
  }
  double actuator_work_J() const { return x_.actuator_work; }  // int tau_m . (theta_dot|qd)
  double dissipated_J() const { return x_.dissipated; }        // friction + joint damping >= 0
  // int tau_ext . qd dt, plus the energy step when a payload attaches/detaches while moving.
  double external_work_J() const { return x_.external_work; }
  // E(t) - E(0) - (actuator - dissipated + external): 0 up to integration error.
  double energy_balance_residual_J() const {
    return kinetic_energy() + potential_energy() - initial_energy_ -
           (x_.actuator_work - x_.dissipated + x_.external_work);
  }

  ContactSet<Robot>& contacts() {
    k1_valid_ = false;  // the caller may change the contact set
    return contacts_;
  }
  const ContactSet<Robot>& contacts() const { return contacts_; }

  // Friction law of one joint (exposed for tests and for the scenario's friction models).
  static double friction_torque(const FrictionJoint& f, double v) {
    // exp(-x) underflows past x ~ 708; the Stribeck bump is long gone by then.
    const double x = (v / f.vs) * (v / f.vs);
    const double stribeck = x < 700.0 ? (f.fs - f.fc) * std::exp(-x) : 0.0;
    return f.fv * v + (f.fc + stribeck) * std::tanh(v / f.v_eps);
  }

 private:
  static constexpr int kMaxPayloads = ContactSet<Robot>::kMaxPayloads;

  struct State {
    Vec q = Vec::Zero(), qd = Vec::Zero(), theta = Vec::Zero(), theta_dot = Vec::Zero();
    double actuator_work = 0.0, dissipated = 0.0, external_work = 0.0;
  };
  struct Derivative {
    Vec qd = Vec::Zero(), qdd = Vec::Zero(), theta_dot = Vec::Zero(), theta_ddot = Vec::Zero();
    double actuator_power = 0.0, dissipated_power = 0.0, external_power = 0.0;
  };
  struct Outputs {
    Vec qdd = Vec::Zero(), tau_joint = Vec::Zero(), tau_motor = Vec::Zero();
    Vec tau_motor_applied = Vec::Zero();
    Vec tau_friction = Vec::Zero(), tau_external = Vec::Zero(), tau_payload = Vec::Zero();
    Vec6 wrist = Vec6::Zero();
    Vec3 flange_p = Vec3::Zero();
  };

  static std::array<FrictionJoint, N> default_friction() {
    std::array<FrictionJoint, N> f{};
    for (int i = 0; i < N; ++i) {
      const JointDriveParameters& d = Robot::kDrive[static_cast<std::size_t>(i)];
      f[static_cast<std::size_t>(i)] =
          FrictionJoint{d.viscous_Nms, d.coulomb_Nm, d.stribeck_Nm, d.stribeck_velocity,
                        d.smoothing_velocity};
    }
    return f;
  }
  static Vec drive_column(double JointDriveParameters::*field) {
    Vec v;
    for (int i = 0; i < N; ++i) v(i) = Robot::kDrive[static_cast<std::size_t>(i)].*field;
    return v;
  }

  static bool validate(const Options& o, std::string& why) {
    auto fail = [&why](const std::string& m) {
      why = m;
      return false;
    };
    auto joint = [](const char* field, int i) {
      return std::string(field) + "(" + std::to_string(i) + ") [" +
             Robot::kJointNames[static_cast<std::size_t>(i)] + "]";
    };
    if (!(std::isfinite(o.integration_dt_s) && o.integration_dt_s > 0.0 &&
          o.integration_dt_s <= 0.01)) {
      return fail("integration_dt_s must be in (0, 0.01] s (got " +
                  std::to_string(o.integration_dt_s) + ")");
    }
    if (!(std::isfinite(o.mass_scale) && o.mass_scale > 0.0)) {
      return fail("mass_scale must be finite and > 0 (got " + std::to_string(o.mass_scale) + ")");
    }
    {
      std::string w;
      if (!o.truth_model.validate(&w)) return fail("truth_model: " + w);
    }
    for (int i = 0; i < N; ++i) {
      const auto k = static_cast<std::size_t>(i);
      const MotorErrors<N>& m = o.motor_errors;
      if (!(std::isfinite(m.torque_constant_scale[k]) && m.torque_constant_scale[k] > 0.0)) {
        return fail(joint("motor_errors.torque_constant_scale", i) + " must be finite and > 0");
      }
      if (!(std::isfinite(m.ripple_amplitude[k]) && m.ripple_amplitude[k] >= 0.0 &&
            m.ripple_amplitude[k] < 1.0)) {
        return fail(joint("motor_errors.ripple_amplitude", i) +
                    " must be in [0, 1) (a fraction of the motor torque)");
      }
      if (!(std::isfinite(m.ripple_periods_per_rev[k]) && m.ripple_periods_per_rev[k] >= 0.0) ||
          !std::isfinite(m.ripple_phase_rad[k])) {
        return fail(joint("motor_errors.ripple_periods_per_rev", i) +
                    " must be finite and >= 0, ripple_phase_rad finite");
      }
      if (m.ripple_amplitude[k] > 0.0 && !(Robot::kDrive[k].gear_ratio > 0.0)) {
        return fail(joint("motor_errors.ripple_amplitude", i) +
                    " needs a gear ratio > 0 in the robot config (got " +
                    std::to_string(Robot::kDrive[k].gear_ratio) + ")");
      }
    }
    for (int i = 0; i < N; ++i) {
      if (!(std::isfinite(o.torque_limit_Nm(i)) && o.torque_limit_Nm(i) >= 0.0)) {
        return fail(joint("torque_limit_Nm", i) + " must be finite and >= 0 (0 = no limit)");
      }
    }
    if (o.friction) {
      for (int i = 0; i < N; ++i) {
        const FrictionJoint& f = o.friction_params[static_cast<std::size_t>(i)];
        const std::string j = joint("friction_params", i);
        if (!(std::isfinite(f.fv) && std::isfinite(f.fc) && std::isfinite(f.fs) &&
              std::isfinite(f.vs) && std::isfinite(f.v_eps))) {
          return fail(j + ": every field must be finite");
        }
        if (f.fv < 0.0 || f.fc < 0.0 || f.fs < 0.0) {
          return fail(j + ": fv, fc, fs must be >= 0 (friction dissipates)");
        }
        if (!(f.vs > 0.0) || !(f.v_eps > 0.0)) {
          return fail(j + ": vs and v_eps must be > 0 (they divide the velocity)");
        }
      }
    }
    if (o.elastic) {
      for (int i = 0; i < N; ++i) {
        const double K = o.stiffness_Nm_per_rad(i), D = o.damping_Nms_per_rad(i);
        const double B = o.motor_inertia_kgm2(i);
        if (!(std::isfinite(K) && K > 0.0)) {
          return fail(joint("stiffness_Nm_per_rad", i) +
                      " must be finite and > 0 for elastic joints (robot config default is " +
                      std::to_string(Robot::kDrive[static_cast<std::size_t>(i)].stiffness) + ")");
        }
        if (!(std::isfinite(D) && D >= 0.0)) {
          return fail(joint("damping_Nms_per_rad", i) + " must be finite and >= 0");
        }
        if (!(std::isfinite(B) && B > 0.0)) {
          return fail(joint("motor_inertia_kgm2", i) +
                      " must be finite and > 0 for elastic joints (robot config default is " +
                      std::to_string(Robot::kDrive[static_cast<std::size_t>(i)].motor_inertia) +
                      ")");
        }
        // RK4 is stable on the imaginary axis up to |lambda h| = 2.83; the motor-side
        // oscillator has lambda = sqrt(K/B) (the link side only raises it slightly), so keep
        // h sqrt(K/B) well inside at 1.0.
        if (o.integration_dt_s * std::sqrt(K / B) > 1.0) {
          return fail(joint("stiffness_Nm_per_rad", i) + " / motor_inertia_kgm2: sqrt(K/B) = " +
                      std::to_string(std::sqrt(K / B)) + " rad/s is too fast for integration_dt_s " +
                      std::to_string(o.integration_dt_s) + " (need dt*sqrt(K/B) <= 1)");
        }
      }
    }
    if (o.variable_stiffness.any()) {
      if (!o.elastic) return fail("variable_stiffness needs elastic joints");
      if (!o.variable_stiffness.validate(why)) return false;
      for (int i = 0; i < N; ++i) {
        // the RK4 bound above for the stiffest preset (the cubic's 3 k3 delta^2 on top is
        // left to the divergence check)
        const double k = o.variable_stiffness.max_table_stiffness(i);
        if (o.integration_dt_s * std::sqrt(k / o.motor_inertia_kgm2(i)) > 1.0) {
          return fail(joint("variable_stiffness", i) + ": the stiffest preset " + std::to_string(k) +
                      " Nm/rad is too fast for integration_dt_s (need dt*sqrt(k/B) <= 1)");
        }
      }
    }
    if (o.drive == DriveMode::kPositionLoop) {
      for (int i = 0; i < N; ++i) {
        if (!(std::isfinite(o.position_kp(i)) && o.position_kp(i) > 0.0)) {
          return fail(joint("position_kp", i) + " must be finite and > 0 in kPositionLoop");
        }
        if (!(std::isfinite(o.position_kd(i)) && o.position_kd(i) >= 0.0)) {
          return fail(joint("position_kd", i) + " must be finite and >= 0 in kPositionLoop");
        }
      }
    } else if (o.drive != DriveMode::kTorque) {
      return fail("drive is not a DriveMode");
    }
    return true;
  }

  // --- dynamics ------------------------------------------------------------------------------
  void true_gravity(const Vec& q, Vec& g) const { truth_active_dyn_.gravity_torque(q, g); }

  // The truth model with the active payloads merged into the tip body (a rigidly carried
  // point mass is part of that body). Called whenever the payload mask changes.
  void rebuild_active_model() {
    truth_active_ = truth_;
    k1_valid_ = false;
    if (payload_state_ != 0U) {
      for_each_active_payload([&](const auto& e) {
        truth_active_.add_rigid_body(Robot::kTipBody, e.payload.mass_kg, e.point_in_body, e.payload.inertia_com_kgm2);
      });
    }
    truth_active_dyn_ = RigidBodyDynamics<N>(truth_active_);
  }

  // tau_applied = k_scale tau_m (1 + a sin(n gear pos + phase))
  Vec applied_torque(const Vec& tau_m, const Vec& pos) const {
    if (!motor_errors_any_) return tau_m;
    const MotorErrors<N>& m = options_.motor_errors;
    Vec tau;
    for (int i = 0; i < N; ++i) {
      const auto k = static_cast<std::size_t>(i);
      double f = m.torque_constant_scale[k];
      if (m.ripple_amplitude[k] > 0.0) {
        const double angle = m.ripple_periods_per_rev[k] * Robot::kDrive[k].gear_ratio * pos(i) +
                             m.ripple_phase_rad[k];
        f *= 1.0 + m.ripple_amplitude[k] * std::sin(angle);
      }
      tau(i) = f * tau_m(i);
    }
    return tau;
  }

  void refresh_gravity_feedforward() {
    if (options_.drive == DriveMode::kPositionLoop && options_.position_gravity_feedforward) {
      Robot::gravity_torque(command_, gravity_ff_);  // the controller's model: no mass error
    } else {
      gravity_ff_.setZero();
    }
  }

  Vec motor_torque(const State& x) const {
    Vec tau;
    if (options_.drive == DriveMode::kPositionLoop) {
      const Vec& pos = options_.elastic ? x.theta : x.q;
      const Vec& vel = options_.elastic ? x.theta_dot : x.qd;
      tau = options_.position_kp.cwiseProduct(command_ - pos) -
            options_.position_kd.cwiseProduct(vel) + gravity_ff_;
    } else {
      tau = command_;
    }
    for (int i = 0; i < N; ++i) {
      const double lim = options_.torque_limit_Nm(i);
      if (lim > 0.0) tau(i) = std::clamp(tau(i), -lim, lim);
    }
    return tau;
  }

  // xdot = f(t, x). With `refresh` the outputs, reports and wrist wrench are refreshed.
  void derivative(double t, const State& x, Derivative& dx, bool refresh) {
    const Vec tau_drive = motor_torque(x);  // what the drive reports
    const Vec tau_m = applied_torque(tau_drive, options_.elastic ? x.theta : x.q);
    const Vec& v_m = options_.elastic ? x.theta_dot : x.qd;
    Vec tau_f = Vec::Zero();
    if (options_.friction) {
      for (int i = 0; i < N; ++i) {
        tau_f(i) = friction_torque(options_.friction_params[static_cast<std::size_t>(i)], v_m(i));
      }
    }
    Vec tau_ext = Vec::Zero();
    BodyPoses poses;
    const bool kin = refresh || contacts_.needs_kinematics();
    if (kin) {
      Robot::forward_kinematics(x.q, poses);
      contacts_.evaluate(t, x.q, x.qd, poses, refresh, tau_ext, refresh ? &out_.wrist : nullptr);
    }
    Vec tau_j;
    Vec tau_link;
    double preset_power = 0.0;
    if (options_.elastic) {
      tau_j = options_.stiffness_Nm_per_rad.cwiseProduct(x.theta - x.q) +
              options_.damping_Nms_per_rad.cwiseProduct(x.theta_dot - x.qd);
      if (vsa_any_) {
        for (int i = 0; i < N; ++i) {
          if (!options_.variable_stiffness.active(i)) continue;
          double power = 0.0;  // the preset motor's work on the spring (variable_stiffness.h)
          tau_j(i) = options_.variable_stiffness.torque(i, t, x.theta(i) - x.q(i), &power) +
                     options_.damping_Nms_per_rad(i) * (x.theta_dot(i) - x.qd(i));
          preset_power += power;
        }
      }
      tau_link = tau_j + tau_ext;
      dx.theta_ddot = (tau_m - tau_f - tau_j).cwiseQuotient(options_.motor_inertia_kgm2);
    } else {
      tau_j = tau_m - tau_f;
      tau_link = tau_j + tau_ext;
      dx.theta_ddot.setZero();
    }
    // Truth forward dynamics (payload merged into the tip body when attached).
    truth_active_dyn_.forward_dynamics(x.q, x.qd, tau_link, dx.qdd);
    Vec tau_p = Vec::Zero();
    if (payload_state_ != 0U && refresh) {
      // The payload's torque on the arm: (M + M_p) qdd + b + b_p = tau_link, so
      // -(M_p qdd + b_p) = ID_arm(q, qd, qdd) - tau_link (ID_arm: truth without payload).
      truth_dyn_.inverse_dynamics(x.q, x.qd, dx.qdd, tau_p);
      tau_p -= tau_link;
      add_payload_wrench(x, dx.qdd, poses);
    }
    dx.qd = x.qd;
    dx.theta_dot = options_.elastic ? x.theta_dot : x.qd;
    dx.actuator_power = tau_m.dot(v_m) + preset_power;
    dx.dissipated_power = tau_f.dot(v_m);
    if (options_.elastic) {
      const Vec rel = x.theta_dot - x.qd;
      dx.dissipated_power += rel.dot(options_.damping_Nms_per_rad.cwiseProduct(rel));
    }
    dx.external_power = tau_ext.dot(x.qd);
    if (refresh) {
      out_.qdd = dx.qdd;
      out_.tau_motor = tau_drive;
      out_.tau_motor_applied = tau_m;
      out_.tau_friction = tau_f;
      out_.tau_joint = tau_j;
      out_.tau_external = tau_ext;
      out_.tau_payload = tau_p;
      Eigen::Matrix3d Rs;
      Vec3 ps;
      ContactSet<Robot>::sensor_frame(poses, Rs, ps);
      out_.flange_p = ps;
      contacts_.heads_latch_acceleration();
    }
  }

  // The payload pushes on the flange with m (gravity - a_c), a_c = Jc qdd + Jcdot qd.
  void add_payload_wrench(const State& x, const Vec& qdd, const BodyPoses& poses) {
    Eigen::Matrix3d Rs;
    Vec3 ps;
    ContactSet<Robot>::sensor_frame(poses, Rs, ps);
    const Vec3 grav(Robot::kGravity[0], Robot::kGravity[1], Robot::kGravity[2]);
    Jac J;
    Vec6 jdqd;
    const auto& tip = poses[static_cast<std::size_t>(Robot::kTipBody)];
    for_each_active_payload([&](const auto& e) {
      Robot::point_jacobian(Robot::kTipBody, e.point_in_body, x.q, J);
      Robot::point_jacobian_dot_qd(Robot::kTipBody, e.point_in_body, x.q, x.qd, jdqd);
      const Vec3 a = J.template topRows<3>() * qdd + jdqd.template head<3>();
      const Vec3 F = e.payload.mass_kg * (grav - a);
      const Vec3 p = tip.p + tip.R * e.point_in_body;
      out_.wrist.template head<3>() += F;
      out_.wrist.template tail<3>() += (p - ps).cross(F);
      // rotational inertia: the payload's moment on the flange -(I w' + w x I w) (Euler),
      // I = R I_c R^T in the root frame, w, w' the tip body's (J_w rows: every point of a body
      // shares them)
      if (!e.payload.inertia_com_kgm2.isZero(0.0)) {
        const Eigen::Matrix3d I = tip.R * e.payload.inertia_com_kgm2 * tip.R.transpose();
        const Vec3 w = J.template bottomRows<3>() * x.qd;
        const Vec3 wd = J.template bottomRows<3>() * qdd + jdqd.template tail<3>();
        out_.wrist.template tail<3>() -= I * wd + w.cross(I * w);
      }
    });
  }

  void rk4_step(double t, double h) {
    const State x0 = x_;
    Derivative k1, k2, k3, k4;
    contacts_.heads_begin();
    // k1 = f(t, x_) is what refresh_outputs() just computed for the same state, command and
    // model when nothing but payloads is in the contact set (no contact or head state that
    // the refresh could have moved): reuse it (bit-identical; one of the five
    // forward-dynamics calls of an advance(T) at one substep).
    if (k1_valid_ && t == k1_time_s_ && contact_free()) {
      k1 = k1_cache_;
    } else {
      derivative(t, x0, k1, false);
    }
    k1_valid_ = false;
    contacts_.heads_stage_done(1.0, 0.5 * h);
    derivative(t + 0.5 * h, stage(x0, k1, 0.5 * h), k2, false);
    contacts_.heads_stage_done(2.0, 0.5 * h);
    derivative(t + 0.5 * h, stage(x0, k2, 0.5 * h), k3, false);
    contacts_.heads_stage_done(2.0, h);
    derivative(t + h, stage(x0, k3, h), k4, false);
    contacts_.heads_stage_done(1.0, 0.0);
    const double w = h / 6.0;
    State x1 = x0;
    x1.q += w * (k1.qd + 2.0 * k2.qd + 2.0 * k3.qd + k4.qd);
    x1.qd += w * (k1.qdd + 2.0 * k2.qdd + 2.0 * k3.qdd + k4.qdd);
    if (options_.elastic) {
      x1.theta += w * (k1.theta_dot + 2.0 * k2.theta_dot + 2.0 * k3.theta_dot + k4.theta_dot);
      x1.theta_dot +=
          w * (k1.theta_ddot + 2.0 * k2.theta_ddot + 2.0 * k3.theta_ddot + k4.theta_ddot);
    } else {
      x1.theta = x1.q;
      x1.theta_dot = x1.qd;
    }
    x1.actuator_work += w * (k1.actuator_power + 2.0 * k2.actuator_power +
                             2.0 * k3.actuator_power + k4.actuator_power);
    x1.dissipated += w * (k1.dissipated_power + 2.0 * k2.dissipated_power +
                          2.0 * k3.dissipated_power + k4.dissipated_power);
    x1.external_work += w * (k1.external_power + 2.0 * k2.external_power +
                             2.0 * k3.external_power + k4.external_power);
    contacts_.heads_commit(h);
    const bool finite = detail::all_finite(x1.q) && detail::all_finite(x1.qd) && detail::all_finite(x1.theta) &&
                        detail::all_finite(x1.theta_dot) && std::isfinite(x1.actuator_work) &&
                        std::isfinite(x1.dissipated) && std::isfinite(x1.external_work) &&
                        contacts_.heads_finite();
    if (finite) {
      x_ = x1;
    } else {
      contacts_.heads_restore();
      diverged_ = true;
    }
  }

  State stage(const State& x0, const Derivative& k, double a) const {
    State s = x0;
    s.q += a * k.qd;
    s.qd += a * k.qdd;
    if (options_.elastic) {
      s.theta += a * k.theta_dot;
      s.theta_dot += a * k.theta_ddot;
    } else {
      s.theta = s.q;
      s.theta_dot = s.qd;
    }
    return s;
  }

  void refresh_outputs() {
    Derivative d;
    contacts_.heads_begin();  // stage state = committed state
    derivative(t_s_, x_, d, true);
    k1_cache_ = d;
    k1_time_s_ = t_s_;
    k1_valid_ = !diverged_ && contact_free();
  }
  bool contact_free() const {
    for (const auto& e : contacts_.entries_) {
      if (e.kind != ContactKind::kPayload) return false;
    }
    return true;
  }

  // --- payloads ------------------------------------------------------------------------------
  template <class F>
  void for_each_active_payload(F&& f) const {
    int i = 0;
    for (const auto& e : contacts_.entries_) {
      if (e.kind != ContactKind::kPayload) continue;
      if (i < kMaxPayloads && ((payload_state_ >> i) & 1U) != 0U) f(e);
      ++i;
    }
  }
  unsigned payload_mask(double t) const {
    unsigned mask = 0U;
    int i = 0;
    for (const auto& e : contacts_.entries_) {
      if (e.kind != ContactKind::kPayload) continue;
      if (i < kMaxPayloads && contacts_.payload_active(e, t)) mask |= (1U << i);
      ++i;
    }
    return mask;
  }
  // Attaching a mass to a moving arm changes its energy without any force in the model: the
  // step is booked as external work so that the balance still closes.
  void update_payload_state(double t) {
    const unsigned mask = payload_mask(t);
    if (mask == payload_state_) return;
    const double before = kinetic_energy() + potential_energy();
    payload_state_ = mask;
    rebuild_active_model();
    x_.external_work += kinetic_energy() + potential_energy() - before;
  }
  Options options_;
  RigidBodyModel<N> truth_;         // truth after errors and mass_scale, no payload
  RigidBodyModel<N> truth_active_;  // truth_ + the active payloads
  RigidBodyDynamics<N> truth_dyn_;         // evaluators of truth_ and truth_active_
  RigidBodyDynamics<N> truth_active_dyn_;  // (rebuilt with them)
  int truth_redraws_ = 0;
  bool motor_errors_any_ = false;
  bool vsa_any_ = false;
  State x_;
  Outputs out_;
  Vec command_ = Vec::Zero();
  Vec gravity_ff_ = Vec::Zero();
  double t_s_ = 0.0;
  double t_base_s_ = 0.0;  // time of the last change of the advance() duration
  double period_s_ = 0.0;  // the duration of the last advance()
  long long periods_ = 0;  // advance() calls of duration period_s_ since t_base_s_
  double initial_energy_ = 0.0;
  unsigned payload_state_ = 0U;
  bool diverged_ = false;
  int rejected_commands_ = 0;
  // refresh_outputs()'s derivative, reused as the next RK4 step's k1 (rk4_step)
  Derivative k1_cache_;
  double k1_time_s_ = 0.0;
  bool k1_valid_ = false;
  ContactSet<Robot> contacts_;
};

}  // namespace momenta::sil
