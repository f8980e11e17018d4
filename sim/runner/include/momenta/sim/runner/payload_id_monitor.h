// momenta-sil — the per-cycle part of the payload experiment (payload_id.h): the plant's
// payload, the static samples for core PayloadEstimator, the model update through
// PayloadCompensation. Used by run.cpp's loop.
#pragma once

#include <momenta/identification/payload.h>
#include <momenta/sim/runner/payload_dynamic_id.h>
#include <momenta/sim/runner/payload_id.h>
#include <momenta/sim/runner/payload_solve.h>
#include <momenta/sim/runner/scenario.h>

#include <momenta/sim/plant/plant.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace momenta::sil_runner {

template <class Robot>
class PayloadIdentification {
 public:
  using V = typename Robot::template Vector<double>;
  using Vector3 = Eigen::Vector3d;

  bool init(const Scenario& s, std::string& error) {
    spec_ = s.payload;
    result_ = PayloadResult{};
    result_.enabled = spec_.enabled;
    result_.identify = spec_.identify;
    result_.true_mass_kg = spec_.mass_kg;
    result_.true_com_m = spec_.com_m;
    next_sample_ = 0;
    window_count_ = 0;
    next_tare_ = 0;
    tare_count_ = 0;
    tare_sum_.setZero();
    tare_.clear();
    r_sum_.setZero();
    v_sum_.setZero();
    applied_ = false;
    dynamic_on_ = spec_.identify && spec_.method == "dynamic";
    result_.dynamic = dynamic_on_;
    if (dynamic_on_) {
      const double k0 = s.estimator.type == VelocitySource::kObserver ? s.estimator.gain_per_s : 0.0;
      return dynamic_.init(spec_, s.detector.residual_gain_per_s, s.control_dt_s, k0, error);
    }
    if (!spec_.identify) return true;
    typename PayloadEstimator<Robot>::Params p;
    p.body = Robot::kTipBody;
    p.min_samples = std::min<int>(10, static_cast<int>(spec_.sample_times_s.size()));
    p.max_static_speed = spec_.max_static_speed_rad_s;
    FaultWord faults;
    if (estimator_.set_params(p) != Status::kOk || p.validate(&faults) != Status::kOk) {
      error = "payload.identification: PayloadEstimator rejected its parameters (fault word " +
              std::to_string(faults.raw) + ")";
      return false;
    }
    return true;
  }

  // The truth: a point mass on the tip body (the model does not know it).
  bool add_to_plant(sil::Plant<Robot>& plant, std::string& error) const {
    if (!spec_.enabled) return true;
    sil::Payload p;
    p.attach_s = spec_.attach_s;
    p.mass_kg = spec_.mass_kg;
    p.com_in_tip_body_m = Vector3(spec_.com_m[0], spec_.com_m[1], spec_.com_m[2]);
    const auto& I = spec_.inertia_com_kgm2;  // {ixx, iyy, izz, ixy, ixz, iyz}
    p.inertia_com_kgm2 << I[0], I[3], I[4], I[3], I[1], I[5], I[4], I[5], I[2];
    std::string why;
    if (plant.contacts().add_payload(p, &why) < 0) {
      error = "payload: the plant rejected it: " + why;
      return false;
    }
    return true;
  }

  // Known external torque of the identified payload for the residuals (zero before the
  // model update). qdd_ref: the desired acceleration (translational inertia, payload.h).
  // Dynamic method: the payload in the observer's M and h (payload_dynamic_id.h), which needs
  // the torque fed to the pipeline this cycle (tau_fed), not qdd_ref.
  V known_torque(const V& q, const V& qd, const V& qdd_ref, const V& tau_fed) const {
    if (dynamic_on_) return dynamic_.known_torque(q, qd, tau_fed);
    return known_torque(q, qd, qdd_ref);
  }
  V known_torque(const V& q, const V& qd, const V& qdd_ref) const {
    V tau = V::Zero();
    if (!applied_) return tau;
    if (spec_.compensate_inertia) {
      compensation_.known_torque(q, qd, qdd_ref, tau);
    } else {
      compensation_.known_torque(q, tau);
    }
    return tau;
  }

