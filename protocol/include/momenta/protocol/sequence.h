// Momenta — sequence counters of the CAN catalogue's periodic messages: sender and receiver side.
#pragma once

#include <cstdint>

namespace momenta {
namespace can {

// Sequence counters. Every periodic message (and CollisionEvent) carries an 8-bit counter:
// +1 per frame of that message (per joint for the classic per-joint frames), wrapping
// 255 -> 0 by design (a counter, not a value: this is the one wrap the catalogue allows).
struct SequenceCounter {
  std::uint8_t next_value = 0;
  std::uint8_t next() { return next_value++; }
};

// Frames lost between two received counters (0: consecutive), modulo 256: the counter alone
// cannot tell 3 lost frames from 259.
constexpr std::uint8_t sequence_missing(std::uint8_t previous, std::uint8_t received) {
  return static_cast<std::uint8_t>(received - previous - 1u);
}

// Explicit wrap handling: the receiver's clock says how many frames were `due` since the
// previous one (elapsed time / period, or control cycles since the last sample; 0 = not
// known). The counter gives the loss modulo 256, the clock the multiple of 256: of the
// candidates mod + 256 k (k >= 0) the one nearest to due - 1 is taken, so a gap of any length
// is seen as long as the clock is within ±128 periods of the truth.
constexpr std::uint32_t sequence_missing(std::uint8_t previous, std::uint8_t received, std::uint32_t due) {
  const std::uint32_t mod = sequence_missing(previous, received);
  if (due <= mod + 1u) return mod;
  const std::uint32_t beyond = due - 1u - mod;  // frames due that the counter did not account for
  const std::uint32_t wraps = beyond / 256u + ((beyond % 256u) >= 128u ? 1u : 0u);
  return (UINT32_MAX - mod) / 256u < wraps ? UINT32_MAX : mod + 256u * wraps;
}

enum class SequenceCheck : std::uint8_t { kFirst, kInOrder, kGap, kRepeated };

// Receiver side: tracks one counter, sums the frames lost.
struct SequenceMonitor {
  bool seen = false;
  std::uint8_t last = 0;
  std::uint32_t missing_total = 0;  // frames lost (saturates at UINT32_MAX)
  std::uint32_t last_missing = 0;   // frames lost before the frame just accepted
  std::uint32_t repeats = 0;

  // `due`: frames due since the previous accepted one by the receiver's clock (1 = the next
  // frame on time; 0 = no clock: then gaps are seen modulo 256 only, as with the bare counter).
  // The same counter value again is a repeat unless the clock says at least 128 frames were
  // due (then it is a gap of 255 + 256 k).
  SequenceCheck accept(std::uint8_t received, std::uint32_t due = 0) {
    last_missing = 0;
    if (!seen) {
      seen = true;
      last = received;
      return SequenceCheck::kFirst;
    }
    if (received == last && due < 128u) {
      if (repeats < UINT32_MAX) ++repeats;
      return SequenceCheck::kRepeated;
    }
    const std::uint32_t lost = sequence_missing(last, received, due);
    last = received;
    if (lost == 0u) return SequenceCheck::kInOrder;
    last_missing = lost;
    missing_total = (UINT32_MAX - missing_total < lost) ? UINT32_MAX : missing_total + lost;
    return SequenceCheck::kGap;
  }
};

}  // namespace can
}  // namespace momenta
