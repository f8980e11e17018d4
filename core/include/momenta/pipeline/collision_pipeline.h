// Momenta — the collision pipeline as one object: velocity observer -> momentum residual ->
// collision detector -> isolator, one step() per sample (seed: "Monitoring collisions",
// "Momentum-based isolation of collisions", reduced-order observer on the last slide).
//
//   q_k, tau over (t_{k-1}, t_k]
//   -> ReducedOrderVelocityObserver   qd_hat_k        (skipped when the velocity is given)
//   -> MomentumResidual               r_k ~ tau_K filtered by K_I / (s + K_I)
//   -> CollisionDetector              contact / collision level, severity, joint masks
//   -> CollisionIsolator              last significant joint = the body hit
//   -> Output                         one struct with all of the above
//
// The stages are the core classes themselves (their headers state the equations and
// their failure contracts); this class only fixes the wiring every user needs, so that
// the controller node, the firmware image and the target check run the same code:
//   - the first step() after reset() is the initial sample: the observer starts at its q
//     (velocity: the one given to reset(), zero = at rest), the residual anchors there
//     (r = 0, no kick), detector and isolator decide on r = 0;
//   - every later step() runs the observer (or takes the given velocity), then the
//     residual on that velocity, then detector and isolator on the residual;
//   - a sample the observer or the residual rejects is not decided on: detector and
//     isolator keep their outputs (Output::decided = false), and the residual re-anchors
//     at the next accepted sample (reanchor(): its integral never spans a gap it was not
//     given), while the observer bridges the gap itself (its header);
//   - the fixed period T (Params::period_s) is handed to observer and residual, which
//     compute exp(-k T), (1 - a)/T and (1 - alpha)/k once in set_params, not per cycle;
//   - a check a previous stage of the same sample has already made is not made again
//     (the same statuses, bits and results, fewer instructions per cycle): the residual
//     takes q, tau and the observer's estimate as finite (the observer accepted them), the
//     detector takes the accepted residual as finite (the residual checked it); the
//     residual's velocity range row is left out while the observer's speed limit is within
//     the residual's velocity limit, and the isolator takes the detector's contact mask
//     while its significance thresholds are the detector's contact thresholds of the
//     pipeline's phase (both decided in set_params; tests/core/pipeline runs the other case).
//
// Model terms, one evaluation per cycle (observer mode): the residual at step k needs
// p, g, S^T qd at (q_k, v_k), and the observer's step k+1 needs M^-1 (tau - c - g) at
// (q_k, v_k) too (its exponential-Euler step holds a at the start of the interval, see its
// header). So after the observer stage of step k, one Robot::cycle_terms at the observer's
// state (q_k, v_k) gives the residual's p, g, S^T qd now and h = c + g and the LDL^T factors
// of M for the observer's next step, which then only solves with the new tau
// (Robot::forward_dynamics_from_terms). The evaluation runs every cycle at the observer's
// state whatever the stages decide (constant time). Equal to the separate evaluations
// (momentum, gravity_torque, christoffel_transpose_qd, forward_dynamics) up to rounding:
// S^T qd comes from an O(N) recursion instead of the symbolic gradient, and the solve is
// not reassociated with the factors' constants (tests/core/pipeline compares with the
// stages wired by hand). With a given velocity: one Robot::residual_terms in the residual.
//
// Timing: step() once per period T with the newest encoder positions and the torque the
// drive applied over the interval that just ended (zero-order hold). `periods` > 1 tells
// that samples were lost in between (the step spans periods · T).
//
// Failures (status; fault bits; what happens) — all outputs are held on any failure:
//   parameters invalid (set_params)   kInvalidParameter; every stage's bits, kBadSampleTime
//                                     for T; every step() fails the same way until valid
//                                     parameters are set
//   periods < 1 (the dt argument)     kInvalidInput; kBadSampleTime
//   a stage's own failure             that stage's status and bits (its header); the
//                                     Output holds each stage's status, status = the first
//                                     failing one in pipeline order
// Bits are only ever set in the caller's FaultWord (the caller owns it), never cleared.
// Header-only, no heap, no exceptions; templated on the generated robot and the scalar.
#pragma once

#include <momenta/detection/collision_detector.h>
#include <momenta/detection/isolation.h>
#include <momenta/estimation/reduced_order_velocity_observer.h>
#include <momenta/contract.h>
#include <momenta/faults.h>
#include <momenta/input_checks.h>
#include <momenta/residuals/momentum_residual.h>
#include <momenta/scalar.h>

#include <array>
#include <cstddef>
#include <cstdint>

