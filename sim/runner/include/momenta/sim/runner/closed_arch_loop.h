// momenta-sil — the per-cycle part of the closed architecture (closed_arch.h): plant and
// sensor options, motor-current detection, the position reference and its freeze.
// Used by run.cpp only when controller.type = position_loop.
#pragma once

#include <momenta/control/joint_controllers.h>
#include <momenta/detection/collision_detector.h>
#include <momenta/detection/current_signal_detector.h>
#include <momenta/identification/current_sign_retrieval.h>
#include <momenta/residuals/unsigned_current_residual.h>
#include <momenta/reaction/strategies.h>
#include <momenta/sim/runner/closed_arch.h>
#include <momenta/sim/runner/scenario.h>

#include <momenta/sim/plant/plant.h>
#include <momenta/sim/plant/sensors.h>
#include <momenta/sim/runner/trace_columns.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

namespace momenta::sil_runner {

template <class Robot>
class ClosedArchitecture {
 public:
  static constexpr int N = Robot::kDof;
  using V = typename Robot::template Vector<double>;
  using M = typename Robot::template Matrix<double>;

  bool enabled() const { return spec_.enabled; }

  // The drive's own loop (plant DriveMode::kPositionLoop).
  void plant_options(typename sil::Plant<Robot>::Options& o) const {
    if (!enabled()) return;
    o.drive = sil::DriveMode::kPositionLoop;
    o.position_kp = vec(spec_.drive_kp);
    o.position_kd = vec(spec_.drive_kd);
    o.position_gravity_feedforward = spec_.gravity_feedforward;
  }
  // What the user can read of the drive: motor currents (sign convention, noise).
  void sensor_options(typename sil::SensorModel<Robot>::Options& o) const {
    if (!enabled()) return;
    o.torque_constant_Nm_per_A = vec(spec_.torque_constant_Nm_per_A);
    o.current_noise_std_A = spec_.current_noise_std_A;
    o.current_sign = spec_.current_sign;
  }

  bool init(const Scenario& s, std::string& error) {
    spec_ = s.closed_arch;
    expect_ = s.expect.closed_arch;
    result_ = ClosedArchResult{};
    result_.enabled = spec_.enabled;
    if (!enabled()) return true;
    typename CurrentSignalDetector<Robot>::Params p;
    p.high_pass_cutoff_rad_s = vec(spec_.high_pass_cutoff_rad_s);
    p.low_pass_cutoff_rad_s = vec(spec_.low_pass_cutoff_rad_s);
    p.collision_base_A = vec(spec_.collision_base_A);
    p.collision_per_velocity_A_s_rad = vec(spec_.collision_per_velocity_A_s_rad).asDiagonal();
    p.collision_per_acceleration_A_s2_rad = vec(spec_.collision_per_acceleration_A_s2_rad).asDiagonal();
    p.contact_base_A = vec(spec_.contact_base_A);
    p.contact_per_velocity_A_s_rad = vec(spec_.contact_per_velocity_A_s_rad).asDiagonal();
    p.contact_per_acceleration_A_s2_rad = vec(spec_.contact_per_acceleration_A_s2_rad).asDiagonal();
    p.collision_hold_s = spec_.collision_hold_s;
    // Sensor range: twice the current of the drive's torque limit (what a saturated drive
    // draws, plus noise margin); unlimited drives get a wide range.
    for (int i = 0; i < N; ++i) {
      const auto u = static_cast<std::size_t>(i);
      const double limit = Robot::kDrive[u].torque_limit_Nm > 0.0 ? Robot::kDrive[u].torque_limit_Nm : 1e6;
      p.max_current_A(i) = 2.0 * limit / (spec_.torque_constant_Nm_per_A[u] * Robot::kDrive[u].gear_ratio) +
                           10.0 * spec_.current_noise_std_A;
    }
    FaultWord faults;
    if (detector_.set_params(p) != Status::kOk || p.validate(&faults) != Status::kOk) {
      error = "closed_architecture: CurrentSignalDetector rejected its parameters (fault word " +
              std::to_string(faults.raw) + ")";
      return false;
    }
    typename PositionReference<Robot>::Params rp;
    rp.max_velocity = vec(spec_.max_velocity_rad_s);
    if (reference_.set_params(rp, &faults) != Status::kOk) {
      error = "closed_architecture: PositionReference rejected max_velocity_rad_s (fault word " +
              std::to_string(faults.raw) + ")";
      return false;
    }
    reference_.reset();
    detector_.reset();
    result_.unknown_sign = spec_.unknown_sign;
    if (spec_.unknown_sign) {
      typename UnsignedCurrentResidual<Robot>::Params up;
      up.residual = MomentumResidual<Robot>::Params::uniform(spec_.unknown_sign_gain_per_s);
      up.threshold_Nm = vec(spec_.unknown_sign_threshold_Nm);
      if (unsigned_.set_params(up) != Status::kOk) {
        error = "closed_architecture.unknown_sign: UnsignedCurrentResidual rejected threshold_Nm / residual_gain_per_s";
        return false;
      }
      unsigned_.reset();
      typename Retrieval::Params sp;
      sp.zero_level_Nm = vec(spec_.sign_zero_level_Nm);
      sp.start_level_Nm = vec(spec_.sign_start_level_Nm);
      if (retrieval_.set_params(sp, &faults) != Status::kOk) {
        error = "closed_architecture.unknown_sign: CurrentSignRetrieval rejected the zero/start levels";
        return false;
      }
      true_sum_.assign(static_cast<std::size_t>(N), std::array<double, kSegments>{});
    }
    return true;
  }

