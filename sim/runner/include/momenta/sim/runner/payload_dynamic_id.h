// momenta-sil — payload identification with inertia from small motions (payload.identification
// "method": "dynamic"), the per-cycle part used by PayloadIdentification (payload_id_monitor.h).
//
// From anchor_s (the arm resting with the payload mounted, the residual settled) every cycle's
// measured q and momentum residual r of the payload-free model go to core
// PayloadInertialEstimator (identification/payload_dynamic.h: filtered Newton–Euler regressor,
// residual lag K_I/(s + K_I) in the regressor, state-variable filter for q̇, q̈); the cycles in
// [excitation_start_s, excitation_end_s] are accumulated. At apply_at_s it solves; an accepted
// estimate becomes the known torque of the observer and the residual from then on:
// PayloadDynamics::known_torque_implicit, τ_known = −h_p − M_p (M + M_p)⁻¹ (τ − h − h_p) at the
// observer's (q, v) and the torque fed to the pipeline — the payload in the observer's M and h.
// The velocity error q̇_true − v is accumulated as RMS over three windows (the arm alone, the
// payload unknown, the model updated) to show the observer's bias and its removal.
#pragma once

#include <momenta/identification/payload_dynamic.h>
#include <momenta/sim/runner/payload_id.h>
#include <momenta/sim/runner/payload_solve.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace momenta::sil_runner {

template <class Robot>
class PayloadDynamicIdentification {
 public:
  static constexpr int N = Robot::kDof;
  using V = typename Robot::template Vector<double>;
  using Dyn = PayloadDynamics<Robot, double>;
  using Estimator = PayloadInertialEstimator<Robot, double>;

  // observer_gain_per_s: k0 when the residual runs on the observer's velocity, else 0.
  bool init(const PayloadSpec& spec, double residual_gain_per_s, double period_s, double observer_gain_per_s,
            std::string& error) {
    spec_ = spec;
    typename Estimator::Params p;
    p.body = Robot::kTipBody;
    p.residual_gain_per_s = residual_gain_per_s;
    p.period_s = period_s;
    p.filter_rad_s = spec.filter_rad_s;
    p.observer_gain_per_s = observer_gain_per_s;
    FaultWord faults;
    if (p.validate(&faults) != Status::kOk || estimator_.set_params(p) != Status::kOk) {
      error = "payload.identification: PayloadInertialEstimator rejected its parameters (fault word " +
              std::to_string(faults.raw) + "; filter_rad_s x control_dt_s must be < 0.5)";
      return false;
    }
    const auto& I = spec.inertia_com_kgm2;
    Eigen::Matrix3d Ic;
    Ic << I[0], I[3], I[4], I[3], I[1], I[5], I[4], I[5], I[2];
    truth_ = Dyn::parameters(spec.mass_kg, Eigen::Vector3d(spec.com_m[0], spec.com_m[1], spec.com_m[2]), Ic);
    truth_inertia_ = Ic;
    applied_ = false;
    for (auto& w : windows_) w = Window{};
    return true;
  }

  // Known torque of the identified payload (zero before the update): the implicit form at
  // (q, v) with the torque tau the pipeline is fed this cycle.
  V known_torque(const V& q, const V& v, const V& tau) const {
    V known = V::Zero();
    if (!applied_) return known;
    typename Robot::template Matrix<double> M;
    V c, g;
    Robot::mass_matrix(q, M);
    Robot::coriolis_torque(q, v, c);
    Robot::gravity_torque(q, g);
    if (!Dyn::known_torque_implicit(Robot::kTipBody, pi_, q, v, M, V(c + g), tau, known)) known.setZero();
    return known;
  }

  Status update(double t, const V& q_m, const V& r, PayloadResult& result, FaultWord& faults) {
    Status status = Status::kOk;
    if (t >= spec_.anchor_s && !result.solved) {
      const bool use = t >= spec_.excitation_start_s && t <= spec_.excitation_end_s;
      FaultWord own;
      const Status st = estimator_.update(q_m, r, use, own);
      if (st == Status::kOk && use) ++result.samples;
      if (st != Status::kOk) ++result.rejected_samples;
    }
    if (!result.solved && t >= spec_.apply_at_s) {
      const Status st = solve_payload(estimator_, spec_, faults, result);
      // what only this method estimates: the rotational inertia and the ten parameters
      const auto& e = estimator_.last_estimate();
      const Eigen::Matrix3d& I = e.inertia_com;
      result.inertia_com_kgm2 = {{I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2)}};
      result.inertia_error_kgm2 = (I - truth_inertia_).cwiseAbs().maxCoeff();
      for (int i = 0; i < 10; ++i) {
        result.pi[static_cast<std::size_t>(i)] = e.pi(i);
        result.pi_true[static_cast<std::size_t>(i)] = truth_(i);
        result.pi_sigma[static_cast<std::size_t>(i)] = e.sigma(i);
      }
      if (st == Status::kOk) {
        pi_ = e.pi;
        applied_ = true;
        result.t_applied_s = t;
      }
      status = passed_on(st);
    }
    return status;
  }

  // q̇_true − v into the window containing t.
  void observe_velocity(double t, const V& qd_true, const V& v) {
    const std::array<double, 2>* spans[3] = {&spec_.bare_window_s, &spec_.unknown_window_s, &spec_.identified_window_s};
    for (int i = 0; i < 3; ++i) {
      const auto& w = *spans[i];
      if (w[0] >= 0.0 && t >= w[0] && t <= w[1]) {
        windows_[static_cast<std::size_t>(i)].sum2 += (qd_true - v).squaredNorm();
        windows_[static_cast<std::size_t>(i)].n += N;
      }
    }
  }
  void finish(PayloadResult& result) const {
    auto rms = [](const Window& w) { return w.n > 0 ? std::sqrt(w.sum2 / static_cast<double>(w.n)) : -1.0; };
    result.velocity_error_rms_bare = rms(windows_[0]);
    result.velocity_error_rms_unknown = rms(windows_[1]);
    result.velocity_error_rms_identified = rms(windows_[2]);
  }

 private:
  struct Window {
    double sum2 = 0.0;
    long n = 0;
  };
  PayloadSpec spec_;
  Estimator estimator_;
  typename Dyn::Params10 pi_ = Dyn::Params10::Zero(), truth_ = Dyn::Params10::Zero();
  Eigen::Matrix3d truth_inertia_ = Eigen::Matrix3d::Zero();
  bool applied_ = false;
  std::array<Window, 3> windows_{};
};

}  // namespace momenta::sil_runner
