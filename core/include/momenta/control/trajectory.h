// Momenta — reference paths for the controllers, parametrised by a path parameter s
// (seconds of NOMINAL time) so that a reaction can rescale time along the same geometric
// path (seed: "Reaction with time scaling": "timing law slows down, stops, possibly
// reverses (and then reprises)").
//
// Every path returns, at s ∈ [0, s_end], the position x(s) and its derivatives x′ = dx/ds,
// x″ = d²x/ds². With a timing law s(t) (reaction/time_scaling.h) the time derivatives are
//   ẋ = x′ ṡ,   ẍ = x″ ṡ² + x′ s̈
// and with ṡ ≡ 1 (nominal) the path is followed in its nominal time.
//
// Timing of every segment: the quintic rest-to-rest blend
//   σ(u) = 10u³ − 15u⁴ + 6u⁵,  u = (s − s_0)/T ∈ [0, 1],
//   σ(0) = 0, σ(1) = 1, σ′(0) = σ′(1) = σ″(0) = σ″(1) = 0,
// so x′ = x″ = 0 at both ends of each segment: joining segments, clamping s at the ends,
// or stopping the timing law at an end never makes the reference jump in velocity or
// acceleration. Outside [0, s_end] s is clamped (the path rests at its end points).
//
// Bad input: set()/append() validate (finite positions, duration > 0 and finite,
// capacity) and return kInvalidParameter + fault bits; evaluate() on an unset path returns
// kNotInitialised (+ fault::kNotInitialised), a non-finite s kInvalidInput
// (+ fault::kNonFiniteInput); the output is then left untouched.
#pragma once

#include <momenta/faults.h>
#include <momenta/input_checks.h>
#include <momenta/scalar.h>

#include <Eigen/Core>

#include <array>
#include <cstdint>

namespace momenta {

// One sample of a path at s: position, d/ds, d²/ds².
template <class V>
struct PathSample {
  V position = V::Zero();
  V d_ds = V::Zero();
  V d2_ds2 = V::Zero();
};

namespace trajectory_detail {

// σ, σ′, σ″ of the quintic blend at s within a segment starting at s0 of duration T
// (derivatives with respect to s, not u). s is clamped into the segment.
template <class S>
void quintic_blend(S s, S s0, S duration_s, S& sigma, S& dsigma_ds, S& d2sigma_ds2) {
  S u = (s - s0) / duration_s;
  u = scalar::min(scalar::max(u, S(0)), S(1));
  const S u2 = u * u;
  const S u3 = u2 * u;
  const S ten = scalar::from_double<S>(10.0), fifteen = scalar::from_double<S>(15.0),
          six = scalar::from_double<S>(6.0), thirty = scalar::from_double<S>(30.0),
          sixty = scalar::from_double<S>(60.0), hundred_twenty = scalar::from_double<S>(120.0);
  const S inv_T = S(1) / duration_s;
  sigma = u3 * (ten - fifteen * u + six * u2);
  dsigma_ds = u2 * (thirty - sixty * u + thirty * u2) * inv_T;
  d2sigma_ds2 = u * (sixty - scalar::from_double<S>(180.0) * u + hundred_twenty * u2) * inv_T * inv_T;
}

template <class S>
bool evaluate_gate(bool ready, S s, FaultWord& faults, Status& status) {
  if (!ready) {
    faults.set(fault::kNotInitialised);
    status = Status::kNotInitialised;
    return false;
  }
  if (!scalar::isfinite(s)) {
    faults.set(fault::kNonFiniteInput);
    status = Status::kInvalidInput;
    return false;
  }
  status = Status::kOk;
  return true;
}

// One rest-to-rest quintic segment from `from` by `delta` over [s0, s0 + duration_s],
// evaluated at s: x = from + σ delta, x′ = σ′ delta, x″ = σ″ delta. Every path is made of
// such segments, so the evaluation is written once.
template <class V, class S>
void blend_segment(S s, S s0, S duration_s, const V& from, const V& delta, V& x, V& dx_ds, V& d2x_ds2) {
  S sigma, d1, d2;
  quintic_blend(s, s0, duration_s, sigma, d1, d2);
  x = from + sigma * delta;
  dx_ds = d1 * delta;
  d2x_ds2 = d2 * delta;
}

// The reasons a segment is refused (header comment "Bad input"): kNonFiniteInput when its
// end points are not `finite`, kBadSampleTime for a duration <= 0 or not finite.
template <class S>
std::uint32_t segment_faults(bool finite, S duration_s) {
  std::uint32_t bits = 0;
  if (!finite) bits |= fault::kNonFiniteInput;
  if (!checks::positive_finite(duration_s)) bits |= fault::kBadSampleTime;
  return bits;
}

// A path of one segment x0 → x1 over [0, duration_s]: the joint quintic (V a joint vector)
// and the Cartesian line's position (V a 3-vector) are both exactly this.
template <class V, class S>
class SingleSegment {
 public:
  // kOk, or kInvalidParameter with kNonFiniteInput (`finite`: the caller's check of all its
  // inputs) or kBadSampleTime set in *faults; the path then stays unset.
  Status set(bool finite, const V& x0, const V& x1, S duration_s, FaultWord* faults) {
    const std::uint32_t bits = segment_faults(finite, duration_s);
    if (faults != nullptr) faults->set(bits);
    ready_ = bits == 0u;
    if (!ready_) return Status::kInvalidParameter;
    x0_ = x0;
    delta_ = x1 - x0;
    duration_s_ = duration_s;
    return Status::kOk;
  }
  bool ready() const { return ready_; }
  S s_end() const { return ready_ ? duration_s_ : S(0); }