namespace momenta {

// Stages in step() order; a StageHook is told when each has finished (firmware: the
// instruction-count markers; default: nothing, compiled away).
enum class PipelineStage : std::uint8_t { kObserver = 0, kResidual = 1, kDetector = 2, kIsolator = 3, kReports = 4 };
struct NoStageHook {
  static void done(PipelineStage) {}
};

// The parameters and the output of CollisionPipeline (the same for every StageHook).
template <class Robot, class S>
struct CollisionPipelineParams {
  using Vector = typename Robot::template Vector<S>;
  using Observer = ReducedOrderVelocityObserver<Robot, S>;
  using Residual = MomentumResidual<Robot, S>;
  using Detector = CollisionDetector<Robot, S>;
  using Isolator = CollisionIsolator<Robot, S>;

  S period_s = S(0);  // T > 0 [s]: the sample period
  typename Observer::Params observer;  // period_s is set to T by set_params
  typename Residual::Params residual;  // period_s is set to T by set_params
  typename Detector::Params detector;
  typename Isolator::Params isolator;
  MotionPhase phase = MotionPhase::kCruising;  // the detector's threshold set

  // kOk, or kInvalidParameter with every stage's reasons set in `faults`
  // (kBadSampleTime for T, the stages' own bits for theirs).
  MOMENTA_CONFIGURATION Status validate(FaultWord* faults = nullptr) const {
    std::uint32_t bits = 0u;
    if (!checks::positive_finite(period_s)) bits |= fault::kBadSampleTime;
    FaultWord stage;
    const typename Observer::Params o = with_period(observer);
    const typename Residual::Params r = with_period(residual);
    // Every stage's reasons: a stage that fails names one (faults.h), so the bits decide.
    o.validate(&stage);
    r.validate(&stage);
    detector.validate(&stage);
    isolator.validate(&stage);
    if (phase != MotionPhase::kCruising && phase != MotionPhase::kAccelerating) bits |= fault::kBadThreshold;
    return contract::report(bits | stage.raw, faults);
  }
  // The stage parameters as the pipeline installs them (period_s = T; an invalid T is
  // passed as 0 = "no fixed period", so it is reported once, as kBadSampleTime above).
  typename Observer::Params with_period(typename Observer::Params p) const {
    p.period_s = checks::positive_finite(period_s) ? period_s : S(0);
    return p;
  }
  typename Residual::Params with_period(typename Residual::Params p) const {
    p.period_s = checks::positive_finite(period_s) ? period_s : S(0);
    return p;
  }
};

template <class Robot, class S>
struct CollisionPipelineOutput {
  using Vector = typename Robot::template Vector<S>;

  Status status = Status::kNotInitialised;  // first failing stage in order, else kOk
  Status observer = Status::kOk;   // kOk also when not run (velocity given)
  Status residual = Status::kOk;
  Status detector = Status::kOk;   // of this step; kOk when not run (decided = false)
  Status isolator = Status::kOk;
  bool decided = false;            // detector and isolator ran on this sample's residual
  std::uint32_t faults = 0u;       // the bits this step set
  Vector velocity = Vector::Zero();  // the velocity the residual used [rad/s]
  Vector residual_Nm = Vector::Zero();  // r [Nm|N] (held on a rejected sample)
  typename CollisionDetector<Robot, S>::Output detection;
  IsolationResult isolation;
  bool ok() const { return status == Status::kOk; }
};


template <class Robot, class S = double, class StageHook = NoStageHook>
class CollisionPipeline {
 public:
  static constexpr int kDof = Robot::kDof;
  using Vector = typename Robot::template Vector<S>;
  using Observer = ReducedOrderVelocityObserver<Robot, S>;
  using Residual = MomentumResidual<Robot, S>;
  using Detector = CollisionDetector<Robot, S>;
  using Isolator = CollisionIsolator<Robot, S>;

  using Params = CollisionPipelineParams<Robot, S>;
  using Output = CollisionPipelineOutput<Robot, S>;

  // Default: no valid parameters (every step reports kInvalidParameter).
  CollisionPipeline() = default;

  // Validates and installs the parameters of every stage, resets every stage (decision
  // state included); the next step() is the initial sample. Invalid parameters are
  // stored too: every step() then fails with kInvalidParameter and their bits.
  MOMENTA_CONFIGURATION Status set_params(const Params& params, FaultWord* faults = nullptr) {
    const Status st = contract::store_params(params_, params_faults_, params, faults);
    observer_.set_params(params.with_period(params.observer));
    residual_.set_params(params.with_period(params.residual));
    detector_.set_params(params.detector);
    isolator_.set_params(params.isolator);
    derive_from_params();
    reset(Vector::Zero());
    return st;
  }
  const Params& params() const { return params_; }

