// FaultSupervisor (platform/controller/.../fault_supervisor.h) on its own: the rules of
// platform/controller/README.md's fault table — bits sticky until one Status carried them,
// stops released only after fault_clear_cycles consecutive clean cycles, bus-off restart
// cadence, the repeated-gap window, the watchdog hand-over, the error-frame classes.
#include <momenta/protocol/platform_faults.h>
#include <momenta/platform/controller/fault_supervisor.h>
#include <momenta/hal/can_error.h>

#include <CppUTest/TestHarness.h>

namespace fault = momenta::fault;
namespace stop_reason = momenta::controller::stop_reason;
using momenta::controller::FaultSupervisor;
using momenta::platform::BusState;

TEST_GROUP(FaultSupervisor) {
  FaultSupervisor s;
  // One cycle in which `clean` says whether the stop condition is gone.
  bool clean_cycle(int clear_cycles) {
    s.begin_cycle(false, 0u);
    const bool released = s.update_release(true, true, clear_cycles);
    s.end_cycle();
    return released;
  }
};

TEST(FaultSupervisor, StopIsReleasedAfterExactlyTheClearCyclesOfCleanOnes) {
  s.begin_cycle(false, 0u);
  s.stop(stop_reason::kSensorRange);
  CHECK_TRUE(s.stopped());
  CHECK_FALSE(s.update_release(true, true, 5));  // the stopping cycle itself counts as clean (1)
  for (int i = 2; i < 5; ++i) CHECK_FALSE(clean_cycle(5));
  CHECK_TRUE(clean_cycle(5));  // the 5th clean cycle
  CHECK_FALSE(s.stopped());
  CHECK_EQUAL(0u, s.stop_reasons());
}

TEST(FaultSupervisor, AnUncleanCycleRestartsTheCount) {
  s.stop(stop_reason::kJointStateTimeout);
  for (int i = 0; i < 3; ++i) CHECK_FALSE(clean_cycle(4));
  s.begin_cycle(false, 0u);
  CHECK_FALSE(s.update_release(false, true, 4));  // samples not flowing: count back to 0
  for (int i = 0; i < 3; ++i) CHECK_FALSE(clean_cycle(4));
  s.begin_cycle(false, 0u);
  s.set_active(fault::kBusOff);  // a bus-off cycle is never clean
  CHECK_FALSE(s.update_release(true, true, 4));
  s.begin_cycle(false, 0u);
  CHECK_FALSE(s.update_release(true, false, 4));  // nor one with a refused configuration
  for (int i = 0; i < 3; ++i) CHECK_FALSE(clean_cycle(4));
  CHECK_TRUE(clean_cycle(4));
}

TEST(FaultSupervisor, BitsStayUntilOneStatusCarriedThem) {
  s.begin_cycle(true, 0u);  // loop overrun this cycle
  s.set_core(fault::kNonFiniteInput);
  s.end_cycle();
  CHECK_EQUAL(fault::kLoopOverrun | fault::kNonFiniteInput, s.report_word());
  s.begin_cycle(false, 0u);  // gone this cycle, still owed to the next Status
  CHECK_EQUAL(0u, s.fault_word() & ~(fault::kLoopOverrun | fault::kNonFiniteInput));
  s.end_cycle();
  CHECK_EQUAL(fault::kLoopOverrun | fault::kNonFiniteInput, s.report_word());
  s.reported();
  CHECK_EQUAL(0u, s.report_word());
  s.begin_cycle(false, fault::kBadThreshold);  // a refused configuration: set again every cycle
  s.end_cycle();
  CHECK_EQUAL(fault::kBadThreshold, s.report_word());
  s.reported();
  s.begin_cycle(false, fault::kBadThreshold);
  CHECK_EQUAL(fault::kBadThreshold, s.report_word());
}

