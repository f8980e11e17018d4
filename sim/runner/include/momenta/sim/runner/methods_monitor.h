// momenta-sil — the per-cycle part of the "methods" block (methods.h): contact-force
// identification at a known point, and the four industrial baselines beside the momentum
// residual. Used by run.cpp's loop.
#pragma once

#include <momenta/detection/collision_detector.h>
#include <momenta/detection/contact_wrench.h>
#include <momenta/detection/industrial_baselines.h>
#include <momenta/estimation/observer_gain_bound.h>
#include <momenta/estimation/reduced_order_velocity_observer.h>
#include <momenta/sim/runner/methods.h>
#include <momenta/sim/runner/run.h>
#include <momenta/sim/runner/scenario.h>

#include <momenta/sim/plant/contacts.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace momenta::sil_runner {

template <class Robot>
class MethodsMonitor {
 public:
  static constexpr int N = Robot::kDof;
  using V = typename Robot::template Vector<double>;

  // contact: the detector's contact thresholds [Nm] (the baselines' thresholds are multiples)
  bool init(const Scenario& s, const V& contact, std::string& error) {
    spec_ = s.methods;
    ignore_before_s_ = s.detector.ignore_before_s;
    result_ = MethodsResult{};
    result_.contact_force = spec_.contact_force;
    result_.baselines = spec_.baselines.enabled;
    result_.combinations = spec_.combinations;
    result_.contact_forces.assign(s.contacts.size(), ContactForceEstimate{});
    for (std::size_t c = 0; c < s.contacts.size(); ++c) {
      result_.contact_forces[c].contact_index = static_cast<int>(c);
      result_.contact_forces[c].link = s.contacts[c].link;
    }
    contact_ = contact;
    if (spec_.baselines.enabled || spec_.combinations) {
      result_.baseline_results.assign(kBaselineCount, BaselineResult{});
      for (int i = 0; i < kBaselineCount; ++i) result_.baseline_results[static_cast<std::size_t>(i)].name =
          baseline_name(static_cast<Baseline>(i));
    }
    if (spec_.combinations) {
      // the run's momentum thresholds and debounce, σ's threshold (collision level: twice it,
      // the detector needs one above the contact level; only the contact level decides here)
      sigma_threshold_W_ = s.energy_residual.threshold_W;
      typename CollisionDetector<Robot>::Params p;
      p.cruising.contact = contact;
      p.cruising.collision = 2.0 * contact;
      p.cruising.sigma_contact = s.energy_residual.threshold_W;
      p.cruising.sigma_collision = 2.0 * s.energy_residual.threshold_W;
      p.accelerating = p.cruising;
      p.hysteresis_ratio = s.detector.hysteresis_ratio;
      p.debounce_on_samples = s.detector.debounce_on_samples;
      p.debounce_off_samples = s.detector.debounce_off_samples;
      const ResidualCombination modes[3] = {ResidualCombination::kEnergyOnly, ResidualCombination::kEither,
                                            ResidualCombination::kBoth};
      for (int i = 0; i < 3; ++i) {
        p.combination = modes[i];
        if (combined_[i].set_params(p) != Status::kOk) {
          error = "methods.combinations: CollisionDetector rejected the thresholds (energy_residual.threshold_W > 0?)";
          return false;
        }
      }
    }
    if (!spec_.baselines.enabled) return true;
    const BaselinesSpec& b = spec_.baselines;
    typename TorqueVariationDetector<Robot>::Params tv;
    tv.threshold = b.torque_variation_scale * contact;
    typename NominalTorqueDetector<Robot>::Params nt;
    nt.threshold_Nm = b.nominal_torque_scale * contact;
    typename ModelTorqueDetector<Robot>::Params mt;
    mt.threshold_Nm = b.model_torque_scale * contact;
    mt.low_pass = b.model_torque_cutoff_rad_s > 0.0;
    if (mt.low_pass) mt.cutoff_rad_s = b.model_torque_cutoff_rad_s;
    typename ParallelSimulationDetector<Robot>::Params ps;
    ps.velocity_threshold_rad_s = V::Constant(b.parallel_velocity_rad_s);
    ps.position_threshold_rad = V::Constant(b.parallel_position_rad);
    ps.resync_period_s = b.parallel_resync_s;
    if (torque_variation_.set_params(tv) != Status::kOk || nominal_.set_params(nt) != Status::kOk ||
        model_.set_params(mt) != Status::kOk || parallel_.set_params(ps) != Status::kOk) {
      error = "methods.baselines: a baseline detector rejected its thresholds";
      return false;
    }
    torque_variation_.reset();
    model_.reset();
    parallel_.reset();
    return true;
  }

