// Momenta — what every generated encode/decode (generated_codec.h) shares: frame writer and
// reader in the message's scalar, the frame checks made before reading a signal, and the
// re-encode comparison that refuses reserved or unused bits. Hand-written, message-agnostic.
// No heap, no exceptions, no libm; a float codec touches no double.
#pragma once

#include <momenta/protocol/ids.h>
#include <momenta/protocol/signal.h>
#include <momenta/hal/can_frame.h>

#include <cstdint>

namespace momenta {
namespace can {

// Consistency rules beyond the layout: none by default; a message with rules has its own
// overload (codec_rules.h), found by argument-dependent lookup when encode() is instantiated.
template <class Msg>
constexpr CodecResult check_rules(const Msg&, const char* message) {
  return CodecResult{CodecStatus::kOk, message, nullptr, "ok"};
}

namespace detail {

// Accumulates puts/gets into one frame; after the first failure every call is a no-op.
struct FrameWriter {
  std::uint8_t* data;
  const char* message;
  CodecResult result{CodecStatus::kOk, message, nullptr, "ok"};
  template <class S>
  void physical(const SignalSpec& s, S scale, S offset, S v) {
    if (result.ok()) result = put_scaled(s, v, scale, offset, data, message);
  }
  void raw(const SignalSpec& s, std::int64_t v) {
    if (result.ok()) result = put_raw(s, v, data, message);
  }
};

struct FrameReader {
  const std::uint8_t* data;
  const char* message;
  CodecResult result{CodecStatus::kOk, message, nullptr, "ok"};
  template <class S>
  S physical(const SignalSpec& s, S scale, S offset) {
    S v = S(0);
    if (result.ok()) result = get_scaled(s, data, scale, offset, v, message);
    return v;
  }
  std::int64_t raw(const SignalSpec& s) {
    std::int64_t v = 0;
    if (result.ok()) result = get_raw(s, data, v, message);
    return v;
  }
};

inline CodecResult ok_result(const char* message) { return CodecResult{CodecStatus::kOk, message, nullptr, "ok"}; }

// A 64-bit counter (timestamps) as a raw count: above the signal's maximum it becomes
// raw_max + 1, which put_raw refuses (never wrapped, never clipped).
inline std::int64_t clamp_u64(std::uint64_t v, const SignalSpec& s) {
  return v > static_cast<std::uint64_t>(s.raw_max) ? s.raw_max + 1 : static_cast<std::int64_t>(v);
}

inline CodecResult begin_frame(CanFrame& f, const IdMap& ids, std::uint32_t message_offset, std::uint8_t length,
                               bool fd, const char* message) {
  if (!ids.valid()) return fail(CodecStatus::kBadIdMap, message, nullptr, "IdMap puts ids outside the id space");
  f = CanFrame{};
  f.id = ids.id(message_offset);
  f.extended = ids.extended;
  f.fd = fd;
  f.bit_rate_switch = fd && ids.fd_bit_rate_switch;
  f.length = length;
  return ok_result(message);
}

// Which member of a family of `members` consecutive ids from `first_offset` the frame's id
// names; -1 when none (check_frame then reports the wrong id). `ids` must be valid.
inline int family_member(const CanFrame& f, const IdMap& ids, std::uint32_t first_offset, std::uint32_t members) {
  if (f.error || f.extended != ids.extended || f.id < ids.id(first_offset) || f.id >= ids.id(first_offset) + members) {
    return -1;
  }
  return static_cast<int>(f.id - ids.id(first_offset));
}

// The checks every decode makes before reading a signal, in this order.
inline CodecResult check_frame(const CanFrame& f, const IdMap& ids, std::uint32_t message_offset,
                               std::uint8_t length, bool fd, const char* message) {
  if (!ids.valid()) return fail(CodecStatus::kBadIdMap, message, nullptr, "IdMap puts ids outside the id space");
  if (f.error) return fail(CodecStatus::kWrongFormat, message, nullptr, "error frame, not a message");
  if (!platform::valid_length(f)) return fail(CodecStatus::kMalformed, message, nullptr, "invalid CAN/CAN FD length");
  if (!platform::valid_id(f)) return fail(CodecStatus::kMalformed, message, nullptr, "identifier exceeds its id width");
  if (f.extended != ids.extended) {
    return fail(CodecStatus::kWrongFormat, message, nullptr, "standard/extended id width differs from the IdMap");
  }
  if (f.id != ids.id(message_offset)) return fail(CodecStatus::kWrongId, message, nullptr, "identifier is not this message's");
  if (f.fd != fd) {
    return fail(CodecStatus::kWrongFormat, message, nullptr,
                fd ? "classic frame for a CAN FD message" : "CAN FD frame for a classic message");
  }
  if (f.length != length) return fail(CodecStatus::kWrongLength, message, nullptr, "payload length differs from the message's");
  return ok_result(message);
}

// After a successful read: the frame must be exactly what encoding the result gives, so no
// reserved bit, unused slot or padding byte is set (a sender bug or a corrupted frame).
inline bool same_payload(const CanFrame& a, const CanFrame& b) {
  if (a.length != b.length) return false;
  for (unsigned i = 0; i < a.length; ++i) {
    if (a.data[i] != b.data[i]) return false;
  }
  return true;
}

inline CodecResult unused_bits_set(const char* message) {
  return fail(CodecStatus::kMalformed, message, nullptr, "reserved, unused or padding bits are not zero");
}

inline CodecResult check_joint_count(int n, const char* message) {
  if (n < 1 || n > kMaxJoints) return fail(CodecStatus::kBadIndex, message, "joint_count", "joint count outside 1..8");
  return ok_result(message);
}

// Shared tail of every decode: re-encode the result and require the same payload bytes.
template <class Msg>
CodecResult finish_decode(const CanFrame& f, const Msg& decoded, Msg& out, const IdMap& ids, const char* name) {
  CanFrame again;
  const CodecResult r = encode(decoded, again, ids);
  if (!r.ok()) return r;  // an inconsistency the field checks caught (e.g. detected vs level)
  if (!same_payload(f, again)) return unused_bits_set(name);
  out = decoded;
  return ok_result(name);
}

}  // namespace detail
}  // namespace can
}  // namespace momenta
