// Round trips of every catalogue message through the C++ codec: random values in range,
// both range boundaries, one LSB above/below, rounding at half an LSB, NaN/Inf. Over the
// field tables of catalogue_cases.h, so every signal of every message is exercised.
#include "catalogue_cases.h"

#include <cstring>
#include <limits>
#include <random>

#include <CppUTest/TestHarness.h>

using namespace catalogue_test;
using momenta::platform::CanFrame;

namespace {

bool is_integer_field(const SignalSpec& s) { return s.scale == 1.0; }

// The struct field cannot hold the value (e.g. 256 in a uint8_t): the type already rules it out.
template <class M>
bool representable(const Field<M>& f, M m, double v) {
  f.set(m, v);
  return f.get(m) == v;
}

CanFrame filled_frame() {
  CanFrame f;
  f.id = 0x7AB;
  f.length = 3;
  std::memset(f.data, 0xA5, sizeof f.data);
  return f;
}

bool same_frame(const CanFrame& a, const CanFrame& b) {
  return a.id == b.id && a.extended == b.extended && a.fd == b.fd && a.length == b.length &&
         std::memcmp(a.data, b.data, sizeof a.data) == 0;
}

struct RoundTripRandom {
  std::mt19937_64& rng;
  int* checked;
  template <class M>
  void operator()(const MessageCase<M>& c) {
    for (int trial = 0; trial < 200; ++trial) {
      M m = random_message(c, rng);
      for (const Field<M>& f : c.fields) {  // off-grid values for the physical fields
        if (!f.coupled && !is_integer_field(f.spec)) f.set(m, random_in_range(f.spec, rng));
      }
      CanFrame frame;
      const auto e = momenta::can::encode(m, frame);
      CHECK_TEXT(e.ok(), (c.dbc_name + ": encode failed: " + e.reason + " at " + (e.signal ? e.signal : "-")).c_str());
      M back;
      const auto d = momenta::can::decode(frame, back);
      CHECK_TEXT(d.ok(), (c.dbc_name + ": decode failed: " + d.reason).c_str());
      for (const Field<M>& f : c.fields) {
        const double tolerance = is_integer_field(f.spec) ? 0.0 : 0.5 * f.spec.scale * (1.0 + 1e-9);
        const double err = std::fabs(f.get(back) - f.get(m));
        CHECK_TEXT(err <= tolerance, (c.dbc_name + "." + f.dbc_name + ": round trip error " + std::to_string(err)).c_str());
        ++*checked;
      }
      // A decoded message is on the grid: encoding it again gives the same frame.
      CanFrame again;
      CHECK(momenta::can::encode(back, again).ok());
      CHECK(same_frame(frame, again));
    }
  }
};

struct Boundaries {
  int* checked;
  template <class M>
  void operator()(const MessageCase<M>& c) {
    std::mt19937_64 rng(7);
    for (const Field<M>& f : c.fields) {
      if (f.coupled) continue;
      const std::string where = c.dbc_name + "." + f.dbc_name;
      for (double v : {f.spec.physical_min(), f.spec.physical_max()}) {
        M m = random_message(c, rng);
        f.set(m, v);
        CanFrame frame;
        M back;
        CHECK_TEXT(momenta::can::encode(m, frame).ok(), (where + ": boundary value rejected").c_str());
        CHECK_TEXT(momenta::can::decode(frame, back).ok(), (where + ": boundary frame rejected").c_str());
        DOUBLES_EQUAL(v, f.get(back), 1e-9 * f.spec.scale);
      }
      // One count beyond each end: an error naming the signal, the frame untouched.
      for (double v : {f.spec.physical_max() + f.spec.scale, f.spec.physical_min() - f.spec.scale}) {
        M m = random_message(c, rng);
        if (!representable(f, m, v)) continue;
        f.set(m, v);
        CanFrame frame = filled_frame();
        const CanFrame before = frame;
        const auto e = momenta::can::encode(m, frame);
        CHECK_TEXT(e.status == momenta::can::CodecStatus::kOutOfRange || e.status == momenta::can::CodecStatus::kBadIndex,
                   (where + ": value one LSB outside the range was accepted").c_str());
        if (e.status == momenta::can::CodecStatus::kOutOfRange) STRCMP_EQUAL(f.spec.name, e.signal);
        STRCMP_EQUAL(c.dbc_name.substr(0, std::strlen(e.message)).c_str(), e.message);
        CHECK_TEXT(same_frame(before, frame), (where + ": frame written on a failed encode").c_str());
        ++*checked;
      }
    }
  }
};

struct OneLsb {
  std::mt19937_64& rng;
  int* checked;
  template <class M>
  void operator()(const MessageCase<M>& c) {
    for (const Field<M>& f : c.fields) {
      if (f.coupled || f.spec.raw_max == f.spec.raw_min) continue;
      const std::string where = c.dbc_name + "." + f.dbc_name;
      std::uniform_int_distribution<std::int64_t> k_dist(f.spec.raw_min, f.spec.raw_max - 1);
      for (int trial = 0; trial < 20; ++trial) {
        const std::int64_t k = k_dist(rng);
        const double v0 = static_cast<double>(k) * f.spec.scale + f.spec.offset;
        M m = random_message(c, rng);
        double d0 = 0.0, d1 = 0.0;
        for (int step = 0; step < 2; ++step) {
          f.set(m, v0 + step * f.spec.scale);
          CanFrame frame;
          M back;
          CHECK_TEXT(momenta::can::encode(m, frame).ok(), where.c_str());
          CHECK_TEXT(momenta::can::decode(frame, back).ok(), where.c_str());
          (step == 0 ? d0 : d1) = f.get(back);
        }
        DOUBLES_EQUAL(v0, d0, 1e-9 * f.spec.scale);
        DOUBLES_EQUAL(f.spec.scale, d1 - d0, 1e-9 * f.spec.scale + 1e-15 * std::fabs(v0));  // + rounding of d1 - d0
        if (!is_integer_field(f.spec)) {  // rounding to nearest: 0.49 LSB down, 0.51 LSB up
          for (double frac : {0.49, 0.51}) {
            f.set(m, v0 + frac * f.spec.scale);
            CanFrame frame;
            M back;
            CHECK(momenta::can::encode(m, frame).ok());
            CHECK(momenta::can::decode(frame, back).ok());
            DOUBLES_EQUAL(frac < 0.5 ? d0 : d1, f.get(back), 1e-9 * f.spec.scale);
          }
        }
        ++*checked;
      }
    }
  }
};

struct NotFinite {
  int* checked;
  template <class M>
  void operator()(const MessageCase<M>& c) {
    std::mt19937_64 rng(3);
    for (const Field<M>& f : c.fields) {
      if (is_integer_field(f.spec)) continue;
      for (double v : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                       -std::numeric_limits<double>::infinity()}) {
        M m = random_message(c, rng);
        f.set(m, v);
        CanFrame frame = filled_frame();
        const CanFrame before = frame;
        const auto e = momenta::can::encode(m, frame);
        CHECK_TEXT(e.status == momenta::can::CodecStatus::kNotFinite, (c.dbc_name + "." + f.dbc_name).c_str());
        STRCMP_EQUAL(f.spec.name, e.signal);
        CHECK(same_frame(before, frame));
        ++*checked;
      }
    }
  }
};

}  // namespace

