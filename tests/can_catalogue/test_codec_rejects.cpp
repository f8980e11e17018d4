// The decoders reject what is not a valid catalogue frame, with a reason, and leave the
// output untouched: wrong id, wrong id width, classic/FD mismatch, error frames, wrong length,
// invalid CAN lengths, raw counts outside a signal's range, undefined codes, reserved and
// padding bits set. Also the IdMap (node blocks, extended ids, invalid maps) and identify().
#include "catalogue_cases.h"

#include <cstring>
#include <random>

#include <CppUTest/TestHarness.h>

using namespace catalogue_test;
using momenta::can::CodecStatus;
using momenta::platform::CanFrame;

namespace {

template <class M>
CanFrame valid_frame(const MessageCase<M>& c, std::uint64_t seed = 1) {
  std::mt19937_64 rng(seed);
  CanFrame f;
  const auto r = momenta::can::encode(random_message(c, rng), f);
  CHECK_TEXT(r.ok(), c.dbc_name.c_str());
  return f;
}

// Decodes `f` into a message pre-set to a marker and checks the status and that the message
// was not touched on failure.
template <class M>
momenta::can::DecodeResult decode_expect(const MessageCase<M>& c, const CanFrame& f, CodecStatus expected,
                                         const momenta::can::IdMap& ids = momenta::can::IdMap{}) {
  std::mt19937_64 rng(99);
  const M marker = random_message(c, rng);
  M out = marker;
  const auto r = momenta::can::decode(f, out, ids);
  CHECK_TEXT(r.status == expected, (c.dbc_name + ": expected '" + momenta::can::to_string(expected) + "', got '" +
                                    momenta::can::to_string(r.status) + "' (" + r.reason + ")")
                                       .c_str());
  if (!r.ok()) {
    CanFrame a, b;
    CHECK(momenta::can::encode(marker, a, ids).ok() == momenta::can::encode(out, b, ids).ok());
    CHECK_TEXT(std::memcmp(a.data, b.data, sizeof a.data) == 0, (c.dbc_name + ": output written on failure").c_str());
    CHECK(r.reason != nullptr && std::strlen(r.reason) > 0);
    CHECK(r.message != nullptr && std::strlen(r.message) > 0);
  }
  return r;
}

struct FrameLevelRejects {
  int* checked;
  template <class M>
  void operator()(const MessageCase<M>& c) {
    const CanFrame good = valid_frame(c);
    decode_expect(c, good, CodecStatus::kOk);

    CanFrame f = good;
    f.id = good.id + 0x40;  // another node's block
    decode_expect(c, f, CodecStatus::kWrongId);

    f = good;
    f.extended = true;
    decode_expect(c, f, CodecStatus::kWrongFormat);

    f = good;
    f.error = true;
    decode_expect(c, f, CodecStatus::kWrongFormat);

    f = good;
    f.fd = !good.fd;
    if (f.fd && f.length > 8) f.length = 8;  // keep it a valid frame of the other kind
    if (!f.fd) f.length = 8;
    decode_expect(c, f, good.fd ? CodecStatus::kWrongFormat : CodecStatus::kWrongFormat);

    f = good;
    f.length = static_cast<std::uint8_t>(good.length - 1);
    if (good.fd) f.length = 48 == good.length ? 32 : 48;
    decode_expect(c, f, CodecStatus::kWrongLength);

    f = good;
    f.length = good.fd ? 13 : 9;  // not a CAN (FD) length at all
    decode_expect(c, f, CodecStatus::kMalformed);

    f = good;
    f.id = 0x800;  // beyond 11 bits
    decode_expect(c, f, CodecStatus::kMalformed);
    *checked += 8;
  }
};

// Every bit of the payload that no signal uses must be zero: flip each such bit and expect
// kMalformed; flip a used bit and expect either success (another valid value) or a range error.
struct UnusedBits {
  int* checked;
  template <class M>
  void operator()(const MessageCase<M>& c) {
    const CanFrame good = valid_frame(c, 5);
    std::vector<bool> used(8u * good.length, false);
    for (const Field<M>& fld : c.fields) {
      for (unsigned b = 0; b < fld.spec.bits; ++b) used[fld.spec.start + b] = true;
    }
    for (unsigned b = 0; b < used.size(); ++b) {
      CanFrame f = good;
      f.data[b / 8] = static_cast<std::uint8_t>(f.data[b / 8] ^ (1u << (b % 8)));
      if (!used[b]) {
        const auto r = decode_expect(c, f, CodecStatus::kMalformed);
        STRCMP_EQUAL("reserved, unused or padding bits are not zero", r.reason);
        ++*checked;
      } else {
        M out;
        const auto r = momenta::can::decode(f, out);
        CHECK_TEXT(r.ok() || r.status == CodecStatus::kOutOfRange || r.status == CodecStatus::kMalformed,
                   (c.dbc_name + " bit " + std::to_string(b)).c_str());
      }
    }
  }
};

// Raw counts just outside each signal's range (when the field width allows them) are rejected
// by the decoder with the signal's name.
struct RawOutOfRange {
  int* checked;
  template <class M>
  void operator()(const MessageCase<M>& c) {
    const CanFrame good = valid_frame(c, 9);
    for (const Field<M>& fld : c.fields) {
      const SignalSpec& s = fld.spec;
      const std::int64_t lowest = s.is_signed ? -(std::int64_t{1} << (s.bits - 1)) : 0;
      const std::int64_t highest = s.is_signed ? (std::int64_t{1} << (s.bits - 1)) - 1
                                               : (s.bits >= 63 ? INT64_MAX : (std::int64_t{1} << s.bits) - 1);
      for (std::int64_t raw : {s.raw_min - 1, s.raw_max + 1}) {
        if (raw < lowest || raw > highest) continue;  // the width cannot express it
        CanFrame f = good;
        momenta::can::detail::put_bits(f.data, s.start, s.bits, static_cast<std::uint64_t>(raw));
        const auto r = decode_expect(c, f, CodecStatus::kOutOfRange);
        STRCMP_EQUAL(s.name, r.signal);
        ++*checked;
      }
    }
  }
};

}  // namespace

