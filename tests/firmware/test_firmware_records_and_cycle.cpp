// The firmware's record formatter (platform/cortex_m/firmware/momenta_cycle.h): the text
// the host compares bit for bit must encode exactly the IEEE-754 bits, integers in full
// range, and a line that does not fit must be flagged, never silently cut.
// Also the cycle's wiring (observer -> residual -> detector -> isolator) on its own, at
// rest, without heap.
#include <momenta/robots/panda.h>

#include "momenta_cycle.h"

#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>

// CppUTest after Eigen and the standard headers (its new macro breaks placement new).
#include <CppUTest/TestHarness.h>

// The stage marker of the instruction count (board.h): nothing to mark on the host.
extern "C" void momenta_fw_stage_mark() {}

using momenta::firmware::LineWriter;
using Robot = momenta::robots::panda;

TEST_GROUP(FirmwareLineWriter){};

TEST(FirmwareLineWriter, DoubleBitsMatchMemcpyAndPrintf) {
  const double values[] = {0.0, -0.0, 1.0, -3.5e-300, 4.9e-324, 1.7976931348623157e308,
                           std::numeric_limits<double>::infinity(), 0.1};
  for (double x : values) {
    LineWriter w;
    w.clear();
    w.put_bits(x);
    std::uint64_t bits;
    std::memcpy(&bits, &x, sizeof bits);
    char expected[32];
    std::snprintf(expected, sizeof expected, "%016" PRIx64, bits);  // independent formatter
    STRCMP_EQUAL(expected, w.c_str());
  }
}

TEST(FirmwareLineWriter, FloatBitsMatchMemcpyAndPrintf) {
  const float values[] = {0.0f, -0.0f, 1.0f, -1.5e-40f, 3.4028235e38f, 0.1f};
  for (float x : values) {
    LineWriter w;
    w.clear();
    w.put_bits(x);
    std::uint32_t bits;
    std::memcpy(&bits, &x, sizeof bits);
    char expected[16];
    std::snprintf(expected, sizeof expected, "%08" PRIx32, bits);
    STRCMP_EQUAL(expected, w.c_str());
  }
}

// Q31.32 (the Cortex-M3 image): the raw two's complement integer, 16 hex digits, decoded by
// the comparer as raw * 2^-32: -1.5 is raw -3 * 2^31 = 0xfffffffe80000000.
TEST(FirmwareLineWriter, Q31RawIntegerInHex) {
  LineWriter w;
  w.clear();
  w.put_bits(momenta::Q31_32::from_raw(-(std::int64_t{3} << 31)));
  STRCMP_EQUAL("fffffffe80000000", w.c_str());
  w.clear();
  w.put_bits(momenta::Q31_32::max());
  STRCMP_EQUAL("7fffffffffffffff", w.c_str());
  w.clear();
  w.put_bits(momenta::Q31_32::from_raw(1));
  STRCMP_EQUAL("0000000000000001", w.c_str());
}

TEST(FirmwareLineWriter, IntegersInFullRange) {
  const std::int64_t values[] = {0, 7, -1, 1234567890123LL, std::numeric_limits<std::int64_t>::min(),
                                 std::numeric_limits<std::int64_t>::max()};
  for (std::int64_t v : values) {
    LineWriter w;
    w.clear();
    w.put_int(v);
    char expected[32];
    std::snprintf(expected, sizeof expected, "%" PRId64, v);
    STRCMP_EQUAL(expected, w.c_str());
  }
}

TEST(FirmwareLineWriter, OverflowIsFlaggedAndTextStaysTerminated) {
  LineWriter w;
  w.clear();
  for (std::size_t i = 0; i + 1 < LineWriter::kCapacity; ++i) w.put_char('x');
  CHECK_FALSE(w.overflowed());
  w.put_char('y');
  CHECK_TRUE(w.overflowed());
  LONGS_EQUAL(LineWriter::kCapacity - 1, std::strlen(w.c_str()));
}