  // Per control cycle, with the residual of the payload-free model (before the update).
  // Returns the status of a core call made this cycle (kOk otherwise) for the caller's count.
  // A sample rejected as "moving" is counted in the summary, not as a failure of the run.
  // Tare ("identified arm"): the seed's payload estimate rests on identified coefficients of
  // the robot's dynamics (Gaz & De Luca, IROS 2017); at a static pose all the residual can see
  // of the arm's own model error is its gravity error dg(q_k), so the residual at the same pose
  // without the payload (tare_times_s) is that term, and y_k = -(r_k - r_tare,k) leaves the
  // payload's J_c^T m g alone (the static equations of payload.h, exact for a point mass).
  Status update(double t, const V& q_m, const V& v, const V& r, FaultWord& faults) {
    if (!spec_.identify) return Status::kOk;
    if (dynamic_on_) return dynamic_.update(t, q_m, r, result_, faults);
    Status status = Status::kOk;
    if (next_tare_ < spec_.tare_times_s.size()) {
      const double tk = spec_.tare_times_s[next_tare_];
      if (t >= tk - spec_.average_s) {
        tare_sum_ += r;
        ++tare_count_;
      }
      if (t >= tk) {
        tare_.push_back(V(tare_sum_ / static_cast<double>(std::max(tare_count_, 1))));
        ++next_tare_;
        tare_sum_.setZero();
        tare_count_ = 0;
      }
    }
    const std::size_t n = spec_.sample_times_s.size();
    if (next_sample_ < n) {
      const double tk = spec_.sample_times_s[next_sample_];
      if (t >= tk - spec_.average_s) {
        r_sum_ += r;
        v_sum_ += v;
        ++window_count_;
      }
      if (t >= tk) {
        // Means over the window: the mean velocity is (q_end - q_start) / average_s, the
        // arm's true drift, where a single sample of the estimate would carry its noise.
        const double count = static_cast<double>(std::max(window_count_, 1));
        FaultWord sample_faults;
        const V r_mean = next_sample_ < tare_.size() ? V(r_sum_ / count - tare_[next_sample_]) : V(r_sum_ / count);
        const Status st = estimator_.add_residual_sample(q_m, V(v_sum_ / count), r_mean, sample_faults);
        if (st == Status::kOk) {
          ++result_.samples;
        } else {
          ++result_.rejected_samples;
        }
        ++next_sample_;
        r_sum_.setZero();
        v_sum_.setZero();
        window_count_ = 0;
      }
    }
    if (!result_.solved && t >= spec_.apply_at_s) {
      const Status st = solve_payload(estimator_, spec_, faults, result_);
      if (st == Status::kOk && compensation_.set(estimator_.last_estimate(), Robot::kTipBody, faults) == Status::kOk) {
        applied_ = true;
        result_.t_applied_s = t;
      }
      status = passed_on(st);
    }
    return status;
  }

  // Dynamic method: the observer's velocity error q̇_true − v per window (nothing otherwise).
  void observe_velocity(double t, const V& qd_true, const V& v) {
    if (!dynamic_on_) return;
    dynamic_.observe_velocity(t, qd_true, v);
    dynamic_.finish(result_);
  }

  bool applied() const { return applied_; }
  const PayloadResult& result() const { return result_; }

 private:
  PayloadSpec spec_;
  PayloadResult result_;
  PayloadEstimator<Robot> estimator_;
  PayloadCompensation<Robot> compensation_;
  std::size_t next_sample_ = 0;
  int window_count_ = 0;
  V r_sum_ = V::Zero(), v_sum_ = V::Zero();
  std::size_t next_tare_ = 0;
  int tare_count_ = 0;
  V tare_sum_ = V::Zero();
  std::vector<V> tare_;  // the arm's own residual at each sample's pose (host tool: may allocate)
  bool applied_ = false;
  bool dynamic_on_ = false;
  PayloadDynamicIdentification<Robot> dynamic_;
};

}  // namespace momenta::sil_runner