TEST_GROUP(CatalogueRejects){};

TEST(CatalogueRejects, WrongIdFormatLengthAndInvalidFramesForEveryMessage) {
  int checked = 0;
  for_each_case(FrameLevelRejects{&checked});
  CHECK(checked > 100);
}

TEST(CatalogueRejects, ReservedUnusedAndPaddingBitsMakeAFrameMalformed) {
  int checked = 0;
  for_each_case(UnusedBits{&checked});
  CHECK(checked > 200);  // e.g. JointCommandsFd has 14 padding bytes, JointCommand 4 reserved bits
}

TEST(CatalogueRejects, RawCountsOutsideTheRangeAreRejectedWithTheSignalName) {
  int checked = 0;
  for_each_case(RawOutOfRange{&checked});
  CHECK(checked > 50);  // e.g. the most negative code of every signed field, mode 5..15
}

TEST(CatalogueRejects, InconsistentCollisionEventIsMalformed) {
  const auto c = collision_event_case();
  momenta::can::CollisionEvent e;
  e.level = momenta::can::EventLevel::kCollision;
  e.detected = true;
  e.severity = 2;
  CanFrame f;
  CHECK(momenta::can::encode(e, f).ok());
  CanFrame g = f;
  g.data[0] = static_cast<std::uint8_t>(g.data[0] & ~1u);  // detected = 0 with level collision
  const auto r = decode_expect(c, g, CodecStatus::kMalformed);
  STRCMP_EQUAL("detected", r.signal);
  g = f;
  momenta::can::detail::put_bits(g.data, momenta::can::layout::CollisionEvent::severity.start, 3, 0);  // severity 0
  STRCMP_EQUAL("severity", decode_expect(c, g, CodecStatus::kMalformed).signal);
}

TEST(CatalogueRejects, IdMapMovesTheBlockAndRejectsIdsOutsideTheIdSpace) {
  momenta::can::IdMap node2;
  node2.node = 2;
  momenta::can::Status s;
  s.sequence = 7;
  CanFrame f;
  CHECK(momenta::can::encode(s, f, node2).ok());
  CHECK_EQUAL(0x100u + 2u * momenta::can::kNodeStride + momenta::can::offset::kStatus, f.id);
  momenta::can::Status back;
  CHECK(momenta::can::decode(f, back, node2).ok());
  CHECK(momenta::can::decode(f, back).status == CodecStatus::kWrongId);  // node 0 does not take it

  momenta::can::IdMap ext;
  ext.extended = true;
  ext.base_id = 0x18FF0000u;
  CHECK(momenta::can::encode(s, f, ext).ok());
  CHECK(f.extended);
  CHECK_EQUAL(0x18FF0000u + momenta::can::offset::kStatus, f.id);
  CHECK(momenta::can::decode(f, back, ext).ok());
  CHECK(momenta::can::decode(f, back).status == CodecStatus::kWrongFormat);

  momenta::can::IdMap too_high;
  too_high.base_id = 0x7F0;  // block 0x7F0..0x80F does not fit 11 bits
  CHECK_FALSE(too_high.valid());
  CanFrame untouched;
  const auto r = momenta::can::encode(s, untouched, too_high);
  CHECK(r.status == CodecStatus::kBadIdMap);
  CHECK_EQUAL(0u, untouched.id);
  CHECK(momenta::can::decode(f, back, too_high).status == CodecStatus::kBadIdMap);
  momenta::can::IdMap last_node;
  last_node.node = static_cast<std::uint8_t>((0x800u - 0x100u) / momenta::can::kNodeStride - 1u);
  CHECK(last_node.valid());
  last_node.node = static_cast<std::uint8_t>(last_node.node + 1u);
  CHECK_FALSE(last_node.valid());
}