  // Theorem 1 (methods.h "observer"): before the pipeline's set_params. eval(t, q, qd, qdd):
  // the reference. Sets the observer's gain (or its switching ladder) in `op`.
  template <class Eval>
  bool configure_observer(const Scenario& s, Eval&& eval, typename ReducedOrderVelocityObserver<Robot>::Params& op,
                          std::string& error) {
    const ObserverTheorem1Spec& o = spec_.observer;
    if (!o.enabled) return true;
    ObserverTheorem1Result& r = result_.observer;
    r.enabled = true;
    r.switching = o.switching;
    r.eta = o.eta;
    std::vector<V> poses;
    V q, qd, qdd;
    const long long count = static_cast<long long>(std::floor(s.duration_s / o.pose_step_s)) + 1;
    for (long long i = 0; i < count; ++i) {
      eval(static_cast<double>(i) * o.pose_step_s, q, qd, qdd);
      poses.push_back(q);
    }
    r.poses = static_cast<int>(poses.size());
    double v = o.v_max_rad_s;
    if (!(v > 0.0)) {
      double sum = 0.0;
      for (int j = 0; j < N; ++j) sum += Robot::kVelocityLimit[static_cast<std::size_t>(j)] * Robot::kVelocityLimit[static_cast<std::size_t>(j)];
      v = std::sqrt(sum);
    }
    r.v_max_rad_s = v;
    estimation::ObserverGainBound b;
    FaultWord f;
    if (estimation::theorem1_gain<Robot>(poses.data(), static_cast<int>(poses.size()), v, o.eta, b, f) != Status::kOk) {
      error = "methods.observer: Theorem 1's gain could not be computed (fault word " + std::to_string(f.raw) + ")";
      return false;
    }
    r.c0 = b.c0;
    r.lambda_min = b.lambda_min;
    r.lambda_max = b.lambda_max;
    r.k0_min = b.k0_min;
    if (o.switching) {
      op.gain_mode = ObserverGainMode::kSwitching;
      op.velocity_bound_rad_s = estimation::theorem1_speed(b, op.gain_per_s, o.eta);
      r.speed_bound_rad_s = op.velocity_bound_rad_s;
      if (!(op.velocity_bound_rad_s > 0.0)) {
        error = "methods.observer: estimator.gain_per_s = " + std::to_string(op.gain_per_s) +
                " handles no speed by Theorem 1 (k lambda_min <= eta): raise the gain or lower eta";
        return false;
      }
    } else {
      op.gain_per_s = std::max(op.gain_per_s, b.k0_min);
    }
    r.k0_used = op.gain_per_s;
    e0_ = V::Zero();
    for (int j = 0; j < N && j < static_cast<int>(o.initial_error_rad_s.size()); ++j) {
      e0_(j) = o.initial_error_rad_s[static_cast<std::size_t>(j)];
    }
    r.e0_rad_s = e0_.norm();
    return true;
  }
  // qd_hat(0) = qd(0) − e0
  V initial_observer_offset() const { return spec_.observer.enabled ? V(-e0_) : V(V::Zero()); }

  // Every cycle: the plant's true velocity and the observer's estimate.
  void observe_velocity(double t, const V& qd_true, const V& qd_hat) {
    ObserverTheorem1Result& r = result_.observer;
    if (!r.enabled || !(r.e0_rad_s > 0.0)) return;
    const double e = (qd_true - qd_hat).norm();
    if (r.t_converged_s < 0.0 && e <= spec_.observer.converge_fraction * r.e0_rad_s) r.t_converged_s = t;
    if (r.t_converged_s >= 0.0) r.max_error_after_rad_s = std::max(r.max_error_after_rad_s, e);
  }
  void observer_gain(double k, int switches) {
    result_.observer.final_gain_per_s = k;
    result_.observer.switches = switches;
  }

