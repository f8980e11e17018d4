// Configuration write/ack protocol, sequence counters, and the catalogue's ties to core:
// the range table, per-joint/scalar joints, integer parameters; a write that reaches a real
// CollisionDetector::Params and is acknowledged with the value in effect (or kRejected when
// core's validate() refuses it); SequenceMonitor gaps across the 255 -> 0 wrap; EventLevel
// = core ContactLevel; platform fault bits in 16..31 and disjoint from core's.
#include <momenta/protocol/catalogue.h>
#include <momenta/detection/collision_detector.h>
#include <momenta/robots/panda.h>

#include <cmath>
#include <limits>

#include <CppUTest/TestHarness.h>

namespace can = momenta::can;
using momenta::platform::CanFrame;
using Robot = momenta::robots::panda;

namespace {

// A minimal controller-side handler: what momenta-controller does with a ConfigWrite frame.
// Applies contact/collision thresholds to the detector parameters; validate() of core decides
// consistency (γ_contact < γ_collision), which the ack reports as kRejected.
struct ConfigHandler {
  momenta::CollisionDetector<Robot>::Params params =
      momenta::CollisionDetector<Robot>::Params::from_rated_torque(Robot::Vector<double>::Constant(80.0), 0.05, 0.1,
                                                                   1.0, 2.0);

  double current(const can::ConfigWrite& w) const {
    const int j = w.joint == can::kAllJoints ? 0 : w.joint;
    if (j >= Robot::kDof) return 0.0;
    if (w.parameter == static_cast<std::uint8_t>(can::ConfigParameter::kContactThreshold)) return params.cruising.contact(j);
    if (w.parameter == static_cast<std::uint8_t>(can::ConfigParameter::kCollisionThreshold)) {
      return params.cruising.collision(j);
    }
    return 0.0;
  }

  CanFrame handle(const CanFrame& in) {
    can::ConfigWrite w;
    can::ConfigAck ack;
    if (!can::decode(in, w).ok()) {
      ack = can::malformed_request_ack(in);
    } else {
      can::ConfigResult result = can::check_config_write(w, Robot::kDof);
      const bool supported = w.parameter == static_cast<std::uint8_t>(can::ConfigParameter::kContactThreshold) ||
                             w.parameter == static_cast<std::uint8_t>(can::ConfigParameter::kCollisionThreshold);
      if (result == can::ConfigResult::kApplied && !supported) result = can::ConfigResult::kNotAllowed;
      if (result == can::ConfigResult::kApplied) {
        auto candidate = params;
        for (int j = 0; j < Robot::kDof; ++j) {
          if (w.joint != can::kAllJoints && w.joint != j) continue;
          auto& t = candidate.cruising;
          (w.parameter == static_cast<std::uint8_t>(can::ConfigParameter::kContactThreshold) ? t.contact(j)
                                                                                               : t.collision(j)) = w.value;
        }
        candidate.accelerating = candidate.cruising;
        if (candidate.validate() == momenta::Status::kOk) {
          params = candidate;
        } else {
          result = can::ConfigResult::kRejected;
        }
      }
      ack = can::make_config_ack(w, result, current(w));
    }
    CanFrame out;
    CHECK(can::encode(ack, out).ok());
    return out;
  }
};

can::ConfigAck send(ConfigHandler& h, const can::ConfigWrite& w) {
  CanFrame f;
  CHECK(can::encode(w, f).ok());
  can::ConfigAck ack;
  CHECK(can::decode(h.handle(f), ack).ok());
  CHECK_EQUAL(w.transaction, ack.transaction);
  CHECK_EQUAL(w.parameter, ack.parameter);
  CHECK_EQUAL(w.joint, ack.joint);
  return ack;
}

can::ConfigWrite write(can::ConfigParameter p, std::uint8_t joint, double value, std::uint8_t transaction = 1) {
  can::ConfigWrite w;
  w.parameter = static_cast<std::uint8_t>(p);
  w.joint = joint;
  w.value = value;
  w.transaction = transaction;
  return w;
}

}  // namespace

TEST_GROUP(ConfigProtocol){};