// A block whose ids wrap the 32-bit arithmetic is not a valid IdMap: with base 0xFFFFFFF0
// the Status id would be 0xFFFFFFF0 + 0x17 = 0x007 (mod 2^32), inside the 11-bit space but
// outside the block, an id of the highest priority (regression: tests/fuzz corpus
// fuzz_can_catalogue/regress-idmap-wrap).
TEST(CatalogueRejects, IdMapWhoseBlockWrapsThe32BitIdIsInvalid) {
  momenta::can::Status s;
  for (bool extended : {false, true}) {
    momenta::can::IdMap wraps;
    wraps.extended = extended;
    wraps.base_id = 0xFFFFFFF0u;
    CHECK_FALSE(wraps.valid());
    CanFrame untouched;
    CHECK(momenta::can::encode(s, untouched, wraps).status == CodecStatus::kBadIdMap);
    CHECK_EQUAL(0u, untouched.id);
    momenta::can::IdMap node_wraps;  // the node multiple carries the block past 2^32
    node_wraps.extended = extended;
    node_wraps.base_id = 0xFFFFFF00u;
    node_wraps.node = 8;
    CHECK_FALSE(node_wraps.valid());
    CHECK(momenta::can::encode(s, untouched, node_wraps).status == CodecStatus::kBadIdMap);
  }
  momenta::can::IdMap top;  // the last block of the 29-bit space is still valid
  top.extended = true;
  top.base_id = 0x1FFFFFFFu - (momenta::can::kNodeStride - 1u);
  CHECK(top.valid());
  top.base_id += 1u;
  CHECK_FALSE(top.valid());
}

TEST(CatalogueRejects, IdentifyNamesEveryMessageAndNothingElse) {
  int known = 0;
  for (std::uint32_t id = 0; id <= 0x7FF; ++id) {
    CanFrame f;
    f.id = id;
    const auto which = momenta::can::identify(f);
    if (which.kind != momenta::can::MessageKind::kUnknown) ++known;
    if (id < 0x100 || id > 0x100 + momenta::can::offset::kLast) {
      CHECK(which.kind == momenta::can::MessageKind::kUnknown);
    }
  }
  CHECK_EQUAL(static_cast<int>(momenta::can::offset::kLast) + 1, known);  // 27 ids, no holes
  CanFrame f;
  f.id = 0x100 + momenta::can::offset::kJointState0 + 5;
  CHECK(momenta::can::identify(f).kind == momenta::can::MessageKind::kJointState);
  CHECK_EQUAL(5, momenta::can::identify(f).joint);
  f.error = true;
  CHECK(momenta::can::identify(f).kind == momenta::can::MessageKind::kUnknown);
}

TEST(CatalogueRejects, PerJointMessagesTakeTheJointFromTheIdAndRejectBadJoints) {
  for (int j = 0; j < momenta::can::kMaxJoints; ++j) {
    momenta::can::JointState s;
    s.joint = j;
    s.q_rad = 0.1 * j;
    CanFrame f;
    CHECK(momenta::can::encode(s, f).ok());
    momenta::can::JointState back;
    CHECK(momenta::can::decode(f, back).ok());
    CHECK_EQUAL(j, back.joint);
    momenta::can::JointCommand cmd;
    CHECK(momenta::can::decode(f, cmd).status == CodecStatus::kWrongId);  // a state is not a command
  }
  for (int bad : {-1, momenta::can::kMaxJoints}) {
    momenta::can::JointState s;
    s.joint = bad;
    CanFrame f;
    CHECK(momenta::can::encode(s, f).status == CodecStatus::kBadIndex);
    momenta::can::JointCommand cmd;
    cmd.joint = bad;
    CHECK(momenta::can::encode(cmd, f).status == CodecStatus::kBadIndex);
  }
}