  // Contact-force identification at the plant's true point of contact c, with the residual
  // tared at the sample before the contact (r_tared), at every sample whose force is at the
  // contact's running peak: the last one is kept. q_true: the plant's (the point in the body
  // frame); q_m: the measured positions the estimator's Jacobian uses.
  void contact_sample(int c, double peak_force_N, const sil::ContactReport& rep, const V& r_tared, const V& q_m,
                      const V& q_true, bool momentum_residual, double t) {
    if (!spec_.contact_force || !rep.active || rep.body < 0 || rep.force_N < peak_force_N) return;
    ContactForceEstimate& e = result_.contact_forces[static_cast<std::size_t>(c)];
    e.t_s = t;
    e.force_N = rep.force_N;
    for (int i = 0; i < 3; ++i) e.applied_N[static_cast<std::size_t>(i)] = rep.force_root_N(i);
    if (!momentum_residual) {
      e.outcome = "not_momentum_residual";
      return;
    }
    typename Robot::template BodyPoses<double> poses;
    Robot::forward_kinematics(q_true, poses);
    const auto& pose = poses[static_cast<std::size_t>(rep.body)];
    const Eigen::Vector3d point = pose.R.transpose() * (rep.point_root_m - pose.p);
    FaultWord own;  // its refusals are reported in the estimate, not in the run's fault word
    const Status st = estimator_.estimate(r_tared, rep.body, point, q_m, own);
    const auto& res = estimator_.result();
    e.singular_min_m = res.singular_min;
    e.condition_number = res.condition_number;
    e.fit_error_Nm = res.fit_error;
    if (st != Status::kOk && st != Status::kIllConditioned) {
      e.outcome = "rejected";
      e.error_N = -1.0;
      return;
    }
    e.outcome = res.well_conditioned ? "ok" : "ill_conditioned";
    for (int i = 0; i < 3; ++i) e.estimated_N[static_cast<std::size_t>(i)] = res.wrench(i);
    e.error_N = (res.wrench.template head<3>() - rep.force_root_N).norm();
  }

  // One control cycle: the measurements the momentum residual had (q_m, its velocity v, the
  // torque tau held over the interval that just ended) and the desired motion that produced
  // that torque (previous cycle's reference). open: indices of the contact episodes open now.
  // r, sigma: the run's momentum and energy residuals of this cycle (combinations).
  void update_baselines(double t, const V& q_m, const V& v, const V& tau, const V& q_d, const V& qd_d,
                        const V& qdd_d, const V& r, double sigma, double T, const std::vector<int>& open,
                        long long& rejected) {
    if (!spec_.baselines.enabled && !spec_.combinations) return;
    FaultWord own;  // these detectors' refusals do not enter the run's fault word (not the pipeline)
    auto count = [&](Status st) { rejected += st != Status::kOk ? 1 : 0; };
    bool flags[kBaselineCount] = {false, false, false, false, false, false, false};
    double ratios[kBaselineCount] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
    if (spec_.baselines.enabled) {
      count(torque_variation_.update(tau, own));
      count(nominal_.update(tau, q_d, qd_d, qdd_d, own));
      count(model_.update(q_m, v, tau, T, own));
      count(parallel_.update(q_m, v, tau, T, own));
      flags[0] = torque_variation_.detected();
      flags[1] = nominal_.detected();
      flags[2] = model_.detected();
      flags[3] = parallel_.detected();
      ratios[0] = ratio(torque_variation_.variation(), torque_variation_threshold());
      ratios[1] = ratio(nominal_.error(), nominal_threshold());
      ratios[2] = ratio(model_.error(), model_threshold());
      ratios[3] = parallel_ratio();
    }
    if (spec_.combinations) {
      for (int i = 0; i < 3; ++i) {
        count(combined_[i].update(r, sigma, MotionPhase::kCruising, own));
        flags[4 + i] = combined_[i].output().detected;
      }
      const double rr = ratio(r, contact_), rs = std::fabs(sigma) / sigma_threshold_W_;
      ratios[4] = rs;
      ratios[5] = std::max(rr, rs);
      ratios[6] = std::min(rr, rs);
    }
    const int first = spec_.baselines.enabled ? 0 : kIndustrialBaselineCount;
    const int last = spec_.combinations ? kBaselineCount : kIndustrialBaselineCount;
    for (int i = first; i < last; ++i) {
      BaselineResult& b = result_.baseline_results[static_cast<std::size_t>(i)];
      const bool counted = t >= ignore_before_s_;
      if (counted) b.max_abs_signal = std::max(b.max_abs_signal, ratios[i]);
      for (int e : open) {
        if (static_cast<int>(delays_[i].size()) <= e) delays_[i].resize(static_cast<std::size_t>(e) + 1, -1.0);
        if (static_cast<int>(t_contact_.size()) <= e) t_contact_.resize(static_cast<std::size_t>(e) + 1, -1.0);
      }
      // a flag inside an open episode detects it (all open episodes: as run.cpp)
      if (flags[i]) {
        for (int e : open) {
          double& d = delays_[i][static_cast<std::size_t>(e)];
          if (d < 0.0) d = 1e3 * (t - t_contact_[static_cast<std::size_t>(e)]);
        }
      }
      if (flags[i] && !was_[i] && open.empty() && counted) ++b.false_positives;
      was_[i] = flags[i];
    }
  }
  // the contact time of episode e (run.cpp's episodes, in order of opening)
  void episode_opened(int e, double t_contact_s) {
    if (static_cast<int>(t_contact_.size()) <= e) t_contact_.resize(static_cast<std::size_t>(e) + 1, -1.0);
    t_contact_[static_cast<std::size_t>(e)] = t_contact_s;
    for (auto& d : delays_) {
      if (static_cast<int>(d.size()) <= e) d.resize(static_cast<std::size_t>(e) + 1, -1.0);
    }
  }