TEST(FirmwareLineWriter, RecordFitsAndParsesBack) {
  momenta::firmware::CycleRecord<Robot, double> rec;
  rec.sample = 123;
  rec.detector = momenta::Status::kInvalidInput;
  rec.faults = 0x201u;
  rec.level = momenta::ContactLevel::kCollision;
  rec.severity = 3;
  rec.isolated_body = 3;
  rec.contact_joints = 0xAu;
  for (int j = 0; j < Robot::kDof; ++j) {
    rec.r(j) = -std::ldexp(1.0, -j) / 3.0;
    rec.qd_hat(j) = std::nextafter(static_cast<double>(j + 1), 100.0);  // j + 1: nextafter(0) underflows
  }
  LineWriter w;
  momenta::firmware::format_record(rec, w);
  CHECK_FALSE(w.overflowed());
  // Parse with sscanf (independent of the writer) and compare every field and bit.
  const char* p = w.c_str();
  int k, s0, s1, s2, s3, level, severity, body, used = 0;
  unsigned faults, mask;
  LONGS_EQUAL(10, std::sscanf(p, "C %d %d %d %d %d %x %d %d %d %x r%n", &k, &s0, &s1, &s2, &s3, &faults, &level,
                              &severity, &body, &mask, &used));
  LONGS_EQUAL(123, k);
  LONGS_EQUAL(1, s2);
  LONGS_EQUAL(0x201u, faults);
  LONGS_EQUAL(2, level);
  LONGS_EQUAL(3, severity);
  LONGS_EQUAL(3, body);
  LONGS_EQUAL(0xAu, mask);
  p += used;
  for (int j = 0; j < Robot::kDof; ++j) {
    unsigned long long bits;
    int n = 0;
    LONGS_EQUAL(1, std::sscanf(p, " %llx%n", &bits, &n));
    p += n;
    double x;
    std::memcpy(&x, &bits, sizeof x);
    CHECK_TRUE(x == rec.r(j));
  }
  int n = 0;
  std::sscanf(p, " v%n", &n);
  CHECK_TRUE(n > 0);
  p += n;
  for (int j = 0; j < Robot::kDof; ++j) {
    unsigned long long bits;
    LONGS_EQUAL(1, std::sscanf(p, " %llx%n", &bits, &n));
    p += n;
    double x;
    std::memcpy(&x, &bits, sizeof x);
    CHECK_TRUE(x == rec.qd_hat(j));
  }
  STRCMP_EQUAL("\n", p);
}

TEST_GROUP(FirmwareCycle){};

// At rest the motor holds gravity (tau = g(q)) and the residual must stay ~0; a constant
// external torque tau_K on joint 2 only (the motor torque drops by tau_K while the arm is
// held still: M qdd + c + g = tau + tau_K) must be detected and isolated at body 2, with
// r_2 -> tau_K (seed: "Monitoring collisions", "Momentum-based isolation"). Thresholds of
// the cycle: 5 % / 10 % of the effort limit (joint 2: 4.35 / 8.7 Nm).
TEST(FirmwareCycle, AtRestThenExternalTorqueOnJoint2IsDetectedAndIsolated) {
  using V = Robot::Vector<double>;
  const V q = (V() << 0.1, -0.4, 0.2, -1.9, 0.1, 1.6, 0.7).finished();
  V g;
  Robot::gravity_torque(q, g);
  momenta::firmware::Cycle<Robot, double> cycle;
  momenta::FaultWord faults;
  const double dt = 0.001, tau_k = 6.0;
  CHECK_TRUE(cycle.start(q, g, dt, faults));
  momenta::firmware::CycleRecord<Robot, double> rec;
  momenta_test::NoHeapScope no_heap;
  for (int k = 1; k <= 100; ++k) {
    cycle.step(k, q, g, rec);
    CHECK_TRUE(rec.ok());
    LONGS_EQUAL(0, static_cast<int>(rec.level));
    CHECK_TRUE(rec.r.cwiseAbs().maxCoeff() < 1e-9);
  }
  V tau = g;
  tau(2) -= tau_k;
  for (int k = 101; k <= 400; ++k) cycle.step(k, q, tau, rec);
  CHECK_TRUE(rec.ok());
  LONGS_EQUAL(static_cast<int>(momenta::ContactLevel::kContact), static_cast<int>(rec.level));
  LONGS_EQUAL(2, rec.isolated_body);
  // 300 ms = 7.5 / K_I after the step: r_2 within 1 % of tau_K (measured 0.2 %: the filter
  // leaves exp(-7.5) = 0.06 %, and the observer, disturbed by
  // the torque, lets the arm "move" in its estimate: a small bias remains).
  DOUBLES_EQUAL(tau_k, rec.r(2), 0.01 * tau_k);
}