TEST(FaultSupervisor, BusOffStopsAndAsksForARestartEveryRestartCycles) {
  int restarts = 0;
  for (int k = 0; k < 25; ++k) {
    s.begin_cycle(false, 0u);
    if (s.check_bus(BusState::kBusOff, 10)) ++restarts;
  }
  CHECK_EQUAL(3, restarts);  // cycles 0, 10, 20 of the outage
  CHECK_TRUE((s.stop_reasons() & stop_reason::kBusOff) != 0u);
  CHECK_TRUE((s.fault_word() & fault::kBusOff) != 0u);
  s.begin_cycle(false, 0u);
  CHECK_FALSE(s.check_bus(BusState::kActive, 10));  // recovered: the count starts over
  s.begin_cycle(false, 0u);
  CHECK_TRUE(s.check_bus(BusState::kBusOff, 10));
  s.begin_cycle(false, 0u);
  CHECK_FALSE(s.check_bus(BusState::kPassive, 10));
  CHECK_TRUE((s.fault_word() & fault::kBusErrorPassive) != 0u);
}

TEST(FaultSupervisor, ASecondGapWithinTheWindowStops) {
  s.on_gap(100, 50);
  CHECK_TRUE((s.fault_word() & fault::kSequenceGap) != 0u);
  CHECK_FALSE(s.stopped());
  s.on_gap(151, 50);  // 51 cycles later: outside the window
  CHECK_FALSE(s.stopped());
  s.on_gap(201, 50);  // exactly 50 later: inside
  CHECK_EQUAL(stop_reason::kRepeatedGaps, s.stop_reasons());
}

TEST(FaultSupervisor, WatchdogTripStopsOnTheNextCheckOnly) {
  s.check_watchdog();
  CHECK_FALSE(s.stopped());
  s.notify_watchdog_trip();
  s.begin_cycle(false, 0u);
  s.check_watchdog();
  CHECK_EQUAL(stop_reason::kWatchdog, s.stop_reasons());
  CHECK_TRUE((s.fault_word() & fault::kWatchdog) != 0u);
  s.begin_cycle(false, 0u);
  s.check_watchdog();  // consumed: not seen again
  CHECK_EQUAL(0u, s.fault_word() & fault::kWatchdog);
}

TEST(FaultSupervisor, ErrorFramesAndRxOverflowSetTheirBits) {
  momenta::platform::CanFrame f;
  f.error = true;
  f.id = momenta::platform::kErrorClassController;
  f.data[1] = momenta::platform::kControllerRxOverflow;
  s.begin_cycle(false, 0u);
  s.on_error_frame(f);
  CHECK_EQUAL(fault::kRxOverflow, s.fault_word());
  f.data[1] = momenta::platform::kControllerTxPassive;
  s.begin_cycle(false, 0u);
  s.on_error_frame(f);
  CHECK_EQUAL(fault::kBusErrorPassive, s.fault_word());
  f.id = momenta::platform::kErrorClassProtocol;
  f.data[1] = 0;
  s.begin_cycle(false, 0u);
  s.on_error_frame(f);
  CHECK_EQUAL(fault::kBusErrorPassive, s.fault_word());
  s.begin_cycle(false, 0u);
  s.watch_rx_overflow(0u);  // unchanged counter
  CHECK_EQUAL(0u, s.fault_word());
  s.watch_rx_overflow(3u);
  CHECK_EQUAL(fault::kRxOverflow, s.fault_word());
  s.begin_cycle(false, 0u);
  s.watch_rx_overflow(3u);
  CHECK_EQUAL(0u, s.fault_word());
}

TEST(FaultSupervisor, ABitSeenAfterTheCycleClosedIsOwedToTheNextStatus) {
  s.begin_cycle(false, 0u);
  s.end_cycle();
  s.reported();                    // this cycle's Status went out
  s.set_active(fault::kTxOverflow);  // then its ConfigAck was refused
  s.begin_cycle(false, 0u);
  s.end_cycle();
  CHECK_EQUAL(fault::kTxOverflow, s.report_word());
  s.reported();
  s.begin_cycle(false, 0u);
  s.set_active(fault::kFrameRejected);  // seen during the cycle: the ordinary path
  s.end_cycle();
  s.reported();
  s.begin_cycle(false, 0u);
  s.end_cycle();
  CHECK_EQUAL(0u, s.report_word());  // reported once, not twice
}
