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

// Frames lost between two received counters (0: consecutive). Only meaningful for
// fewer than 255 lost frames in a row: a timeout catches longer outages.
constexpr std::uint8_t sequence_missing(std::uint8_t previous, std::uint8_t received) {
  return static_cast<std::uint8_t>(received - previous - 1u);
}

enum class SequenceCheck : std::uint8_t { kFirst, kInOrder, kGap, kRepeated };

// Receiver side: tracks one counter, sums the frames lost.
struct SequenceMonitor {
  bool seen = false;
  std::uint8_t last = 0;
  std::uint32_t missing_total = 0;  // frames lost (saturates at UINT32_MAX)
  std::uint32_t repeats = 0;

  SequenceCheck accept(std::uint8_t received) {
    if (!seen) {
      seen = true;
      last = received;
      return SequenceCheck::kFirst;
    }
    if (received == last) {
      if (repeats < UINT32_MAX) ++repeats;
      return SequenceCheck::kRepeated;
    }
    const std::uint8_t lost = sequence_missing(last, received);
    last = received;
    if (lost == 0u) return SequenceCheck::kInOrder;
    missing_total = (UINT32_MAX - missing_total < lost) ? UINT32_MAX : missing_total + lost;
    return SequenceCheck::kGap;
  }
};

}  // namespace can
}  // namespace momenta