  Status evaluate(S s, V& x, V& dx_ds, V& d2x_ds2, FaultWord& faults) const {
    Status status;
    if (!evaluate_gate(ready_, s, faults, status)) return status;
    blend_segment(s, S(0), duration_s_, x0_, delta_, x, dx_ds, d2x_ds2);
    return Status::kOk;
  }

 private:
  V x0_ = V::Zero(), delta_ = V::Zero();
  S duration_s_ = S(1);
  bool ready_ = false;
};

}  // namespace trajectory_detail

// q0 → q1 over duration_s, rest to rest: q(s) = q0 + σ(s)(q1 − q0).
template <class Robot, class S = double>
class JointQuintic {
 public:
  using Vector = typename Robot::template Vector<S>;
  using Sample = PathSample<Vector>;

  // kOk, or kInvalidParameter with kNonFiniteInput (q0/q1 not finite) or kBadSampleTime
  // (duration <= 0 or not finite) set in *faults; the path then stays unset.
  Status set(const Vector& q0, const Vector& q1, S duration_s, FaultWord* faults = nullptr) {
    return segment_.set(checks::all_finite(q0) && checks::all_finite(q1), q0, q1, duration_s, faults);
  }
  bool ready() const { return segment_.ready(); }
  S s_end() const { return segment_.s_end(); }

  Status evaluate(S s, Sample& out, FaultWord& faults) const {
    return segment_.evaluate(s, out.position, out.d_ds, out.d2_ds2, faults);
  }

 private:
  trajectory_detail::SingleSegment<Vector, S> segment_;
};

// A sequence of quintic rest-to-rest segments through waypoints, at most kCapacity
// segments (capacity lives in the type: no heap). Segment k runs from waypoint k to k+1 over
// its own duration; s_end is the sum of the durations. evaluate() finds the segment by a
// scan over all kCapacity slots (fixed work per call).
template <class Robot, class S = double, int kCapacity = 8>
class JointWaypoints {
 public:
  static_assert(kCapacity >= 1, "at least one segment");
  using Vector = typename Robot::template Vector<S>;
  using Sample = PathSample<Vector>;
  static constexpr int kMaxSegments = kCapacity;

