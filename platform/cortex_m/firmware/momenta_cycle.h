// Momenta firmware — one control cycle of the collision pipeline, the same source on the
// target (platform/cortex_m/firmware, qemu-system-arm) and on the host (tools/firmware,
// the reference output the target is compared against).
//
// Per input sample: CollisionPipeline (core/include/momenta/pipeline/collision_pipeline.h)
// with the seed's default_params (K_I = 25/s, thresholds 5 % / 10 % of the URDF effort
// limits, isolation significance = the contact thresholds, observer gain 200/s: the header
// says why), at the inputs' sample period:
//   encoder q_k, motor torque tau_k held over (t_{k-1}, t_k]
//   -> observer qd_hat_k -> momentum residual r_k -> detector -> isolator -> record
// Sample 0 is the pipeline's initial sample (start(): observer at rest there, the residual
// anchors there), so every counted cycle (samples 1..N-1) runs the full pipeline.
//
// Velocity given (MOMENTA_FIRMWARE_VELOCITY_GIVEN=1, the "residual-only cycle"): the
// scripted exact velocity replaces the observer (step_with_velocity), the residual stage is
// one Robot::residual_terms instead of the observer's solve plus one Robot::cycle_terms.
//
// Determinism: the dynamics (cycle_terms / residual_terms and the solve, sin/cos by a quadrant
// table), the detector and the isolator are branch-free, and a rejected sample runs the same
// stages as an accepted one (collision_pipeline.h, "Rejected samples"), so the instruction
// count is the same every cycle; the scripted run has quadrant crossings and two rejected
// samples (scripted_rejects.h) to show it: tools/firmware/README.md.
// No heap, no I/O: formatting into a caller's buffer (format_record) is the only output.
#pragma once

#include "board.h"

#include <momenta/faults.h>
#include <momenta/fixed_point.h>  // before the pipeline: its templates must see the Fixed overloads
#include <momenta/pipeline/collision_pipeline.h>
#include <momenta/scalar.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>

#define MOMENTA_RECORD_OUTPUT [[gnu::cold]]

namespace momenta {
namespace firmware {

// The stage markers of the instruction count (board.h): one after each stage; the reports
// stage runs up to momenta_fw_cycle_end.
struct StageMarks {
  static void done(PipelineStage stage) {
    if (stage != PipelineStage::kReports) momenta_fw_stage_mark();
  }
};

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
  using Pipeline = CollisionPipeline<Robot, S, StageMarks>;

  // Installs the default parameters for the sample period and takes sample 0 (q0, tau0) as
  // the initial sample. False (and the fault bits) if the parameters or the sample are invalid.
  bool start(const Vector& q0, const Vector& tau0, S period_s, FaultWord& faults) {
    if (pipeline_.set_params(default_params<Robot, S>(period_s), &faults) != Status::kOk) return false;
    return pipeline_.step(q0, tau0, out_, faults) == Status::kOk;
  }

  // The same with the joint velocity given (no observer: the pipeline's step_with_velocity,
  // the image built with MOMENTA_FIRMWARE_VELOCITY_GIVEN=1).
  bool start_with_velocity(const Vector& q0, const Vector& qd0, const Vector& tau0, S period_s, FaultWord& faults) {
    if (pipeline_.set_params(default_params<Robot, S>(period_s), &faults) != Status::kOk) return false;
    return pipeline_.step_with_velocity(q0, qd0, tau0, out_, faults) == Status::kOk;
  }

  // One sample: q_k and the torque held over the interval that just ended.
  void step(std::int32_t k, const Vector& q, const Vector& tau, CycleRecord<Robot, S>& rec) {
    run(q, tau);
    record(k, rec);
  }
  void step_with_velocity(std::int32_t k, const Vector& q, const Vector& qd, const Vector& tau,
                          CycleRecord<Robot, S>& rec) {
    run_with_velocity(q, qd, tau);
    record(k, rec);
  }
  // The cycle alone (the single-core image's counted cycle): the pipeline's Output is the
  // cycle's report; record() copies it into a record for the text line afterwards.
  void run(const Vector& q, const Vector& tau) {
    FaultWord faults;
    pipeline_.step(q, tau, out_, faults);
  }
  void run_with_velocity(const Vector& q, const Vector& qd, const Vector& tau) {
    FaultWord faults;
    pipeline_.step_with_velocity(q, qd, tau, out_, faults);
  }
  void record(std::int32_t k, CycleRecord<Robot, S>& rec) const {
    rec.sample = k;
    rec.observer = out_.observer;
    rec.residual = out_.residual;
    rec.detector = out_.detector;
    rec.isolator = out_.isolator;
    rec.faults = out_.faults;
    rec.level = out_.detection.level;
    rec.severity = out_.detection.severity;
    rec.contact_joints = out_.detection.contact_joints;
    rec.isolated_body = out_.isolation.body;
    rec.r = out_.residual_Nm;
    rec.qd_hat = out_.velocity;
  }

