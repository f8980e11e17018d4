// Momenta — CAN catalogue identifiers: the id map (base, node, width), the message offsets
// and identify(). momenta.dbc lists the same ids for the default IdMap (base 0x100, node 0);
// generated_codec.h static_asserts every offset against the DBC.
#pragma once

#include <momenta/hal/can_frame.h>

#include <cstdint>

namespace momenta {
namespace can {

using platform::CanFrame;

// Capacity of every per-joint layout (7-DoF arms + one spare, e.g. a linear axis).
constexpr int kMaxJoints = 8;

// ---------------------------------------------------------------------------------------------
// Identifier map. id = base_id + node · kNodeStride + message offset. The defaults (base 0x100,
// node 0, standard ids) are the ids in momenta.dbc. Lower id = higher bus priority, so the
// collision event comes first, then the control-loop traffic, then the reports.
constexpr std::uint32_t kNodeStride = 0x20;
namespace offset {
constexpr std::uint32_t kCollisionEvent = 0x00;
constexpr std::uint32_t kJointStatesFd = 0x01;
constexpr std::uint32_t kJointState0 = 0x02;      // + joint, 0x02..0x09
constexpr std::uint32_t kJointCommandsFd = 0x0A;
constexpr std::uint32_t kJointCommand0 = 0x0B;    // + joint, 0x0B..0x12
constexpr std::uint32_t kResidualLo = 0x13;
constexpr std::uint32_t kResidualHi = 0x14;
constexpr std::uint32_t kResidualStreamFd = 0x15;
constexpr std::uint32_t kEnergyResidual = 0x16;
constexpr std::uint32_t kStatus = 0x17;
constexpr std::uint32_t kConfigWrite = 0x18;
constexpr std::uint32_t kConfigAck = 0x19;
constexpr std::uint32_t kBusBudget = 0x1A;
constexpr std::uint32_t kOperatorAck = 0x1B;
constexpr std::uint32_t kLast = kOperatorAck;  // 0x1C..0x1F free for later messages
}  // namespace offset
static_assert(offset::kLast < kNodeStride, "a node's messages stay inside its id block");

struct IdMap {
  std::uint32_t base_id = 0x100;  // id of node 0's first message
  std::uint8_t node = 0;          // several controllers on one bus: one block of 0x20 ids each
  bool extended = false;          // 29-bit identifiers
  bool fd_bit_rate_switch = true;  // FD frames sent with BRS (decode accepts either)

  constexpr std::uint32_t node_base() const { return base_id + std::uint32_t{node} * kNodeStride; }
  constexpr std::uint32_t id(std::uint32_t message_offset) const { return node_base() + message_offset; }
  // Every id of the block fits the 11-bit (or 29-bit) space. Computed in 64 bits: in 32 bits
  // a base id near 2^32 wraps (0xFFFFFFF0 + kStatus = 0x007) and the block would "fit" while
  // encode() emits ids outside it, colliding with high-priority ids (found by tests/fuzz).
  constexpr bool valid() const {
    const std::uint64_t last = std::uint64_t{base_id} + std::uint64_t{node} * kNodeStride + (kNodeStride - 1u);
    return last <= (extended ? 0x1FFFFFFFu : 0x7FFu);
  }
};

enum class MessageKind : std::uint8_t {
  kUnknown = 0,
  kCollisionEvent,
  kJointStatesFd,
  kJointState,
  kJointCommandsFd,
  kJointCommand,
  kResidualLo,
  kResidualHi,
  kResidualStreamFd,
  kEnergyResidual,
  kStatus,
  kConfigWrite,
  kConfigAck,
  kBusBudget,
  kOperatorAck,
};

struct Identified {
  MessageKind kind = MessageKind::kUnknown;
  int joint = -1;  // JointState / JointCommand: the joint in the id; else -1
};

// Which catalogue message a frame's identifier (and id width) names; kUnknown otherwise
// (also for error frames). Does not check the payload: decode() does.
constexpr Identified identify(const CanFrame& f, const IdMap& ids = IdMap{}) {
  if (f.error || f.extended != ids.extended || !ids.valid() || f.id < ids.node_base() ||
      f.id >= ids.node_base() + kNodeStride) {
    return Identified{};
  }
  const std::uint32_t o = f.id - ids.node_base();
  if (o == offset::kCollisionEvent) return Identified{MessageKind::kCollisionEvent, -1};
  if (o == offset::kJointStatesFd) return Identified{MessageKind::kJointStatesFd, -1};
  if (o >= offset::kJointState0 && o < offset::kJointState0 + kMaxJoints) {
    return Identified{MessageKind::kJointState, static_cast<int>(o - offset::kJointState0)};
  }
  if (o == offset::kJointCommandsFd) return Identified{MessageKind::kJointCommandsFd, -1};
  if (o >= offset::kJointCommand0 && o < offset::kJointCommand0 + kMaxJoints) {
    return Identified{MessageKind::kJointCommand, static_cast<int>(o - offset::kJointCommand0)};
  }
  if (o == offset::kResidualLo) return Identified{MessageKind::kResidualLo, -1};
  if (o == offset::kResidualHi) return Identified{MessageKind::kResidualHi, -1};
  if (o == offset::kResidualStreamFd) return Identified{MessageKind::kResidualStreamFd, -1};
  if (o == offset::kEnergyResidual) return Identified{MessageKind::kEnergyResidual, -1};
  if (o == offset::kStatus) return Identified{MessageKind::kStatus, -1};
  if (o == offset::kConfigWrite) return Identified{MessageKind::kConfigWrite, -1};
  if (o == offset::kConfigAck) return Identified{MessageKind::kConfigAck, -1};
  if (o == offset::kBusBudget) return Identified{MessageKind::kBusBudget, -1};
  if (o == offset::kOperatorAck) return Identified{MessageKind::kOperatorAck, -1};
  return Identified{};
}

}  // namespace can
}  // namespace momenta