TEST_GROUP(CatalogueRoundTrip){};

TEST(CatalogueRoundTrip, RandomValuesInRangeComeBackWithinHalfAnLsb) {
  std::mt19937_64 rng(20261213);
  int checked = 0;
  for_each_case(RoundTripRandom{rng, &checked});
  CHECK(checked > 10000);
}

TEST(CatalogueRoundTrip, BothRangeEndsPassAndOneLsbBeyondIsRejectedWithTheSignalName) {
  int checked = 0;
  for_each_case(Boundaries{&checked});
  CHECK(checked > 100);
}

TEST(CatalogueRoundTrip, OneLsbStepsAndHalfLsbRounding) {
  std::mt19937_64 rng(42);
  int checked = 0;
  for_each_case(OneLsb{rng, &checked});
  CHECK(checked > 1000);
}

TEST(CatalogueRoundTrip, NanAndInfAreRejectedNotEncoded) {
  int checked = 0;
  for_each_case(NotFinite{&checked});
  CHECK(checked > 100);
}

TEST(CatalogueRoundTrip, FdMessagesWithFewerJointsLeaveUnusedSlotsZero) {
  std::mt19937_64 rng(11);
  const auto c = joint_states_fd_case();
  for (int n = 1; n <= momenta::can::kMaxJoints; ++n) {
    momenta::can::JointStatesFd m = random_message(c, rng);
    m.joint_count = n;
    for (std::size_t j = static_cast<std::size_t>(n); j < m.q_rad.size(); ++j) {
      m.q_rad[j] = 1.0;  // ignored beyond joint_count
    }
    CanFrame frame;
    CHECK(momenta::can::encode(m, frame).ok());
    // Slot n starts where J<n>_q_rad would: J0_q_rad's start plus n slot strides (the DBC's
    // 56-bit slots); past the last slot, the frame's unused last byte.
    namespace fd = momenta::can::layout::JointStatesFd;
    const unsigned slot_bits = fd::q_rad[1].start - fd::q_rad[0].start;
    const unsigned first_unused_bit = fd::q_rad[0].start + static_cast<unsigned>(n) * slot_bits;
    for (unsigned b = first_unused_bit; b < 8u * frame.length; ++b) {
      CHECK_EQUAL(0, (frame.data[b / 8] >> (b % 8)) & 1);
    }
    momenta::can::JointStatesFd back;
    CHECK(momenta::can::decode(frame, back).ok());
    CHECK_EQUAL(n, back.joint_count);
    for (int j = 0; j < n; ++j) {
      DOUBLES_EQUAL(m.q_rad[static_cast<std::size_t>(j)], back.q_rad[static_cast<std::size_t>(j)], 5e-7);
    }
    for (int j = n; j < momenta::can::kMaxJoints; ++j) DOUBLES_EQUAL(0.0, back.q_rad[static_cast<std::size_t>(j)], 0.0);
  }
  for (int bad : {0, momenta::can::kMaxJoints + 1, -1}) {
    momenta::can::JointStatesFd m;
    m.joint_count = bad;
    CanFrame frame;
    CHECK(momenta::can::encode(m, frame).status == momenta::can::CodecStatus::kBadIndex);
  }
}