 private:
  Pipeline pipeline_;
  typename Pipeline::Output out_;
};

// ---- Output records (one text line each; tools/firmware/README.md "Record format") ----
// Numbers: decimal integers; scalars as the hex digits of their IEEE-754 bits (16 digits
// for double, 8 for float), so the host can compare bit for bit and decode exactly.
// The formatting runs after momenta_fw_cycle_end (outside the counted cycle) and is the
// image's test output, not the product: compiled for size (`cold`, as the configuration
// path in faults.h), where -O3 had unrolled format_record to 3.4 KB of the M7 flash.
class LineWriter {
 public:
  static constexpr std::size_t kCapacity = 512;
  MOMENTA_RECORD_OUTPUT void clear() { length_ = 0; text_[0] = '\0'; }
  MOMENTA_RECORD_OUTPUT void put(const char* s) {
    while (*s != '\0') put_char(*s++);
  }
  MOMENTA_RECORD_OUTPUT void put_char(char c) {
    if (length_ + 1 < kCapacity) {
      text_[length_++] = c;
      text_[length_] = '\0';
    } else {
      overflow_ = true;  // reported by the caller (a truncated line would not parse)
    }
  }
  MOMENTA_RECORD_OUTPUT void put_int(std::int64_t value) {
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
  MOMENTA_RECORD_OUTPUT void put_hex(std::uint64_t value, int digits) {
    static const char kDigits[] = "0123456789abcdef";
    for (int i = digits - 1; i >= 0; --i) put_char(kDigits[(value >> (4 * i)) & 0xFu]);
  }
  MOMENTA_RECORD_OUTPUT void put_bits(double x) {
    std::uint64_t bits;
    std::memcpy(&bits, &x, sizeof bits);
    put_hex(bits, 16);
  }
  MOMENTA_RECORD_OUTPUT void put_bits(float x) {
    std::uint32_t bits;
    std::memcpy(&bits, &x, sizeof bits);
    put_hex(bits, 8);
  }
  // Q31.32: the raw two's complement integer (16 hex digits; value = raw * 2^-32).
  void put_bits(Q31_32 x) { put_hex(static_cast<std::uint64_t>(x.raw()), 16); }
  const char* c_str() const { return text_; }
  bool overflowed() const { return overflow_; }

 private:
  char text_[kCapacity] = {};
  std::size_t length_ = 0;
  bool overflow_ = false;
};

// "M <robot> <scalar> <dof> <samples> <contact sample> <contact body>\n": which inputs the run
// used, so the comparer refuses records of another robot or script (tools/firmware/compare.cpp).
MOMENTA_RECORD_OUTPUT inline void format_run_header(const char* robot, const char* scalar, int dof, int samples, int contact_sample,
                              int contact_body, LineWriter& line) {
  line.clear();
  line.put("M ");
  line.put(robot);
  line.put_char(' ');
  line.put(scalar);
  const int fields[4] = {dof, samples, contact_sample, contact_body};
  for (int v : fields) {
    line.put_char(' ');
    line.put_int(v);
  }
  line.put_char('\n');
}

// "<tag> <v_0 .. v_N-1>\n": a record of decimal integers ("T <k> <ticks>", the cycle's
// timer ticks; "S <peak> <reserve>", stack bytes), the same line for every image.
template <std::size_t N>
MOMENTA_RECORD_OUTPUT void format_int_record(const char* tag, const std::int64_t (&values)[N], LineWriter& line) {
  line.clear();
  line.put(tag);
  for (std::int64_t v : values) {
    line.put_char(' ');
    line.put_int(v);
  }
  line.put_char('\n');
}

// "E <cycles> <failed> <faults hex>\n": the run's end (cycles reported, cycles whose statuses
// are not as scripted: not kOk, or a scripted rejected sample not rejected (scripted_rejects.h);
// the OR of every cycle's fault word).
MOMENTA_RECORD_OUTPUT inline void format_end_record(int cycles, int failed, std::uint32_t faults, LineWriter& line) {
  line.clear();
  line.put("E ");
  line.put_int(cycles);
  line.put_char(' ');
  line.put_int(failed);
  line.put_char(' ');
  line.put_hex(faults, 8);
  line.put_char('\n');
}

// "X <bits_0 .. bits_N-1>\n": the generator's contact torque over the last interval, its IEEE
// bits copied (no arithmetic on the target).
template <std::size_t N>
MOMENTA_RECORD_OUTPUT void format_contact_torque_end(const unsigned long long (&bits)[N], LineWriter& line) {
  line.clear();
  line.put("X");
  for (unsigned long long b : bits) {
    line.put_char(' ');
    line.put_hex(b, 16);
  }
  line.put_char('\n');
}

// "C <k> <obs> <res> <det> <iso> <faults hex> <level> <severity> <body> <contact mask hex>
//  r <r_0 .. r_N-1> v <qd_hat_0 .. qd_hat_N-1>\n"
template <class Robot, class S>
MOMENTA_RECORD_OUTPUT void format_record(const CycleRecord<Robot, S>& rec, LineWriter& line) {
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
