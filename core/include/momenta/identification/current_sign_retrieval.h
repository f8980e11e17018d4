// Momenta identification — retrieving the sign of motor currents measured as |i| only (seed:
// "Dynamic modeling KUKA KR5 Sixx R650": "identify signs of motor currents", "39/39
// segments of motor currents correctly handled (assign right +/-)"; Pennese et al., I-RIM
// 2021).
//
// A motor torque τ_m,j(t) is continuous, so its sign can change only where |τ_m,j| passes
// through zero: |τ_m,j| = k_t gear |i_j| splits into SEGMENTS inside which the sign is
// constant. A segment opens when the measured |τ_m,j| reaches the start level ε_on,j and
// closes at the first sample below the zero level ε_off,j ≤ ε_on,j; with ε_off above the
// noise bound of |τ_m| the true torque cannot cross zero inside a segment, and the gap
// ε_on − ε_off (hysteresis) keeps noise around the level from opening a new segment at
// every sample. One
// unknown sign s_k ∈ {−1, +1} per segment remains. The arm's motion carries it: the
// filtered total joint torque w of unsigned_current_residual.h (from p, Sᵀq̇, g and the
// encoders, no current) equals τ_m filtered in free motion, so the sign of a segment is the
// one that makes s_k |τ_m| agree with w over the whole segment:
//     s_k = sign C_k,   C_k = Σ_{t∈k} |τ_m(t)| w(t),
// the least-squares choice (min over s of Σ (s|τ_m| − w)² is the s maximising s C_k), with
// the confidence κ_k = |C_k| / Σ |τ_m||w| ∈ [0, 1] (1: w never disagrees in sign). A segment
// is decided by all its samples: the model error of w (a few % of τ, parameter and friction
// errors) and the filter's lag matter only where |w| is small, i.e. near the segment's ends,
// where |τ_m| ≥ ε weighs least. What this does NOT do: the seed's tree penalty-based search
// over sign assignments jointly with unknown dynamic parameters (here the nominal model
// is taken as known); it needs free motion (a contact biases w by τ_ext).
// Signed torques for identification: signed_torque() = s_k |τ_m| with the sign of the
// segment so far (online) or, after the run, segment(j, k).sign().
//
// Fixed capacity (kMaxSegments per joint), no heap; overflow is counted, never written.
#pragma once

#include <momenta/contract.h>
#include <momenta/faults.h>
#include <momenta/input_checks.h>
#include <momenta/robot_types.h>
#include <momenta/scalar.h>

#include <Eigen/Core>

#include <array>
#include <cstdint>

namespace momenta {

template <class Robot, class S = double, int kMaxSegments = 64>
class CurrentSignRetrieval {
 public:
  MOMENTA_ROBOT_TYPES(Robot, S);

  struct Segment {
    std::int32_t first_sample = 0;  // sample index (counted from reset) of the first |τ| >= ε_on
    std::int32_t last_sample = 0;
    S correlation = S(0);           // C_k = Σ |τ_m| w
    S magnitude_product = S(0);     // Σ |τ_m| |w|
    int sign() const { return correlation < S(0) ? -1 : 1; }
    S confidence() const { return magnitude_product > S(0) ? scalar::abs(correlation) / magnitude_product : S(0); }
  };

  struct Params {
    Vector zero_level_Nm = Vector::Zero();   // ε_off,j > 0: |τ_m,j| below it closes a segment
    Vector start_level_Nm = Vector::Zero();  // ε_on,j >= ε_off,j: |τ_m,j| at or above it opens one
    // kOk, or kInvalidParameter + kBadThreshold.
    Status validate(FaultWord* faults = nullptr) const {
      bool ok = true;
      for (int j = 0; j < kDof; ++j)
        ok = checks::positive_finite(zero_level_Nm(j)) && scalar::isfinite(start_level_Nm(j)) &&
             !(start_level_Nm(j) < zero_level_Nm(j)) && ok;
      return contract::report(ok ? 0u : fault::kBadThreshold, faults);
    }
  };

  explicit CurrentSignRetrieval(const Params& p = Params{}) { set_params(p); }

  Status set_params(const Params& p, FaultWord* faults = nullptr) {
    const Status st = contract::store_params(params_, param_bits_, p, faults);
    reset();
    return st;
  }

  void reset() {
    count_.fill(0);
    open_.fill(false);
    overflow_ = 0;
    sample_ = 0;
  }

  // One sample: |τ_m| (from |i|) and the total torque w at the same instant.
  Status update(const Vector& abs_tau_m, const Vector& total_torque, FaultWord& faults) {
    if (contract::gate_params(param_bits_, faults) != Status::kOk) return Status::kInvalidParameter;
    if (contract::gate_finite(checks::all_finite(abs_tau_m) && checks::all_finite(total_torque), faults) != Status::kOk)
      return Status::kInvalidInput;
    for (int j = 0; j < kDof; ++j) {
      const auto u = static_cast<std::size_t>(j);
      const S a = scalar::abs(abs_tau_m(j));
      if (a < params_.zero_level_Nm(j)) {
        open_[u] = false;  // a zero touch ends the segment
        signed_(j) = S(0);
        continue;
      }
      if (!open_[u]) {
        if (a < params_.start_level_Nm(j)) {
          signed_(j) = S(0);
          continue;
        }
        if (count_[u] >= kMaxSegments) {
          ++overflow_;
          signed_(j) = S(0);
          continue;
        }
        Segment fresh;
        fresh.first_sample = sample_;
        segments_[u][static_cast<std::size_t>(count_[u])] = fresh;
        ++count_[u];
        open_[u] = true;
      }
      Segment& s = segments_[u][static_cast<std::size_t>(count_[u] - 1)];
      s.last_sample = sample_;
      s.correlation += a * total_torque(j);
      s.magnitude_product += a * scalar::abs(total_torque(j));
      signed_(j) = S(s.sign()) * a;
    }
    ++sample_;
    return Status::kOk;
  }

  int segment_count(int joint) const { return count_[static_cast<std::size_t>(joint)]; }
  const Segment& segment(int joint, int k) const {
    return segments_[static_cast<std::size_t>(joint)][static_cast<std::size_t>(k)];
  }
  // s_k |τ_m| of the last sample with the sign of its segment so far; 0 at a zero touch.
  const Vector& signed_torque() const { return signed_; }
  int overflow() const { return overflow_; }  // segments that did not fit (not recorded)
  std::int32_t samples() const { return sample_; }

 private:
  Params params_;
  std::uint32_t param_bits_ = fault::kBadThreshold;  // until set_params
  std::array<std::array<Segment, static_cast<std::size_t>(kMaxSegments)>, static_cast<std::size_t>(kDof)> segments_{};
  std::array<int, static_cast<std::size_t>(kDof)> count_{};
  std::array<bool, static_cast<std::size_t>(kDof)> open_{};
  Vector signed_ = Vector::Zero();
  int overflow_ = 0;
  std::int32_t sample_ = 0;
};

}  // namespace momenta