TEST(CatalogueRoundTrip, CollisionEventLevelsSeveritiesAndIsolatedBodies) {
  using momenta::can::CollisionEvent;
  using momenta::can::EventLevel;
  for (int level = 0; level <= 2; ++level) {
    for (int severity = 0; severity <= momenta::can::kMaxSeverity + 1; ++severity) {
      for (int body = -2; body <= momenta::can::kMaxJoints; ++body) {
        CollisionEvent e;
        e.level = static_cast<EventLevel>(level);
        e.detected = level != 0;
        e.severity = static_cast<std::uint8_t>(severity);
        e.isolated_body = body;
        e.timestamp_us = 123456789;
        CanFrame frame;
        const auto r = momenta::can::encode(e, frame);
        const bool consistent = (severity == 0) == (level == 0);
        const bool in_range = severity <= momenta::can::kMaxSeverity && body >= -1 && body < momenta::can::kMaxJoints;
        CHECK_EQUAL(consistent && in_range, r.ok());
        if (!r.ok()) continue;
        CollisionEvent back;
        CHECK(momenta::can::decode(frame, back).ok());
        CHECK_EQUAL(body, back.isolated_body);
        CHECK_EQUAL(severity, back.severity);
        CHECK(back.level == e.level);
        CHECK_EQUAL(e.detected, back.detected);
      }
    }
  }
  CollisionEvent inconsistent;
  inconsistent.detected = true;  // level none
  CanFrame frame;
  const auto r = momenta::can::encode(inconsistent, frame);
  CHECK(r.status == momenta::can::CodecStatus::kMalformed);
  STRCMP_EQUAL("detected", r.signal);
}

TEST(CatalogueRoundTrip, TimestampsUseTheirFullWidthAndNoMore) {
  momenta::can::CollisionEvent e;
  e.timestamp_us = (std::uint64_t{1} << 42) - 1;
  CanFrame frame;
  CHECK(momenta::can::encode(e, frame).ok());
  momenta::can::CollisionEvent back;
  CHECK(momenta::can::decode(frame, back).ok());
  CHECK(back.timestamp_us == e.timestamp_us);
  e.timestamp_us = std::uint64_t{1} << 42;
  CHECK(momenta::can::encode(e, frame).status == momenta::can::CodecStatus::kOutOfRange);
  e.timestamp_us = UINT64_MAX;
  CHECK(momenta::can::encode(e, frame).status == momenta::can::CodecStatus::kOutOfRange);

  momenta::can::ResidualStreamFd s;
  s.timestamp_us = std::uint64_t{1} << 40;
  const auto r = momenta::can::encode(s, frame);
  CHECK(r.status == momenta::can::CodecStatus::kOutOfRange);
  STRCMP_EQUAL("timestamp_us", r.signal);
}