  // Starts a new path at q_start (no segment yet: evaluate() returns q_start, rest).
  Status reset(const Vector& q_start, FaultWord* faults = nullptr) {
    count_ = 0;
    s_end_ = S(0);
    started_ = checks::all_finite(q_start);
    if (!started_) {
      if (faults != nullptr) faults->set(fault::kNonFiniteInput);
      return Status::kInvalidParameter;
    }
    start_ = q_start;
    return Status::kOk;
  }
  // Appends a segment to q_next over duration_s. kInvalidParameter with kNotInitialised
  // (no reset yet), kSensorRange (capacity full), kNonFiniteInput or kBadSampleTime; the
  // path is unchanged then.
  Status append(const Vector& q_next, S duration_s, FaultWord* faults = nullptr) {
    std::uint32_t bits = trajectory_detail::segment_faults(checks::all_finite(q_next), duration_s);
    if (!started_) bits |= fault::kNotInitialised;
    if (count_ >= kCapacity) bits |= fault::kSensorRange;
    if (faults != nullptr) faults->set(bits);
    if (bits != 0u) return Status::kInvalidParameter;
    const Vector& from = count_ == 0 ? start_ : end_[static_cast<std::size_t>(count_ - 1)];
    const std::size_t k = static_cast<std::size_t>(count_);
    begin_[k] = from;
    end_[k] = q_next;
    s_begin_[k] = s_end_;
    duration_[k] = duration_s;
    s_end_ = s_end_ + duration_s;
    ++count_;
    return Status::kOk;
  }
  int segment_count() const { return count_; }
  S s_end() const { return s_end_; }

  Status evaluate(S s, Sample& out, FaultWord& faults) const {
    Status status;
    if (!trajectory_detail::evaluate_gate(started_, s, faults, status)) return status;
    if (count_ == 0) {
      out.position = start_;
      out.d_ds.setZero();
      out.d2_ds2.setZero();
      return Status::kOk;
    }
    // The last segment whose start is <= s (segment 0 for s < 0).
    int k = 0;
    for (int i = 1; i < kCapacity; ++i) {
      const bool take = i < count_ && !(s < s_begin_[static_cast<std::size_t>(i)]);
      k = take ? i : k;
    }
    const std::size_t ks = static_cast<std::size_t>(k);
    const Vector delta = end_[ks] - begin_[ks];
    trajectory_detail::blend_segment(s, s_begin_[ks], duration_[ks], begin_[ks], delta, out.position, out.d_ds,
                                     out.d2_ds2);
    return Status::kOk;
  }

 private:
  Vector start_ = Vector::Zero();
  std::array<Vector, static_cast<std::size_t>(kCapacity)> begin_{}, end_{};
  std::array<S, static_cast<std::size_t>(kCapacity)> s_begin_{}, duration_{};
  S s_end_ = S(0);
  int count_ = 0;
  bool started_ = false;
};

// Tip position on a straight line p0 → p1 with quintic timing, orientation held at R
// (root frame): p(s) = p0 + σ(s)(p1 − p0), R(s) = R.
template <class Robot, class S = double>
class CartesianLine {
 public:
  using Vector3 = typename Robot::template Vector3<S>;
  using Matrix3 = Eigen::Matrix<S, 3, 3>;
  struct Sample {
    Vector3 position = Vector3::Zero();
    Vector3 d_ds = Vector3::Zero();
    Vector3 d2_ds2 = Vector3::Zero();
    Matrix3 rotation = Matrix3::Identity();  // constant along the line
  };

  Status set(const Vector3& p0, const Vector3& p1, const Matrix3& rotation, S duration_s,
             FaultWord* faults = nullptr) {
    bool finite = checks::all_finite(p0) && checks::all_finite(p1);
    for (int c = 0; c < 3; ++c) finite = checks::all_finite(Vector3(rotation.col(c))) && finite;
    const Status status = segment_.set(finite, p0, p1, duration_s, faults);
    if (status == Status::kOk) rotation_ = rotation;
    return status;
  }
  bool ready() const { return segment_.ready(); }
  S s_end() const { return segment_.s_end(); }

  Status evaluate(S s, Sample& out, FaultWord& faults) const {
    const Status status = segment_.evaluate(s, out.position, out.d_ds, out.d2_ds2, faults);
    if (status == Status::kOk) out.rotation = rotation_;
    return status;
  }

 private:
  trajectory_detail::SingleSegment<Vector3, S> segment_;
  Matrix3 rotation_ = Matrix3::Identity();
};

// Time-scaled joint reference from a path sample and the timing law (s, ṡ, s̈):
// q̇_d = q′ṡ, q̈_d = q″ṡ² + q′s̈. Cannot fail.
template <class V, class S>
void scale_in_time(const PathSample<V>& sample, S s_dot, S s_ddot, V& qd_d, V& qdd_d) {
  qd_d = sample.d_ds * s_dot;
  qdd_d = sample.d2_ds2 * (s_dot * s_dot) + sample.d_ds * s_ddot;
}

}  // namespace momenta
