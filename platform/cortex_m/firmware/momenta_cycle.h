// Momenta firmware — one control cycle of the collision pipeline, the same source on the
// target (platform/cortex_m/firmware, qemu-system-arm) and on the host (tools/firmware,
// the reference output the target is compared against).
//
// Per input sample (seed: "Monitoring collisions", "Momentum-based isolation of
// collisions"; core/README.md for the data flow):
//   encoder q_k, motor torque tau_k held over (t_{k-1}, t_k]
//   -> ReducedOrderVelocityObserver   qd_hat_k            (seed, last slide)
//   -> MomentumResidual               r_k ~ tau_K filtered by K_I / (s + K_I)
//   -> CollisionDetector              contact / collision level, severity, joint masks
//   -> CollisionIsolator              last significant joint = the body hit
// Parameters: observer gain 50/s (core default), K_I = 25/s for every joint (the seed's
// rule of thumb), detector thresholds 5 % (contact) and 10 % (collision) of the URDF
// effort limits (the seed's "5-10 % of the rated torque with K_I = 25"), isolation
// significance = the contact thresholds.
//
// Determinism: the dynamics (forward dynamics, M, g, S^T qd) are branch-free, so the
// instruction count per cycle depends only on the detector's state (which level is
// asserted: a few tens of instructions) and on the first cycle, where the residual anchors
// its memory instead of filtering (about 520 fewer): tools/firmware/README.md.
// No heap, no I/O: formatting into a caller's buffer (format_record) is the only output.
#pragma once

#include <momenta/detection/collision_detector.h>
#include <momenta/detection/isolation.h>
#include <momenta/estimation/reduced_order_velocity_observer.h>
#include <momenta/faults.h>
#include <momenta/residuals/momentum_residual.h>
#include <momenta/scalar.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>

namespace momenta {
namespace firmware {

// A double table converted to S at compile time (a constexpr variable is never converted
// at run time: no software double arithmetic on a single-precision FPU).
template <class S, std::size_t N>
constexpr std::array<S, N> to_scalar(const std::array<double, N>& values) {
  std::array<S, N> out{};
  for (std::size_t i = 0; i < N; ++i) out[i] = static_cast<S>(values[i]);
  return out;
}

// What one cycle produced (the fields of a "C" record, format_record below).
template <class Robot, class S>
struct CycleRecord {
  using Vector = typename Robot::template Vector<S>;
  std::int32_t sample = 0;
  Status observer = Status::kOk;
  Status residual = Status::kOk;
  Status detector = Status::kOk;
  Status isolator = Status::kOk;
  std::uint32_t faults = 0;     // this cycle's fault bits (faults.h)
  ContactLevel level = ContactLevel::kNone;
  int severity = 0;
  int isolated_body = -1;       // -1: no significant residual
  std::uint32_t contact_joints = 0;
  Vector r = Vector::Zero();    // momentum residual [Nm]
  Vector qd_hat = Vector::Zero();  // observer velocity [rad/s]
  bool ok() const {
    return observer == Status::kOk && residual == Status::kOk && detector == Status::kOk &&
           isolator == Status::kOk;
  }
};

template <class Robot, class S>
class Cycle {
 public:
  using Vector = typename Robot::template Vector<S>;
  static constexpr int kDof = Robot::kDof;

  Cycle() {
    constexpr auto rated = to_scalar<S>(Robot::kEffortLimit);
    const S contact_fraction = scalar::from_double<S>(0.05);
    const S collision_fraction = scalar::from_double<S>(0.10);
    typename CollisionDetector<Robot, S>::Params dp;
    for (int j = 0; j < kDof; ++j) {
      dp.cruising.contact(j) = contact_fraction * rated[static_cast<std::size_t>(j)];
      dp.cruising.collision(j) = collision_fraction * rated[static_cast<std::size_t>(j)];
    }
    // σ is not used (kMomentumOnly) but validated: any ordered positive pair.
    dp.cruising.sigma_contact = scalar::from_double<S>(1.0);
    dp.cruising.sigma_collision = scalar::from_double<S>(2.0);
    dp.accelerating = dp.cruising;
    detector_params_ok_ = detector_.set_params(dp) == Status::kOk;
    typename CollisionIsolator<Robot, S>::Params ip;
    ip.significance_threshold = dp.cruising.contact;
    isolator_params_ok_ = isolator_.set_params(ip) == Status::kOk;
    residual_params_ok_ =
        residual_.set_params(MomentumResidual<Robot, S>::Params::uniform(scalar::from_double<S>(25.0))) ==
        Status::kOk;
  }

  // Starts at the first encoder reading, at rest. False (and the fault bits) if the
  // configuration or q0 is invalid.
  bool reset(const Vector& q0, FaultWord& faults) {
    residual_.reset();
    detector_.reset();
    const bool observer_ok = observer_.reset(q0, Vector::Zero(), faults) == Status::kOk;
    return observer_ok && detector_params_ok_ && isolator_params_ok_ && residual_params_ok_;
  }