TEST(ConfigProtocol, RangeTableJointsAndIntegersAreChecked) {
  for (const can::ConfigParameterSpec& p : can::kConfigParameters) {
    const std::uint8_t joint = p.per_joint ? 0 : can::kAllJoints;
    CHECK(can::check_config_write(write(p.id, joint, p.min), 7) == can::ConfigResult::kApplied);
    CHECK(can::check_config_write(write(p.id, joint, p.max), 7) == can::ConfigResult::kApplied);
    const double lsb = can::layout::ConfigWrite::value.scale;
    CHECK(can::check_config_write(write(p.id, joint, p.min - lsb), 7) == can::ConfigResult::kOutOfRange);
    CHECK(can::check_config_write(write(p.id, joint, p.max + lsb), 7) == can::ConfigResult::kOutOfRange);
    CHECK(can::check_config_write(write(p.id, joint, std::numeric_limits<double>::quiet_NaN()), 7) ==
          can::ConfigResult::kOutOfRange);
    if (p.integer) {
      CHECK(can::check_config_write(write(p.id, joint, p.min + 0.5), 7) == can::ConfigResult::kNotInteger);
    }
    if (p.per_joint) {
      CHECK(can::check_config_write(write(p.id, 6, p.min), 7) == can::ConfigResult::kApplied);
      CHECK(can::check_config_write(write(p.id, 7, p.min), 7) == can::ConfigResult::kBadJoint);
      CHECK(can::check_config_write(write(p.id, can::kAllJoints, p.min), 7) == can::ConfigResult::kApplied);
    } else {
      CHECK(can::check_config_write(write(p.id, 0, p.min), 7) == can::ConfigResult::kBadJoint);
    }
    // Every range end is representable on the bus (1e-4 counts within ±214748.3647).
    CanFrame f;
    CHECK(can::encode(write(p.id, joint, p.max), f).ok());
  }
  can::ConfigWrite unknown;
  unknown.parameter = 0;
  CHECK(can::check_config_write(unknown, 7) == can::ConfigResult::kUnknownParameter);
  unknown.parameter = 200;
  CHECK(can::check_config_write(unknown, 7) == can::ConfigResult::kUnknownParameter);
  CHECK(can::find_config_parameter(200) == nullptr);
}

TEST(ConfigProtocol, AWriteReachesTheDetectorAndTheAckCarriesTheValueInEffect) {
  ConfigHandler h;
  const double before = h.params.cruising.contact(2);
  can::ConfigAck ack = send(h, write(can::ConfigParameter::kContactThreshold, 2, 6.5, 41));
  CHECK(ack.result == can::ConfigResult::kApplied);
  DOUBLES_EQUAL(6.5, ack.value, 1e-12);
  DOUBLES_EQUAL(6.5, h.params.cruising.contact(2), 1e-12);  // took effect
  DOUBLES_EQUAL(before, h.params.cruising.contact(1), 0.0);  // only joint 2

  // γ_contact >= γ_collision (8 Nm on panda here): core's validate() refuses, value unchanged.
  ack = send(h, write(can::ConfigParameter::kContactThreshold, 2, 9.0, 42));
  CHECK(ack.result == can::ConfigResult::kRejected);
  DOUBLES_EQUAL(6.5, ack.value, 1e-12);
  DOUBLES_EQUAL(6.5, h.params.cruising.contact(2), 1e-12);

  ack = send(h, write(can::ConfigParameter::kCollisionThreshold, can::kAllJoints, 12.0, 43));
  CHECK(ack.result == can::ConfigResult::kApplied);
  for (int j = 0; j < Robot::kDof; ++j) DOUBLES_EQUAL(12.0, h.params.cruising.collision(j), 1e-12);

  ack = send(h, write(can::ConfigParameter::kContactThreshold, 7, 1.0, 44));  // panda has joints 0..6
  CHECK(ack.result == can::ConfigResult::kBadJoint);
  ack = send(h, write(can::ConfigParameter::kReflexGain, can::kAllJoints, 1.0, 45));
  CHECK(ack.result == can::ConfigResult::kNotAllowed);  // this handler does not support it

  // A malformed request (reserved bits set) still gets an ack, with its transaction.
  CanFrame f;
  CHECK(can::encode(write(can::ConfigParameter::kContactThreshold, 1, 2.0, 46), f).ok());
  f.data[1] = static_cast<std::uint8_t>(f.data[1] | 0x80u);
  can::ConfigAck bad;
  CHECK(can::decode(h.handle(f), bad).ok());
  CHECK(bad.result == can::ConfigResult::kMalformedRequest);
  CHECK_EQUAL(46, bad.transaction);
  STRCMP_EQUAL("malformed request frame", can::to_string(bad.result));
}

TEST(ConfigProtocol, SequenceMonitorCountsGapsAcrossTheWrap) {
  CHECK_EQUAL(0, can::sequence_missing(255, 0));
  CHECK_EQUAL(0, can::sequence_missing(7, 8));
  CHECK_EQUAL(3, can::sequence_missing(254, 2));
  can::SequenceCounter counter;
  counter.next_value = 250;
  can::SequenceMonitor monitor;
  CHECK(monitor.accept(counter.next()) == can::SequenceCheck::kFirst);
  for (int i = 0; i < 10; ++i) CHECK(monitor.accept(counter.next()) == can::SequenceCheck::kInOrder);  // 251..4
  counter.next();
  counter.next();  // two frames lost
  CHECK(monitor.accept(counter.next()) == can::SequenceCheck::kGap);
  CHECK_EQUAL(2u, monitor.missing_total);
  CHECK(monitor.accept(monitor.last) == can::SequenceCheck::kRepeated);
  CHECK_EQUAL(1u, monitor.repeats);
  CHECK_EQUAL(2u, monitor.missing_total);
}

