// Momenta — time scaling of the reference along its path (seed: "Experiments with LWR-III
// robot time scaling", "Reaction with time scaling": "robot is position-controlled (on a
// given geometric path); timing law slows down, stops, possibly reverses (and then
// reprises)"; "time scaling: stop/reprise of reference trajectory, keeping the path").
//
// State: the path parameter s ∈ [0, s_end] (seconds of nominal time, control/trajectory.h)
// and its rate ṡ (1 = nominal speed). A mode sets the target rate:
//   kNominal  ṡ* = 1          kSlow     ṡ* = slow_ratio (0 < ratio < 1)
//   kStop     ṡ* = 0          kReverse  ṡ* = −reverse_ratio (back along the same path)
//   kReprise  ṡ* = 1, becomes kNominal once ṡ = 1
// Each step moves ṡ toward ṡ* with |s̈| <= max_acceleration (no overshoot: the last step
// lands exactly on ṡ*), then integrates s by the trapezoid (s += dt (ṡ_old + ṡ_new)/2), so
// the reference q̇_d = q′ṡ, q̈_d = q″ṡ² + q′s̈ stays continuous/bounded (the path keeps its
// geometry: only its timing changes).
// Path ends: s is clamped to [0, s_end] and ṡ set to 0 there (at_end()/at_start()). That
// step's s̈ is reported as the commanded (bounded) value, not the jump: harmless for the
// rest-to-rest paths of trajectory.h, whose q′ = q″ = 0 at both ends, so q̇_d, q̈_d are 0
// whatever ṡ does there.
//
// Bad input: set_params() validates (max_acceleration > 0, ratios in range, s_end >= 0),
// step() rejects dt <= 0 (kBadSampleTime); then nothing changes.
#pragma once

#include <momenta/contract.h>
#include <momenta/faults.h>
#include <momenta/input_checks.h>
#include <momenta/scalar.h>

#include <cstdint>

namespace momenta {

enum class TimeScalingMode : std::uint8_t { kNominal = 0, kSlow, kStop, kReverse, kReprise };

inline const char* to_string(TimeScalingMode m) {
  switch (m) {
    case TimeScalingMode::kNominal: return "nominal";
    case TimeScalingMode::kSlow: return "slow";
    case TimeScalingMode::kStop: return "stop";
    case TimeScalingMode::kReverse: return "reverse";
    case TimeScalingMode::kReprise: return "reprise";
  }
  return "invalid";
}

template <class S = double>
class TimeScaling {
 public:
  struct Params {
    S max_acceleration_per_s = scalar::from_double<S>(2.0);  // |s̈| bound [1/s], > 0
    S slow_ratio = scalar::from_double<S>(0.3);              // (0, 1)
    S reverse_ratio = scalar::from_double<S>(0.3);           // (0, 1]
    S s_end = S(0);                                          // >= 0, the path's length
    Status validate(FaultWord* faults = nullptr) const {
      bool ok = checks::positive_finite(max_acceleration_per_s);
      ok = ok && checks::positive_finite(slow_ratio) && slow_ratio < S(1);
      ok = ok && checks::positive_finite(reverse_ratio) && !(S(1) < reverse_ratio);
      ok = ok && checks::non_negative_finite(s_end);
      return contract::report(ok ? 0u : fault::kBadGain, faults);
    }
  };

  explicit TimeScaling(const Params& params = Params{}) { set_params(params); }
  // Stores and validates; keeps s, ṡ (a new s_end clamps s on the next step).
  Status set_params(const Params& params, FaultWord* faults = nullptr) {
    return contract::store_params(params_, param_bits_, params, faults);
  }
  const Params& params() const { return params_; }

  // s := s0 (clamped), ṡ := s_dot0, mode nominal.
  void reset(S s0 = S(0), S s_dot0 = S(1)) {
    s_ = s0;
    s_dot_ = s_dot0;
    s_ddot_ = S(0);
    mode_ = TimeScalingMode::kNominal;
  }

  void nominal() { mode_ = TimeScalingMode::kNominal; }
  void slow() { mode_ = TimeScalingMode::kSlow; }
  void stop() { mode_ = TimeScalingMode::kStop; }
  void reverse() { mode_ = TimeScalingMode::kReverse; }
  void reprise() { mode_ = TimeScalingMode::kReprise; }
  TimeScalingMode mode() const { return mode_; }

  S target_rate() const {
    switch (mode_) {
      case TimeScalingMode::kSlow: return params_.slow_ratio;
      case TimeScalingMode::kStop: return S(0);
      case TimeScalingMode::kReverse: return -params_.reverse_ratio;
      case TimeScalingMode::kNominal:
      case TimeScalingMode::kReprise: break;
    }
    return S(1);
  }

  // One step of dt_s; returns kOk (s, ṡ, s̈ updated) or kInvalidParameter/kInvalidInput.
  Status step(S dt_s, FaultWord& faults) {
    if (contract::gate_params(param_bits_, faults) != Status::kOk) return Status::kInvalidParameter;
    if (contract::gate_sample_time(dt_s, faults) != Status::kOk) return Status::kInvalidInput;
    const S target = target_rate();
    const S max_change = params_.max_acceleration_per_s * dt_s;
    S change = target - s_dot_;
    change = scalar::min(scalar::max(change, -max_change), max_change);
    const S s_dot_old = s_dot_;
    s_dot_ = s_dot_ + change;
    s_ddot_ = change / dt_s;
    s_ = s_ + dt_s * scalar::from_double<S>(0.5) * (s_dot_old + s_dot_);
    if (mode_ == TimeScalingMode::kReprise && !(s_dot_ < S(1))) mode_ = TimeScalingMode::kNominal;
    if (s_ < S(0)) {
      s_ = S(0);
      s_dot_ = scalar::max(s_dot_, S(0));
    }
    if (params_.s_end < s_) {
      s_ = params_.s_end;
      s_dot_ = scalar::min(s_dot_, S(0));
    }
    return Status::kOk;
  }

  S s() const { return s_; }
  S s_dot() const { return s_dot_; }
  S s_ddot() const { return s_ddot_; }
  bool at_start() const { return !(S(0) < s_); }
  bool at_end() const { return !(s_ < params_.s_end); }
  bool stopped() const { return s_dot_ == S(0); }

 private:
  Params params_;
  S s_ = S(0), s_dot_ = S(1), s_ddot_ = S(0);
  TimeScalingMode mode_ = TimeScalingMode::kNominal;
  std::uint32_t param_bits_ = 0;
};

}  // namespace momenta
