// Momenta — the controller node's fault supervisor: the fault word, the stop reasons and
// their release (controller_node.h; the table in platform/controller/README.md).
//
// Fault word = core bits 0..15 (FaultWord from the core stages) + platform bits 16..31
// (platform_faults.h). Bits seen this cycle are "active"; both halves stay set until one
// Status frame carried them (reported()). A stop reason holds the arm (brake) until
// fault_clear_cycles consecutive clean cycles have passed: no joint-state timeout, not
// bus-off, no watchdog trip, fresh valid samples flowing, a valid configuration.
// No heap, no exceptions, no RTTI; notify_watchdog_trip() is lock-free (another thread or an
// ISR).
#pragma once

#include <momenta/protocol/platform_faults.h>
#include <momenta/platform/controller/node_config.h>
#include <momenta/faults.h>
#include <momenta/hal/can_error.h>
#include <momenta/hal/can_frame.h>
#include <momenta/hal/can_port.h>

#include <atomic>
#include <cstdint>

namespace momenta {
namespace controller {

class FaultSupervisor {
 public:
  // Start of a cycle: the active half restarts; the loop timer's overrun and a refused
  // configuration's bits (core half) are set again while they last.
  void begin_cycle(bool loop_overrun, std::uint32_t config_bits) {
    active_ = 0;
    closed_ = false;
    if (loop_overrun) active_ |= fault::kLoopOverrun;
    if (config_bits != 0u) core_.set(config_bits);
  }
  // A bit seen after end_cycle() (a refused Status, BusBudget or ConfigAck: they are sent
  // last) is owed to the next Status directly; otherwise the next begin_cycle() would drop it
  // before any Status carried it.
  void set_active(std::uint32_t platform_bits) {
    active_ |= platform_bits;
    if (closed_) sticky_ |= platform_bits;
  }
  void set_core(std::uint32_t core_bits) { core_.set(core_bits); }
  void stop(std::uint32_t reason) {
    stop_reasons_ |= reason;
    clean_cycles_ = 0;
  }

  // The port's rx overflow counter moved since the last look: fault::kRxOverflow.
  void watch_rx_overflow(std::uint32_t rx_overflow_count) {
    if (rx_overflow_count != last_rx_overflow_) {
      active_ |= fault::kRxOverflow;
      last_rx_overflow_ = rx_overflow_count;
    }
  }
  // An error frame from the CAN controller / driver (Linux SocketCAN classes).
  void on_error_frame(const platform::CanFrame& f) {
    if ((f.id & platform::kErrorClassController) != 0u) {
      if ((f.data[1] & (platform::kControllerRxOverflow | platform::kControllerTxOverflow)) != 0u)
        active_ |= fault::kRxOverflow;
      if ((f.data[1] & (platform::kControllerRxPassive | platform::kControllerTxPassive)) != 0u)
        active_ |= fault::kBusErrorPassive;
    }
    if ((f.id & (platform::kErrorClassBusError | platform::kErrorClassProtocol)) != 0u) active_ |= fault::kBusErrorPassive;
  }
  // The bus state this cycle. Bus-off stops; true when a restart() should be attempted now
  // (the first bus-off cycle and every restart_cycles after it).
  bool check_bus(platform::BusState state, int restart_cycles) {
    if (state == platform::BusState::kPassive) active_ |= fault::kBusErrorPassive;
    if (state != platform::BusState::kBusOff) {
      bus_off_cycles_ = 0;
      return false;
    }
    active_ |= fault::kBusOff;
    stop(stop_reason::kBusOff);
    return bus_off_cycles_++ % static_cast<std::uint32_t>(restart_cycles) == 0;
  }
  // A sequence gap at cycle: reported; a second one within window_cycles stops.
  void on_gap(std::uint64_t cycle, int window_cycles) {
    active_ |= fault::kSequenceGap;
    if (last_gap_cycle_ != 0 && cycle - last_gap_cycle_ <= static_cast<std::uint64_t>(window_cycles)) {
      stop(stop_reason::kRepeatedGaps);
    }
    last_gap_cycle_ = cycle;
  }

  // Supervisor side: the watchdog saw the loop stuck; the next cycle stops (kWatchdog).
  void notify_watchdog_trip() { watchdog_tripped_.store(true, std::memory_order_relaxed); }
  void check_watchdog() {
    if (watchdog_tripped_.exchange(false, std::memory_order_relaxed)) {
      active_ |= fault::kWatchdog;
      stop(stop_reason::kWatchdog);
    }
  }

  // Once per cycle after every stop condition was looked at: true when the stop is released
  // on this cycle (the caller re-initialises its pipeline and holds where the arm stopped).
  bool update_release(bool samples_flowing, bool config_valid, int fault_clear_cycles) {
    if (stop_reasons_ == 0u) return false;
    const bool clean = (active_ & (fault::kJointStateTimeout | fault::kBusOff | fault::kWatchdog)) == 0u &&
                       samples_flowing && config_valid;
    clean_cycles_ = clean ? clean_cycles_ + 1 : 0;
    if (clean_cycles_ < fault_clear_cycles) return false;
    stop_reasons_ = 0;
    clean_cycles_ = 0;
    return true;
  }

  // End of a cycle's checks: what was active is kept for the next Status.
  void end_cycle() {
    sticky_ |= active_;
    closed_ = true;
  }
  // The word the next Status carries; reported(): it was sent, the bits start over (conditions
  // still present are set again by the next cycle that sees them).
  std::uint32_t report_word() const { return core_.raw | sticky_; }
  void reported() {
    sticky_ = 0;
    core_.raw = 0;
  }

  std::uint32_t fault_word() const { return core_.raw | sticky_ | active_; }
  std::uint32_t stop_reasons() const { return stop_reasons_; }
  bool stopped() const { return stop_reasons_ != 0u; }

 private:
  FaultWord core_;              // core bits since the last Status sent
  std::uint32_t sticky_ = 0;    // platform bits since the last Status sent
  std::uint32_t active_ = 0;    // platform bits seen this cycle
  std::uint32_t stop_reasons_ = 0;
  int clean_cycles_ = 0;
  std::uint32_t last_rx_overflow_ = 0;
  std::uint32_t bus_off_cycles_ = 0;
  std::uint64_t last_gap_cycle_ = 0;
  bool closed_ = false;  // end_cycle() ran in this cycle
  std::atomic<bool> watchdog_tripped_{false};
};

}  // namespace controller
}  // namespace momenta