  // Runtime retuning (e.g. a configuration write) of one stage, keeping the others' state:
  // the residual keeps r and re-anchors; the detector restarts its decision state. The
  // stage refuses invalid parameters (kInvalidParameter, its bits) and keeps the old ones.
  MOMENTA_CONFIGURATION Status set_residual_params(const typename Residual::Params& p, FaultWord* faults = nullptr) {
    return retune(residual_, params_.with_period(p), p, params_.residual, faults);
  }
  MOMENTA_CONFIGURATION Status set_detector_params(const typename Detector::Params& p, FaultWord* faults = nullptr) {
    return retune(detector_, p, p, params_.detector, faults);
  }
  MOMENTA_CONFIGURATION Status set_isolator_params(const typename Isolator::Params& p, FaultWord* faults = nullptr) {
    return retune(isolator_, p, p, params_.isolator, faults);
  }

  // Restart the estimators: the next step() is the initial sample, the observer starts
  // there with velocity qd0 (zero: at rest). The detector's event state is kept (an event
  // in progress is not forgotten because the estimators restart). Cannot fail.
  void reset(const Vector& qd0 = Vector::Zero()) {
    started_ = false;
    qd0_ = qd0;
    residual_.reset();
  }

  // One sample with the observer's velocity estimate.
  Status step(const Vector& q, const Vector& tau_Nm, Output& out, FaultWord& faults, int periods = 1) {
    return run<false>(q, nullptr, tau_Nm, nullptr, out, faults, periods);
  }
  // The same with known external joint torques excluded from the residual (a wrist F/T
  // sensor's J^T F, a payload's gravity: MomentumResidual's known_tau_Nm). The observer is
  // given tau + known too: a known external torque is dynamics it can model, and left out
  // it would bias the estimate by M e ~ known / k0 (the observer's header), which the
  // residual would see through p and S^T qd.
  Status step(const Vector& q, const Vector& tau_Nm, const Vector& known_tau_Nm, Output& out, FaultWord& faults,
              int periods = 1) {
    return run<false>(q, nullptr, tau_Nm, &known_tau_Nm, out, faults, periods);
  }
  // One sample with a measured/estimated velocity given (the observer does not run). Use
  // one form between resets: the observer is not advanced by this one.
  Status step_with_velocity(const Vector& q, const Vector& qd, const Vector& tau_Nm, Output& out, FaultWord& faults,
                            int periods = 1) {
    return run<true>(q, &qd, tau_Nm, nullptr, out, faults, periods);
  }
  Status step_with_velocity(const Vector& q, const Vector& qd, const Vector& tau_Nm, const Vector& known_tau_Nm,
                            Output& out, FaultWord& faults, int periods = 1) {
    return run<true>(q, &qd, tau_Nm, &known_tau_Nm, out, faults, periods);
  }

  // The velocity the residual used last (the given one, or the observer's estimate).
  const Vector& velocity() const { return use_given_ ? given_ : observer_.velocity(); }
  const Vector& residual() const { return residual_.residual(); }
  const typename Detector::Output& detection() const { return detector_.output(); }
  const IsolationResult& isolation() const { return isolator_.result(); }
  const Observer& observer() const { return observer_; }
  bool started() const { return started_; }

