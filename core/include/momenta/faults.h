// Momenta — the one place that defines status codes and fault bits.
//
// Every core function that can fail returns a Status and/or sets fault bits; functions
// that cannot fail return void. Fault words go onto CAN as-is (the status frame carries
// the raw 32-bit word), so bit positions are part of the interface: never renumber.
//
// THE FAILURE CONTRACT OF core/ (every class; its header lists its own cases in this form,
// tests/core/contract checks every class against it). Signatures, one form everywhere:
//   Status Params::validate(FaultWord* faults = nullptr) const;
//   Status set_params(const Params& p, FaultWord* faults = nullptr);
// A pointer (nullptr = "the caller only wants the Status"), so one declaration serves the
// configuration path that reports bits and the one that does not. Bits go into *faults
// (OR-ed, never cleared) and are kept by the class, which reports them again on every
// later update until valid parameters are set (momenta/contract.h does both).
//
//   kind of failure                               Status             fault bit(s)
//   --------------------------------------------  -----------------  -----------------------
//   a parameter out of range / not finite         kInvalidParameter  kBadGain (gains, rates,
//     (validate, set_params; and every update                         cut-offs), kBadThreshold
//     while the stored parameters are invalid)                        (limits, thresholds)
//   a configured period (Params::period_s) bad    kInvalidParameter  kBadSampleTime
//   the dt_s argument of an update <= 0 / NaN     kInvalidInput      kBadSampleTime
//   NaN/Inf in an input                           kInvalidInput      kNonFiniteInput
//   |q_k - q_{k-1}| beyond the jump limit         kInvalidInput      kPositionJump
//   an input beyond its sensor range              kInvalidInput      kSensorRange
//   an index argument out of range (body, joint)  kInvalidInput      kBadIndex
//   finite inputs whose result overflows          kInvalidInput      kResultOverflow
//   update before reset()/initialise()            kNotInitialised    kNotInitialised
//   a result exists but is numerically            kIllConditioned    kIllConditioned /
//     meaningless (singular J, diverged observer)                    kObserverDiverged
//   an estimate computed but not plausible        kIllConditioned    kEstimateRejected
//     (fit residual too large, no force, ...)
//   a Q-format value clipped                      kOk                kFixedPointSaturation
// Priority when several apply: the first row in the order parameters -> initialisation ->
// dt_s -> inputs -> result (a class that checks all inputs at once sets every bit it finds
// and reports the status of the first). On every failure the outputs are held (last valid
// value, zero before the first) and the internal memory is not advanced.
// A dt_s argument is a sample (the time between two readings), so a bad one is bad input:
// the next call with a good dt_s succeeds. A configured period is a parameter: it fails
// every update until set again. "Rejected" is not a Status of its own: what the caller
// must do (discard the estimate, keep the old one) is that of kIllConditioned; the bit
// kEstimateRejected says why.
#pragma once

#include <cstdint>

namespace momenta {

// Result of one update. kOk: outputs valid. Anything else: outputs held at their last
// valid value (or zero before the first), and the matching fault bit is set.
enum class Status : std::uint8_t {
  kOk = 0,
  kInvalidInput = 1,      // a bad sample: NaN/Inf, out of range, absurd jump, dt_s argument <= 0
  kInvalidParameter = 2,  // bad configuration: gain <= 0, period <= 0, bad threshold ordering
  kNotInitialised = 3,    // update() before reset()/initialise()
  kIllConditioned = 4,    // a result exists but is numerically meaningless
};

// Fault bits. 0..15: core (this library's algorithms); 16..31: platform and drivers.
namespace fault {
constexpr std::uint32_t kNonFiniteInput = 1u << 0;      // NaN or Inf in q, qd, tau, ...
constexpr std::uint32_t kPositionJump = 1u << 1;        // |q_k - q_{k-1}| beyond the limit
constexpr std::uint32_t kBadSampleTime = 1u << 2;       // dt_s <= 0 or not finite
constexpr std::uint32_t kBadGain = 1u << 3;             // a gain <= 0 or not finite
constexpr std::uint32_t kNotInitialised = 1u << 4;      // used before initialisation
constexpr std::uint32_t kFixedPointSaturation = 1u << 5;  // a Q-format value clipped
constexpr std::uint32_t kIllConditioned = 1u << 6;      // e.g. contact wrench from a singular J
constexpr std::uint32_t kObserverDiverged = 1u << 7;    // velocity observer error bound exceeded
constexpr std::uint32_t kSensorRange = 1u << 8;         // value outside its sensor range
constexpr std::uint32_t kBadThreshold = 1u << 9;        // threshold ordering/values invalid
constexpr std::uint32_t kEstimateRejected = 1u << 10;   // e.g. payload estimate not plausible
constexpr std::uint32_t kBadIndex = 1u << 11;           // an index argument (body, joint) out of range
constexpr std::uint32_t kResultOverflow = 1u << 12;     // finite inputs, result not finite
// 16..31 reserved for platform/drivers: missing/late frames, sequence gaps, bus-off,
// watchdog, dropped reports (see platform/ and drivers/ when they exist).
}  // namespace fault

// Configuration-time code (set_params, validate, default parameters, constructors that
// install parameters): runs once at start-up or on a configuration write, never in the
// control cycle, so it is compiled for size (GCC/Clang `cold`: optimised for size, kept
// out of line). On the Cortex-M7 image at -O3 this took the pipeline's set_params from
// 9,040 B of unrolled checks to a fraction of it (issue 10: flash <= 48 KiB).
#define MOMENTA_CONFIGURATION [[gnu::cold]]

// A fault word with a raw view for reporting.
struct FaultWord {
  std::uint32_t raw = 0;
  void set(std::uint32_t bits) { raw |= bits; }
  void clear(std::uint32_t bits) { raw &= ~bits; }
  bool has(std::uint32_t bits) const { return (raw & bits) != 0; }
  bool any() const { return raw != 0; }
};

}  // namespace momenta