  // One sample: q_k and the torque held over the interval that just ended.
  void step(std::int32_t k, const Vector& q, const Vector& tau, S dt_s, CycleRecord<Robot, S>& out) {
    FaultWord faults;
    out.sample = k;
    out.observer = observer_.update(q, tau, dt_s, faults);
    out.residual = residual_.update(q, observer_.velocity(), tau, dt_s, faults);
    out.detector = detector_.update(residual_.residual(), MotionPhase::kCruising, faults);
    out.isolator = isolator_.update(residual_.residual(), faults);
    out.faults = faults.raw;
    const auto& d = detector_.output();
    out.level = d.level;
    out.severity = d.severity;
    out.contact_joints = d.contact_joints;
    out.isolated_body = isolator_.result().body;
    out.r = residual_.residual();
    out.qd_hat = observer_.velocity();
  }

 private:
  ReducedOrderVelocityObserver<Robot, S> observer_;
  MomentumResidual<Robot, S> residual_;
  CollisionDetector<Robot, S> detector_;
  CollisionIsolator<Robot, S> isolator_;
  bool detector_params_ok_ = false;
  bool isolator_params_ok_ = false;
  bool residual_params_ok_ = false;
};

// ---- Output records (one text line each; tools/firmware/README.md "Record format") ----
// Numbers: decimal integers; scalars as the hex digits of their IEEE-754 bits (16 digits
// for double, 8 for float), so the host can compare bit for bit and decode exactly.
class LineWriter {
 public:
  static constexpr std::size_t kCapacity = 512;
  void clear() { length_ = 0; text_[0] = '\0'; }
  void put(const char* s) {
    while (*s != '\0') put_char(*s++);
  }
  void put_char(char c) {
    if (length_ + 1 < kCapacity) {
      text_[length_++] = c;
      text_[length_] = '\0';
    } else {
      overflow_ = true;  // reported by the caller (a truncated line would not parse)
    }
  }
  void put_int(std::int64_t value) {
    char digits[24];
    int n = 0;
    const bool negative = value < 0;
    std::uint64_t magnitude = negative ? 0u - static_cast<std::uint64_t>(value) : static_cast<std::uint64_t>(value);
    do {
      digits[n++] = static_cast<char>('0' + static_cast<int>(magnitude % 10u));
      magnitude /= 10u;
    } while (magnitude != 0u);
    if (negative) put_char('-');
    while (n > 0) put_char(digits[--n]);
  }
  void put_hex(std::uint64_t value, int digits) {
    static const char kDigits[] = "0123456789abcdef";
    for (int i = digits - 1; i >= 0; --i) put_char(kDigits[(value >> (4 * i)) & 0xFu]);
  }
  void put_bits(double x) {
    std::uint64_t bits;
    std::memcpy(&bits, &x, sizeof bits);
    put_hex(bits, 16);
  }
  void put_bits(float x) {
    std::uint32_t bits;
    std::memcpy(&bits, &x, sizeof bits);
    put_hex(bits, 8);
  }
  const char* c_str() const { return text_; }
  bool overflowed() const { return overflow_; }

 private:
  char text_[kCapacity] = {};
  std::size_t length_ = 0;
  bool overflow_ = false;
};

// "C <k> <obs> <res> <det> <iso> <faults hex> <level> <severity> <body> <contact mask hex>
//  r <r_0 .. r_N-1> v <qd_hat_0 .. qd_hat_N-1>\n"
template <class Robot, class S>
void format_record(const CycleRecord<Robot, S>& rec, LineWriter& line) {
  line.clear();
  line.put("C ");
  line.put_int(rec.sample);
  const Status statuses[4] = {rec.observer, rec.residual, rec.detector, rec.isolator};
  for (Status s : statuses) {
    line.put_char(' ');
    line.put_int(static_cast<int>(s));
  }
  line.put_char(' ');
  line.put_hex(rec.faults, 8);
  line.put_char(' ');
  line.put_int(static_cast<int>(rec.level));
  line.put_char(' ');
  line.put_int(rec.severity);
  line.put_char(' ');
  line.put_int(rec.isolated_body);
  line.put_char(' ');
  line.put_hex(rec.contact_joints, 8);
  line.put(" r");
  for (int j = 0; j < Robot::kDof; ++j) {
    line.put_char(' ');
    line.put_bits(rec.r(j));
  }
  line.put(" v");
  for (int j = 0; j < Robot::kDof; ++j) {
    line.put_char(' ');
    line.put_bits(rec.qd_hat(j));
  }
  line.put_char('\n');
}

}  // namespace firmware
}  // namespace momenta