  // The unknown-sign extra residual and the sign retrieval (closed_arch.h): |τ_m| = k_t gear |i|
  // from the sensor, q and the encoder-only velocity (the controller's ND: a closed
  // architecture has no torque to feed an observer). tau_true / tau_ext_true (plant truth)
  // only score the result: the true sign per segment and the contact onset.
  Status unknown_sign_update(double t, const V& q, const V& qd, const V& current_A, const V& tau_true,
                             const V& tau_ext_true, double dt_s, FaultWord& faults) {
    if (!enabled() || !spec_.unknown_sign) return Status::kOk;
    V abs_tau;
    for (int j = 0; j < N; ++j) {
      const auto u = static_cast<std::size_t>(j);
      abs_tau(j) = std::fabs(current_A(j)) * spec_.torque_constant_Nm_per_A[u] * Robot::kDrive[u].gear_ratio;
    }
    const Status st = unsigned_.update(q, qd, abs_tau, V::Zero(), dt_s, faults);
    if (st != Status::kOk) return st;
    if (result_.t_contact_s < 0.0 && tau_ext_true.cwiseAbs().maxCoeff() > 0.0) result_.t_contact_s = t;
    const bool free = result_.t_contact_s < 0.0;
    const V& thr = unsigned_.params().threshold_Nm;
    if (free && t >= 2.0 / spec_.unknown_sign_gain_per_s) {
      result_.unknown_sign_max_free_ratio =
          std::max(result_.unknown_sign_max_free_ratio, unsigned_.residual().cwiseAbs().cwiseQuotient(thr).maxCoeff());
    }
    if (!free && result_.unknown_sign_t_detect_s < 0.0 && unsigned_.detected()) {
      result_.unknown_sign_t_detect_s = t;
      result_.unknown_sign_isolated_body = unsigned_.isolated_body();
    }
    if (free) {  // the retrieval needs free motion (a contact biases w by τ_ext)
      const Status rs = retrieval_.update(abs_tau, unsigned_.total_torque(), faults);
      if (rs != Status::kOk) return rs;
      for (int j = 0; j < N; ++j)
        if (retrieval_.signed_torque()(j) != 0.0)
          true_sum_[static_cast<std::size_t>(j)][static_cast<std::size_t>(retrieval_.segment_count(j) - 1)] += tau_true(j);
      score_segments();
    }
    return Status::kOk;
  }