  // After the run: per-detector counts, and the momentum residual's figures from `out`.
  MethodsResult finish(const RunResult& out) {
    if (!result_.baseline_results.empty()) {
      for (int i = 0; i < kBaselineCount; ++i) {
        BaselineResult& b = result_.baseline_results[static_cast<std::size_t>(i)];
        b.delays_ms = delays_[i];
        b.delays_ms.resize(out.events.size(), -1.0);
        double sum = 0.0;
        b.detected_events = 0;
        for (double d : b.delays_ms) {
          if (d < 0.0) continue;
          ++b.detected_events;
          sum += d;
        }
        b.mean_delay_ms = b.detected_events > 0 ? sum / b.detected_events : -1.0;
      }
    }
    ObserverTheorem1Result& o = result_.observer;
    if (o.enabled) {
      // the decay rate Theorem 1's argument gives for the gain the observer ended with
      o.rho_per_s = o.final_gain_per_s - o.c0 * (o.v_max_rad_s + o.e0_rad_s) / o.lambda_min;
      const double kappa = o.lambda_max / o.lambda_min;
      o.t_predicted_s = o.rho_per_s > 0.0 ? std::log(std::sqrt(kappa) / spec_.observer.converge_fraction) / o.rho_per_s : -1.0;
    }
    result_.momentum_detected_events = out.detected_events;
    result_.momentum_false_positives = out.false_positives;
    double sum = 0.0;
    int n = 0;
    for (const ContactEvent& ev : out.events) {
      if (!ev.detected) continue;
      sum += ev.delay_ms;
      ++n;
    }
    result_.momentum_mean_delay_ms = n > 0 ? sum / n : -1.0;
    return result_;
  }

 private:
  static double ratio(const V& x, const V& threshold) {
    double m = 0.0;
    for (int j = 0; j < N; ++j) m = std::max(m, std::fabs(x(j)) / threshold(j));
    return m;
  }
  V torque_variation_threshold() const { return spec_.baselines.torque_variation_scale * contact_; }
  V nominal_threshold() const { return spec_.baselines.nominal_torque_scale * contact_; }
  V model_threshold() const { return spec_.baselines.model_torque_scale * contact_; }
  double parallel_ratio() const {
    return std::max(ratio(parallel_.velocity_error(), V::Constant(spec_.baselines.parallel_velocity_rad_s)),
                    ratio(parallel_.position_error(), V::Constant(spec_.baselines.parallel_position_rad)));
  }

  MethodsSpec spec_{};
  double ignore_before_s_ = 0.0;
  MethodsResult result_{};
  V contact_ = V::Zero();
  ContactWrenchEstimator<Robot> estimator_;
  TorqueVariationDetector<Robot> torque_variation_;
  NominalTorqueDetector<Robot> nominal_;
  ModelTorqueDetector<Robot> model_;
  ParallelSimulationDetector<Robot> parallel_;
  CollisionDetector<Robot> combined_[3];  // kEnergyOnly, kEither, kBoth
  double sigma_threshold_W_ = 1.0;
  bool was_[kBaselineCount] = {false, false, false, false, false, false, false};
  std::vector<double> delays_[kBaselineCount];
  std::vector<double> t_contact_;
  V e0_ = V::Zero();
};

}  // namespace momenta::sil_runner