// A gap of 256 or more frames: the 8-bit counter comes back to the value it would have had, so
// the counter alone (no clock, due = 0: the old monitor) calls it in order; with the receiver's
// clock (frames due = lost + 1, sequence.h) the whole gap is counted. Expected losses are the
// frames dropped here by construction, not the monitor's output.
TEST(ConfigProtocol, SequenceMonitorSeesGapsOf256AndMoreWithTheClock) {
  for (std::uint32_t lost : {256u, 257u, 300u, 511u, 512u, 1000u}) {
    can::SequenceCounter counter;
    counter.next_value = 200;
    can::SequenceMonitor with_clock;
    can::SequenceMonitor counter_only;
    const std::uint8_t first = counter.next();
    CHECK(with_clock.accept(first, 1) == can::SequenceCheck::kFirst);
    CHECK(counter_only.accept(first) == can::SequenceCheck::kFirst);
    for (std::uint32_t i = 0; i < lost; ++i) counter.next();  // frames lost on the bus
    const std::uint8_t after = counter.next();
    // The bare counter misses exactly the multiples of 256 (and calls 255 + 256 k a repeat).
    const can::SequenceCheck bare = counter_only.accept(after);
    if (lost % 256u == 0u) CHECK(bare == can::SequenceCheck::kInOrder);
    if (lost % 256u == 255u) CHECK(bare == can::SequenceCheck::kRepeated);
    CHECK(with_clock.accept(after, lost + 1u) == can::SequenceCheck::kGap);
    CHECK_EQUAL(lost, with_clock.last_missing);
    CHECK_EQUAL(lost, with_clock.missing_total);
  }
  // Clock jitter of up to ±127 periods does not change a short gap's count.
  CHECK_EQUAL(3u, can::sequence_missing(10, 14, 4));
  CHECK_EQUAL(3u, can::sequence_missing(10, 14, 4 + 127));
  CHECK_EQUAL(259u, can::sequence_missing(10, 14, 4 + 256));
  CHECK_EQUAL(3u, can::sequence_missing(10, 14, 1));  // clock says fewer: the counter wins
  // On time, one per due frame: in order, never a repeat.
  can::SequenceMonitor m;
  can::SequenceCounter c;
  for (int i = 0; i < 600; ++i) CHECK(m.accept(c.next(), 1) != can::SequenceCheck::kGap);
  CHECK_EQUAL(0u, m.missing_total);
}

TEST(ConfigProtocol, CodesMatchCoreAndPlatformFaultsUseTheUpperHalf) {
  CHECK_EQUAL(static_cast<int>(momenta::ContactLevel::kNone), static_cast<int>(can::EventLevel::kNone));
  CHECK_EQUAL(static_cast<int>(momenta::ContactLevel::kContact), static_cast<int>(can::EventLevel::kContact));
  CHECK_EQUAL(static_cast<int>(momenta::ContactLevel::kCollision), static_cast<int>(can::EventLevel::kCollision));
  CHECK_EQUAL(momenta::CollisionDetector<Robot>::kMaxSeverity, can::kMaxSeverity);
  CHECK_EQUAL(static_cast<int>(momenta::ResidualCombination::kBoth), 3);  // config range 0..3

  const std::uint32_t core_bits[] = {momenta::fault::kNonFiniteInput,  momenta::fault::kPositionJump,
                                     momenta::fault::kBadSampleTime,   momenta::fault::kBadGain,
                                     momenta::fault::kNotInitialised,  momenta::fault::kFixedPointSaturation,
                                     momenta::fault::kIllConditioned,  momenta::fault::kObserverDiverged,
                                     momenta::fault::kSensorRange,     momenta::fault::kBadThreshold,
                                     momenta::fault::kEstimateRejected};
  for (std::uint32_t b : core_bits) CHECK_EQUAL(0u, b & momenta::fault::kPlatformMask);
  const std::uint32_t platform_bits[] = {momenta::fault::kJointStateTimeout, momenta::fault::kSequenceGap,
                                         momenta::fault::kBusOff,            momenta::fault::kTxOverflow,
                                         momenta::fault::kWatchdog,          momenta::fault::kRxOverflow,
                                         momenta::fault::kFrameRejected,     momenta::fault::kBusErrorPassive,
                                         momenta::fault::kLoopOverrun,       momenta::fault::kCommandTimeout,
                                         momenta::fault::kBusOverBudget};
  std::uint32_t all = 0;
  for (std::uint32_t b : platform_bits) {
    CHECK_EQUAL(b, b & momenta::fault::kPlatformMask);
    CHECK_EQUAL(0u, all & b);  // one bit each, no two the same
    CHECK((b & (b - 1u)) == 0u);
    all |= b;
  }
  CHECK_EQUAL(momenta::fault::kPlatformDefined, all);

  // The whole word survives the Status frame.
  can::Status s;
  s.faults.raw = all | momenta::fault::kBadThreshold;
  CanFrame f;
  CHECK(can::encode(s, f).ok());
  can::Status back;
  CHECK(can::decode(f, back).ok());
  CHECK_EQUAL(s.faults.raw, back.faults.raw);
  CHECK(back.faults.has(momenta::fault::kBusOff));
}