 private:
  // kGiven: step_with_velocity (no observer; the residual evaluates Robot::residual_terms),
  // else the observer and one Robot::cycle_terms. A compile-time choice, so an image that
  // uses one form links only that form's model functions.
  template <bool kGiven>
  Status run(const Vector& q, const Vector* qd_given, const Vector& tau, const Vector* known_tau, Output& out,
             FaultWord& faults, int periods) {
    FaultWord f;
    out.observer = out.residual = out.detector = out.isolator = Status::kOk;
    out.decided = false;
    // The table of faults.h: stored parameters invalid, then a bad `periods` (this
    // class's dt argument: kInvalidInput + kBadSampleTime).
    if (params_faults_ != 0u || periods < 1) {
      out.status = contract::gate_params(params_faults_, f);
      if (out.status == Status::kOk) {
        f.set(fault::kBadSampleTime);
        out.status = Status::kInvalidInput;
      }
      return finish(out, f, faults);
    }
    // dt = T exactly for one period (the coefficients precomputed for T apply).
    const S dt = periods == 1 ? params_.period_s : params_.period_s * static_cast<S>(periods);
    use_given_ = kGiven;
    if constexpr (kGiven) {
      given_ = *qd_given;
    } else {
      (void)qd_given;
      if (!started_) {
        out.observer = observer_.reset(q, qd0_, f);
      } else if (known_tau != nullptr) {
        const Vector applied = tau + *known_tau;
        out.observer = observer_.update(q, applied, dt, f, terms_);
      } else {
        out.observer = observer_.update(q, tau, dt, f, terms_);
      }
    }
    StageHook::done(PipelineStage::kObserver);
    if constexpr (kGiven) {
      out.residual = known_tau != nullptr ? residual_.update(q, given_, tau, *known_tau, dt, f)
                                          : residual_.update(q, given_, tau, dt, f);
    } else {
      // The one model evaluation of the cycle (header comment "Model terms"), at the
      // observer's state, whatever the observer decided (constant time; after a rejected
      // sample that state is the previous one, after a divergence it is (q_k, v_{k-1})).
      Robot::cycle_terms(observer_.position(), observer_.velocity(), terms_);
      if (out.observer == Status::kOk) {
        // kOk: the observer's state is (q, velocity()), the residual's state; it found q and
        // tau (+ known_tau: a finite sum has finite terms) finite and its estimate is finite,
        // so the residual does not check that again (update_prechecked).
        // The observer's estimate is within its speed limit: with that limit within the
        // residual's velocity limit (velocity_in_range_), the range row cannot fail.
        out.residual = residual_.update_prechecked(q, observer_.velocity(), tau,
                                                   known_tau != nullptr ? *known_tau : zero_, dt, f, terms_,
                                                   velocity_in_range_);
      } else {
        residual_.reanchor();  // the next accepted sample anchors (no integral over the gap)
      }
    }
    StageHook::done(PipelineStage::kResidual);
    const bool accepted = out.observer == Status::kOk && out.residual == Status::kOk;
    // A gap the observer cannot bridge (kNotInitialised): the next sample starts again.
    started_ = out.observer == Status::kNotInitialised ? false : (started_ || out.observer == Status::kOk);
    // An accepted residual is finite (its update checks that): the detector need not again.
    if (accepted) out.detector = detector_.update_prechecked(residual_.residual(), params_.phase, f);
    StageHook::done(PipelineStage::kDetector);
    // The detector compared every |r_j| with its contact thresholds of this phase already:
    // when those are the isolator's significance thresholds (the default), its mask is the
    // isolator's (share_mask_), else the isolator compares for itself.
    if (accepted) {
      out.isolator = share_mask_ && out.detector == Status::kOk
                         ? isolator_.update_from_mask(detector_.output().contact_joints, f)
                         : isolator_.update(residual_.residual(), f);
    }
    StageHook::done(PipelineStage::kIsolator);
    out.decided = accepted;
    out.status = out.observer != Status::kOk   ? out.observer
                 : out.residual != Status::kOk ? out.residual
                 : out.detector != Status::kOk ? out.detector
                                               : out.isolator;
    return finish(out, f, faults);
  }

  // The isolator's significance thresholds equal the detector's contact thresholds of the
  // pipeline's phase, coefficient by coefficient (then the detector's contact_joints is the
  // isolator's mask: the same comparisons).
  MOMENTA_CONFIGURATION static bool same_thresholds(const Params& p) {
    const typename Detector::Thresholds& t =
        p.phase == MotionPhase::kAccelerating ? p.detector.accelerating : p.detector.cruising;
    bool same = true;
    for (int j = 0; j < kDof; ++j) same = same && p.isolator.significance_threshold(j) == t.contact(j);
    return same;
  }

  // The three set_*_params above: validate what the stage would run with (`installed`), and
  // only when valid hand it to the stage, keep the caller's `given` in params_ (`stored`)
  // and re-derive what step() reads from params_; a refused retune leaves the stage,
  // params() and the derived flags as they were.
  template <class Stage, class P>
  MOMENTA_CONFIGURATION Status retune(Stage& stage, const P& installed, const P& given, P& stored, FaultWord* faults) {
    const Status st = installed.validate(faults);
    if (st != Status::kOk) return st;
    stage.set_params(installed);
    stored = given;
    derive_from_params();
    return Status::kOk;
  }
  // The facts about params_ that step() uses instead of re-evaluating them every cycle:
  // the isolator may reuse the detector's contact mask (same thresholds), and the observer's
  // speed limit keeps every estimate within the residual's velocity limit. Both are pure
  // functions of params_, so set_params and every retune recompute both.
  MOMENTA_CONFIGURATION void derive_from_params() {
    share_mask_ = same_thresholds(params_);
    velocity_in_range_ = speed_within_velocity_limit(params_);
  }

