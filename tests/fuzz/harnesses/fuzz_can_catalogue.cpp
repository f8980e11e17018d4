// Every CAN catalogue decoder (protocol/include/momenta/protocol/catalogue.h).
// Input layout: [0..3] IdMap base id (LE), [4] node, [5] flags (bit0 extended ids, bit1 FD
// BRS; frame: bit2 extended, bit3 fd, bit4 brs, bit5 error), [6..9] frame id (LE),
// [10] length, then the payload. When a decode succeeds:
//   encode(decoded) must succeed and give the same frame (id, format, length, payload;
//   BRS excepted: decode accepts either), that frame's id must be a valid CAN id, and
//   decode(encode(decoded)) must succeed and re-encode to the same frame again.
// And with any IdMap, a successful encode gives a valid CAN id inside the map's block.
#include "fuzz_support.h"

#include <momenta/protocol/catalogue.h>

#include <cstring>

namespace can = momenta::can;
using momenta::platform::CanFrame;

namespace {

bool same_frame(const CanFrame& a, const CanFrame& b) {
  return a.id == b.id && a.extended == b.extended && a.fd == b.fd && a.error == b.error &&
         a.length == b.length && std::memcmp(a.data, b.data, a.length) == 0;
}

template <class Msg>
void round_trip(const CanFrame& f, const can::IdMap& ids) {
  Msg m;
  if (!can::decode(f, m, ids).ok()) return;
  CanFrame again;
  if (!can::encode(m, again, ids).ok()) fuzz::fail("encode(decode(frame)) failed");
  if (!same_frame(f, again)) fuzz::fail("encode(decode(frame)) differs from frame");
  if (!momenta::platform::valid_id(again) || !momenta::platform::valid_length(again))
    fuzz::fail("a decoded frame re-encodes to an invalid CAN id or length");
  Msg m2;
  if (!can::decode(again, m2, ids).ok()) fuzz::fail("decode(encode(decode(frame))) failed");
  CanFrame third;
  if (!can::encode(m2, third, ids).ok() || !same_frame(again, third))
    fuzz::fail("second round trip differs");
}

std::uint32_t le32(const std::uint8_t* p) {
  return std::uint32_t{p[0]} | std::uint32_t{p[1]} << 8 | std::uint32_t{p[2]} << 16 | std::uint32_t{p[3]} << 24;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 11) return -1;
  can::IdMap ids;
  ids.base_id = le32(data);
  ids.node = data[4];
  ids.extended = (data[5] & 1u) != 0;
  ids.fd_bit_rate_switch = (data[5] & 2u) != 0;
  CanFrame f;
  f.extended = (data[5] & 4u) != 0;
  f.fd = (data[5] & 8u) != 0;
  f.bit_rate_switch = (data[5] & 16u) != 0;
  f.error = (data[5] & 32u) != 0;
  f.id = le32(data + 6);
  f.length = data[10];
  const std::size_t n = size - 11 < CanFrame::kMaxFdLength ? size - 11 : CanFrame::kMaxFdLength;
  std::memcpy(f.data, data + 11, n);

  (void)can::identify(f, ids);
  // Encode side: whatever IdMap, a successful encode puts a valid CAN id inside the map's
  // own block on the bus (identify() with the same map names the message again); an IdMap
  // whose block wraps the 32-bit id arithmetic must be refused by valid().
  CanFrame status_frame;
  if (can::encode(can::Status{}, status_frame, ids).ok() &&
      (!momenta::platform::valid_id(status_frame) || can::identify(status_frame, ids).kind != can::MessageKind::kStatus))
    fuzz::fail("encode(Status) with this IdMap produced an id outside the map's block");
  CanFrame ack_frame;
  if (can::encode(can::ConfigAck{}, ack_frame, ids).ok() &&
      (!momenta::platform::valid_id(ack_frame) || can::identify(ack_frame, ids).kind != can::MessageKind::kConfigAck))
    fuzz::fail("encode(ConfigAck) with this IdMap produced an id outside the map's block");
  round_trip<can::JointState>(f, ids);
  round_trip<can::BusBudget>(f, ids);
  round_trip<can::JointStatesFd>(f, ids);
  round_trip<can::JointCommand>(f, ids);
  round_trip<can::JointCommandsFd>(f, ids);
  round_trip<can::ResidualBlock>(f, ids);
  round_trip<can::ResidualStreamFd>(f, ids);
  round_trip<can::EnergyResidual>(f, ids);
  round_trip<can::CollisionEvent>(f, ids);
  round_trip<can::Status>(f, ids);
  round_trip<can::OperatorAck>(f, ids);
  round_trip<can::ConfigWrite>(f, ids);
  round_trip<can::ConfigAck>(f, ids);
  return 0;
}
