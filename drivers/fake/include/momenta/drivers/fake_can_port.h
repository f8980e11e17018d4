// Momenta — a scriptable fake CanPort for tests (no heap, no exceptions: builds for the MCU).
//
// What a test can make happen, in the same layouts the real drivers produce:
//   inject_rx(frame)         a frame arrives from the bus (filters and FD capability apply)
//   inject_error(...)        the controller reports an error frame (layout: can_error.h);
//                            the bus state follows at once (next_bus_state), as a controller's
//   inject_rx_overflow(n)    the controller lost n frames (counted in rx_overflow)
//   set_tx_full(true)        the transmit queue is full: send() -> kWouldBlock
//   set_tx_failure(true)     the driver fails: send() -> kError
//   set_restart_result(r)    what restart() answers (kOk leaves bus-off)
// and what it can observe: the transmit queue (take_tx, tx_pending), the counters.
// connect(peer) forwards every sent frame to the peer's inject_rx (instead of queuing it
// for take_tx); fakes connected to each other form a small bus for the contract tests
// (up to kMaxPeers peers per port).
#pragma once

#include <cstddef>
#include <cstdint>

#include "momenta/hal/can_port.h"

namespace momenta {
namespace drivers {

class FakeCanPort final : public platform::CanPort {
 public:
  static constexpr std::size_t kRxCapacity = 64;
  static constexpr std::size_t kTxCapacity = 64;
  static constexpr std::size_t kMaxPeers = 4;

  explicit FakeCanPort(bool fd_enabled = true) : fd_enabled_(fd_enabled) {
    filters_[0] = platform::CanFilter{};  // accept everything until set_filters()
    filter_count_ = 1;
  }

  // --- CanPort -------------------------------------------------------------------------
  platform::TxResult send(const platform::CanFrame& frame) override {
    platform::TxResult result = platform::check_tx_frame(frame, fd_enabled_);
    if (result == platform::TxResult::kOk) {
      if (state_ == platform::BusState::kBusOff) {
        result = platform::TxResult::kBusOff;
      } else if (tx_failure_) {
        result = platform::TxResult::kError;
      } else if (tx_full_ || (peer_count_ == 0 && tx_.size() >= kTxCapacity)) {
        result = platform::TxResult::kWouldBlock;
      }
    }
    if (result != platform::TxResult::kOk) {
      ++counters_.tx_dropped;
      return result;
    }
    ++counters_.tx_frames;
    if (peer_count_ > 0) {
      for (std::size_t i = 0; i < peer_count_; ++i) peers_[i]->inject_rx(frame);
    } else {
      tx_.push(frame);
    }
    return result;
  }

  platform::RxResult receive(platform::CanFrame& frame) override {
    if (rx_failure_) return platform::RxResult::kError;
    if (!rx_.pop(frame)) return platform::RxResult::kEmpty;
    if (frame.error) {
      ++counters_.error_frames;
      return platform::RxResult::kErrorFrame;
    }
    ++counters_.rx_frames;
    return platform::RxResult::kFrame;
  }

  platform::PortStatus set_filters(const platform::CanFilter* filters,
                                   std::size_t count) override {
    const platform::PortStatus status = platform::check_filters(filters, count);
    if (status != platform::PortStatus::kOk) return status;
    for (std::size_t i = 0; i < count; ++i) filters_[i] = filters[i];
    filter_count_ = count;
    return status;
  }

  platform::BusState state() const override { return state_; }

  platform::PortStatus restart() override {
    ++restarts_;
    if (restart_result_ == platform::PortStatus::kOk) state_ = platform::BusState::kActive;
    return restart_result_;
  }

  platform::CanPortCounters counters() const override { return counters_; }
  bool fd_enabled() const override { return fd_enabled_; }

  // --- script ---------------------------------------------------------------------------
  // A frame arrives from the bus. false when the receive queue was full (the frame is lost
  // and counted in rx_overflow, as a controller FIFO overrun would be). A frame this port
  // would not receive (filtered out, FD on a classic port) returns true: it was not for us.
  bool inject_rx(const platform::CanFrame& frame) {
    if (!frame.error) {
      if (frame.fd && !fd_enabled_) return true;
      if (!accepts(frame)) return true;
    }
    if (!rx_.push(frame)) {
      ++counters_.rx_overflow;
      return false;
    }
    return true;
  }

  bool inject_error(std::uint32_t error_class, std::uint8_t controller_status = 0,
                    std::uint8_t tx_errors = 0, std::uint8_t rx_errors = 0) {
    const platform::CanFrame f =
        platform::make_error_frame(error_class, controller_status, tx_errors, rx_errors);
    const platform::BusState next = platform::next_bus_state(state_, f);
    if (next == platform::BusState::kBusOff && state_ != platform::BusState::kBusOff) {
      ++counters_.bus_off_events;
    }
    state_ = next;
    return inject_rx(f);
  }

  void inject_rx_overflow(std::uint32_t lost_frames) { counters_.rx_overflow += lost_frames; }
  void set_tx_full(bool full) { tx_full_ = full; }
  void set_tx_failure(bool failing) { tx_failure_ = failing; }
  void set_rx_failure(bool failing) { rx_failure_ = failing; }
  void set_restart_result(platform::PortStatus result) { restart_result_ = result; }
  // false when peer is null, this port itself, or kMaxPeers are already connected.
  bool connect(FakeCanPort* peer) {
    if (peer == nullptr || peer == this || peer_count_ >= kMaxPeers) return false;
    peers_[peer_count_++] = peer;
    return true;
  }

  // Oldest frame the code under test sent (not forwarded to a peer); false when none.
  bool take_tx(platform::CanFrame& frame) { return tx_.pop(frame); }
  std::size_t tx_pending() const { return tx_.size(); }
  std::size_t rx_pending() const { return rx_.size(); }
  std::uint32_t restarts() const { return restarts_; }

 private:
  template <std::size_t Capacity>
  class FrameRing {
   public:
    bool push(const platform::CanFrame& f) {
      if (count_ >= Capacity) return false;
      slots_[(first_ + count_) % Capacity] = f;
      ++count_;
      return true;
    }
    bool pop(platform::CanFrame& f) {
      if (count_ == 0) return false;
      f = slots_[first_];
      first_ = (first_ + 1) % Capacity;
      --count_;
      return true;
    }
    std::size_t size() const { return count_; }

   private:
    platform::CanFrame slots_[Capacity];
    std::size_t first_ = 0;
    std::size_t count_ = 0;
  };

  bool accepts(const platform::CanFrame& frame) const {
    for (std::size_t i = 0; i < filter_count_; ++i) {
      if (platform::filter_accepts(filters_[i], frame)) return true;
    }
    return false;
  }

  bool fd_enabled_;
  platform::BusState state_ = platform::BusState::kActive;
  platform::CanPortCounters counters_;
  platform::CanFilter filters_[platform::kMaxCanFilters];
  std::size_t filter_count_ = 0;
  FrameRing<kRxCapacity> rx_;
  FrameRing<kTxCapacity> tx_;
  FakeCanPort* peers_[kMaxPeers] = {};
  std::size_t peer_count_ = 0;
  bool tx_full_ = false;
  bool tx_failure_ = false;
  bool rx_failure_ = false;
  platform::PortStatus restart_result_ = platform::PortStatus::kOk;
  std::uint32_t restarts_ = 0;
};

}  // namespace drivers
}  // namespace momenta