  // The observer's speed limit (an accepted estimate has |v_j| <= it) is within the
  // residual's velocity limit on every joint, so the residual's range row cannot fail.
  MOMENTA_CONFIGURATION static bool speed_within_velocity_limit(const Params& p) {
    bool within = true;
    for (int j = 0; j < kDof; ++j) within = within && p.observer.max_joint_speed_rad_s <= p.residual.max_velocity(j);
    return within;
  }

  Status finish(Output& out, const FaultWord& f, FaultWord& faults) {
    out.faults = f.raw;
    out.velocity = velocity();
    out.residual_Nm = residual_.residual();
    out.detection = detector_.output();
    out.isolation = isolator_.result();
    faults.set(f.raw);
    StageHook::done(PipelineStage::kReports);
    return out.status;
  }

  Params params_{};
  std::uint32_t params_faults_ = fault::kBadGain;  // until set_params
  typename Robot::template CycleTerms<S> terms_{};  // at the observer's state (header comment)
  Vector zero_ = Vector::Zero();                      // known_tau when none is given
  Observer observer_;
  Residual residual_;
  Detector detector_;
  Isolator isolator_;
  Vector qd0_ = Vector::Zero();
  Vector given_ = Vector::Zero();  // the velocity of the last step_with_velocity
  bool use_given_ = false;
  bool started_ = false;
  bool share_mask_ = false;  // same_thresholds(params_): the isolator takes the detector's mask
  bool velocity_in_range_ = false;  // speed_within_velocity_limit(params_)
};

namespace pipeline_detail {
// The rated torque per joint: the URDF effort limit, 100 Nm/N where none is given.
template <class Robot, class S>
constexpr std::array<S, Robot::kDof> rated_torques() {
  std::array<S, Robot::kDof> r{};
  for (std::size_t j = 0; j < r.size(); ++j) {
    const double e = Robot::kEffortLimit[j];
    r[j] = S(e > 0.0 ? e : 100.0);
  }
  return r;
}
}  // namespace pipeline_detail

// The seed's rules for Robot at sample period T (default 1 ms, 1 kHz):
//   - K_I = 25/s on every joint ("5-10 % of the rated torque with K_I = 25", seed slide
//     "Collision detection in industrial robots");
//   - contact threshold 5 %, collision threshold 10 % of the rated torque, where rated =
//     the URDF effort limit (Robot::kEffortLimit; 100 Nm|N for a joint without one, as the
//     controller node did), on both motion phases; isolation significance = the contact
//     thresholds (a residual below the contact threshold is noise by the same rule);
//   - observer gain k0 = 200/s, fixed. Why: under a contact the observer's error settles
//     at M e ~ tau_K / k0 (estimation/reduced_order_velocity_observer.h) and leaks through
//     S^T qd into the residuals of joints beyond the contact: measured on the firmware
//     scenario (tools/firmware/README.md) 0.51 Nm on panda_joint5 at k0 = 50/s against its
//     0.6 Nm significance threshold (15 % margin), 0.12 Nm at 200/s. 1/k0 = 5 ms stays
//     8x shorter than the residual's 1/K_I = 40 ms, so detection delay is the residual's;
//     the cost is encoder noise: the increment term weighs (1 - exp(-k0 T)) = 0.18 at 1 kHz.
// σ thresholds (unused: momentum only) are any valid pair (1 W, 2 W).
template <class Robot, class S = double>
MOMENTA_CONFIGURATION CollisionPipelineParams<Robot, S> default_params(S period_s = scalar::from_double<S>(1e-3)) {
  using P = CollisionPipeline<Robot, S>;
  typename P::Params p;
  p.period_s = period_s;
  p.observer.gain_per_s = scalar::from_double<S>(200.0);
  p.residual = P::Residual::Params::uniform(scalar::from_double<S>(25.0));
  // Converted at compile time: on a core without FPU (Q31.32 image) a run-time conversion
  // from double would link the software double library (the image's ELF check forbids it).
  static constexpr std::array<S, Robot::kDof> kRated = pipeline_detail::rated_torques<Robot, S>();
  typename P::Vector rated;
  for (int j = 0; j < Robot::kDof; ++j) rated(j) = kRated[static_cast<std::size_t>(j)];
  p.detector = P::Detector::Params::from_rated_torque(rated, scalar::from_double<S>(0.05), scalar::from_double<S>(0.10),
                                                       scalar::from_double<S>(1.0), scalar::from_double<S>(2.0));
  p.isolator.significance_threshold = p.detector.cruising.contact;
  return p;
}

}  // namespace momenta