  // Motor-current detection: i from the sensor, the desired velocity/acceleration of the
  // trajectory for the time-varying thresholds (seed: "time-varying thresholds based on the
  // desired trajectory"), i_nom from the gravity model at q_d when asked.
  Status detect(const V& current_A, const V& q_d, const V& qd_d, const V& qdd_d, double dt_s, FaultWord& faults) {
    if (!enabled()) return Status::kOk;
    V i = current_A;
    V nominal = V::Zero();
    if (spec_.nominal_current == NominalCurrent::kGravityModel) {
      Robot::gravity_torque(q_d, nominal);
      for (int j = 0; j < N; ++j) {
        const auto u = static_cast<std::size_t>(j);
        nominal(j) *= static_cast<double>(spec_.current_sign) /
                      (spec_.torque_constant_Nm_per_A[u] * Robot::kDrive[u].gear_ratio);
      }
    }
    if (spec_.absolute_value) {
      i = i.cwiseAbs();
      nominal = nominal.cwiseAbs();
    }
    result_.max_abs_current_A = std::max(result_.max_abs_current_A, i.cwiseAbs().maxCoeff());
    const Status st = detector_.update(i, nominal, qd_d, qdd_d, dt_s, faults);
    if (st == Status::kOk) {
      result_.max_high_pass_over_threshold =
          std::max(result_.max_high_pass_over_threshold,
                   detector_.high_pass().cwiseAbs().cwiseQuotient(detector_.collision_threshold()).maxCoeff());
      result_.max_low_pass_over_threshold =
          std::max(result_.max_low_pass_over_threshold,
                   detector_.low_pass().cwiseAbs().cwiseQuotient(detector_.contact_threshold()).maxCoeff());
    }
    return st;
  }

  // Replaces the momentum detector's verdict by the current detector's: `detected` when the
  // chosen class is present; the joint mask (for the runner's isolation bookkeeping) is the
  // joints over a threshold.
  void override_detection(typename CollisionDetector<Robot>::Output& d) const {
    if (!enabled()) return;
    const ContactClass c = detector_.classification();
    const bool collision = c == ContactClass::kCollision;
    const bool hit = collision || (spec_.detect_on == DetectOn::kAny && c == ContactClass::kIntentionalContact);
    d.detected = hit;
    d.level = !hit ? ContactLevel::kNone : (collision ? ContactLevel::kCollision : ContactLevel::kContact);
    d.contact_joints = hit ? (detector_.collision_joints() | detector_.contact_joints()) : 0u;
    d.collision_joints = hit ? detector_.collision_joints() : 0u;
    d.severity = hit ? (collision ? 2 : 1) : 0;
    if (hit && !classified_) {
      classified_ = true;
      result_.classification = collision ? "collision" : "intentional_contact";
    }
  }

  // The nominal command of a closed architecture is a position reference: the desired q_d
  // (what the core ReactionManager passes through while nothing is detected).
  void nominal(const V& q_d, Command<Robot>& nominal) const {
    if (!enabled()) return;
    nominal.kind = Command<Robot>::kPositionReference;
    nominal.value = q_d;
  }

