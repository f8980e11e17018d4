// Momenta — the one place that defines status codes and fault bits.
//
// Every core function that can fail returns a Status and/or sets fault bits; functions
// that cannot fail return void. Fault words go onto CAN as-is (the status frame carries
// the raw 32-bit word), so bit positions are part of the interface: never renumber.
//
// The failure contract of core/ (every class; its header lists its own cases in the same
// form):
//   call / condition                       Status              fault bits        outputs
//   Params::validate()                     kOk | kInvalidParameter  kBadGain, kBadThreshold,
//                                                              kBadSampleTime (a period)   -
//   set_params(p) with p invalid           kInvalidParameter   as validate       stored; every
//                                                              (set again on     later update
//                                                              every update)     fails the same
//   update before reset()/initialise()     kNotInitialised     kNotInitialised   held
//   NaN/Inf input                          kInvalidInput       kNonFiniteInput   held
//   implausible input (jump, range)        kInvalidInput       kPositionJump /   held
//                                                              kSensorRange
//   result exists but is meaningless       kIllConditioned     kIllConditioned / held or flagged
//                                                              kObserverDiverged
//   Q-format value clipped                 kOk                 kFixedPointSaturation  valid
// Fault bits are only ever set in the caller's FaultWord, never cleared (the caller owns it).
// Not yet uniform (issue 10, item 2; left for a later change): set_params takes a
// `FaultWord*` in control/ and reaction/ but no word in estimation/, residuals/,
// detection/; validate takes `FaultWord&` in estimation/ and some detectors,
// `FaultWord* = nullptr` elsewhere (CollisionPipeline: `FaultWord&` for both); a bad dt_s
// is kInvalidParameter in estimation/, residuals/, detection/ but kInvalidInput in
// control/ and reaction/ (both set kBadSampleTime).
#pragma once

#include <cstdint>

namespace momenta {

// Result of one update. kOk: outputs valid. Anything else: outputs held at their last
// valid value (or zero before the first), and the matching fault bit is set.
enum class Status : std::uint8_t {
  kOk = 0,
  kInvalidInput = 1,      // NaN/Inf or out-of-range sensor value, absurd jump
  kInvalidParameter = 2,  // gain <= 0, sample time <= 0, bad threshold ordering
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