  // What goes to the drive: q_ref from core PositionReference (rate-limited, never jumps)
  // following the manager's command. kStopHold in a position-controlled portfolio outputs
  // q_h = the measured position at the detection (seed strategy 1 "stop"): the reference
  // is frozen there. Any other command kind (the manager's kBrake after a fault) freezes the
  // reference where it is: a safe reaction, never a torque to a position drive.
  Status to_drive(const Command<Robot>& cmd, bool reacting, double dt_s, V& q_ref, FaultWord& faults) {
    if (cmd.kind != Command<Robot>::kPositionReference) {
      reference_.freeze();
    } else if (reacting && !reference_.frozen()) {
      const Status st = reference_.freeze_at(cmd.value, faults);
      if (st != Status::kOk) return st;
    }
    const Status st = reference_.compute(
        cmd.kind == Command<Robot>::kPositionReference ? cmd.value : reference_.reference(), dt_s, q_ref, faults);
    // How far the reference still travels once stopped (a frozen reference moves only to
    // the hold position, by the tracking lag): the check that the stop froze it.
    if (reacting) {
      result_.max_reference_travel_after_stop_rad =
          std::max(result_.max_reference_travel_after_stop_rad, (q_ref - last_free_reference_).cwiseAbs().maxCoeff());
    } else {
      last_free_reference_ = q_ref;
    }
    return st;
  }

  // Speed bookkeeping for "q̇ → 0 after the stop" (stopped: the reaction is latched).
  void observe(double t, const V& qd_true, bool stopped) {
    if (!enabled()) return;
    const double speed = qd_true.cwiseAbs().maxCoeff();
    result_.final_speed_rad_s = speed;
    if (!stopped) return;
    if (result_.t_stop_s < 0.0) {
      result_.t_stop_s = t;
      result_.speed_at_stop_rad_s = speed;
    }
    if (t >= result_.t_stop_s + expect_.settle_s) {
      result_.max_speed_after_stop_rad_s = std::max(result_.max_speed_after_stop_rad_s, speed);
    }
  }

  void trace_columns(std::vector<std::string>& c) const {
    if (!enabled()) return;
    for (const char* prefix : {"q_ref", "current_A", "current_hp_A", "current_hp_threshold_A", "current_lp_A",
                               "current_lp_threshold_A"}) {
      add_joint_columns(c, prefix, N);
    }
  }
  void trace_row(const V& q_ref, const V& current_A, std::vector<double>& row) const {
    if (!enabled()) return;
    append_joints(row, q_ref);
    append_joints(row, current_A);
    append_joints(row, detector_.high_pass());
    append_joints(row, detector_.collision_threshold());
    append_joints(row, detector_.low_pass());
    append_joints(row, detector_.contact_threshold());
  }

  const ClosedArchResult& result() const { return result_; }

 private:
  static constexpr int kSegments = 256;
  using Retrieval = CurrentSignRetrieval<Robot, double, kSegments>;

  void score_segments() {
    result_.segments = result_.segments_right = 0;
    result_.min_segment_confidence = 1.0;
    for (int j = 0; j < N; ++j)
      for (int k = 0; k < retrieval_.segment_count(j); ++k) {
        const auto& seg = retrieval_.segment(j, k);
        const int truth = true_sum_[static_cast<std::size_t>(j)][static_cast<std::size_t>(k)] < 0.0 ? -1 : 1;
        ++result_.segments;
        result_.segments_right += truth == seg.sign() ? 1 : 0;
        result_.min_segment_confidence = std::min(result_.min_segment_confidence, seg.confidence());
      }
    result_.segment_overflow = retrieval_.overflow();
  }

  static V vec(const std::vector<double>& v) {
    V out = V::Zero();
    for (int j = 0; j < N && j < static_cast<int>(v.size()); ++j) out(j) = v[static_cast<std::size_t>(j)];
    return out;
  }

  ClosedArchSpec spec_;
  ClosedArchExpect expect_;
  mutable ClosedArchResult result_;  // classification is noted when the verdict is read
  mutable bool classified_ = false;  // result_.classification holds the first detection's class
  V last_free_reference_ = V::Zero();  // q_ref of the last cycle before the stop
  CurrentSignalDetector<Robot> detector_;
  PositionReference<Robot> reference_;
  UnsignedCurrentResidual<Robot> unsigned_;
  Retrieval retrieval_;
  std::vector<std::array<double, kSegments>> true_sum_;  // Σ τ_true per segment (scoring only)
};

}  // namespace momenta::sil_runner
