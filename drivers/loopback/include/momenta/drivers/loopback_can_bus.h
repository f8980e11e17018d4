// Momenta — an in-process CAN bus connecting up to MaxPorts ports (no heap, no exceptions:
// builds for the MCU; used by SIL to wire controller and plant without a kernel).
//
// A frame sent on one port is delivered to every OTHER attached port whose filters accept
// it, in send order, like a real bus with SocketCAN semantics: the sender does not see its
// own frame; a classic-only port neither sends nor receives FD frames. Each port has a
// fixed-capacity receive ring of Depth frames; a frame arriving at a full ring is lost for
// that port only and counted in ITS rx_overflow (the sender still gets kOk: on a real bus
// the sender cannot know either). There is no bus-off on this bus: state() is always
// kActive and restart() is a successful no-op.
//
// Threads: each port is used by one thread; different ports may be used from different
// threads (senders are serialised by a spin lock held only for the copy; the receive
// rings are single-consumer). On an MCU without threads the lock is never contended.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>

#include "momenta/hal/can_port.h"

namespace momenta {
namespace drivers {

template <std::size_t MaxPorts, std::size_t Depth>
class LoopbackCanBus {
  static_assert(MaxPorts >= 2, "a bus needs at least two ports");
  static_assert(Depth >= 2 && (Depth & (Depth - 1)) == 0, "Depth must be a power of two");

 public:
  class Port final : public platform::CanPort {
   public:
    platform::TxResult send(const platform::CanFrame& frame) override {
      const platform::TxResult result = platform::check_tx_frame(frame, fd_enabled_);
      if (result != platform::TxResult::kOk) {
        tx_dropped_.fetch_add(1u, std::memory_order_relaxed);
        return result;
      }
      bus_->broadcast(*this, frame);
      tx_frames_.fetch_add(1u, std::memory_order_relaxed);
      return result;
    }

    platform::RxResult receive(platform::CanFrame& frame) override {
      const std::uint32_t tail = tail_.load(std::memory_order_relaxed);
      const std::uint32_t head = head_.load(std::memory_order_acquire);
      if (head == tail) return platform::RxResult::kEmpty;
      frame = ring_[tail & kMask];
      tail_.store(tail + 1u, std::memory_order_release);
      rx_frames_.fetch_add(1u, std::memory_order_relaxed);
      return platform::RxResult::kFrame;
    }

    // Filters are read by other ports' senders: changed under the bus lock.
    platform::PortStatus set_filters(const platform::CanFilter* filters,
                                     std::size_t count) override {
      const platform::PortStatus status = platform::check_filters(filters, count);
      if (status != platform::PortStatus::kOk) return status;
      bus_->lock();
      for (std::size_t i = 0; i < count; ++i) filters_[i] = filters[i];
      filter_count_ = count;
      bus_->unlock();
      return status;
    }

    platform::BusState state() const override { return platform::BusState::kActive; }
    platform::PortStatus restart() override { return platform::PortStatus::kOk; }

    platform::CanPortCounters counters() const override {
      platform::CanPortCounters c;
      c.tx_frames = tx_frames_.load(std::memory_order_relaxed);
      c.tx_dropped = tx_dropped_.load(std::memory_order_relaxed);
      c.rx_frames = rx_frames_.load(std::memory_order_relaxed);
      c.rx_overflow = rx_overflow_.load(std::memory_order_relaxed);
      return c;
    }

    bool fd_enabled() const override { return fd_enabled_; }

   private:
    friend class LoopbackCanBus;
    static constexpr std::uint32_t kMask = static_cast<std::uint32_t>(Depth - 1);

    // Called by a sender under the bus lock (single producer at a time).
    void deliver(const platform::CanFrame& frame) {
      if (frame.fd && !fd_enabled_) return;  // a classic controller never sees FD frames
      bool accepted = false;
      for (std::size_t i = 0; i < filter_count_ && !accepted; ++i) {
        accepted = platform::filter_accepts(filters_[i], frame);
      }
      if (!accepted) return;
      const std::uint32_t head = head_.load(std::memory_order_relaxed);
      const std::uint32_t tail = tail_.load(std::memory_order_acquire);
      if (head - tail >= Depth) {
        rx_overflow_.fetch_add(1u, std::memory_order_relaxed);
        return;
      }
      ring_[head & kMask] = frame;
      head_.store(head + 1u, std::memory_order_release);
    }

    LoopbackCanBus* bus_ = nullptr;
    bool fd_enabled_ = true;
    platform::CanFilter filters_[platform::kMaxCanFilters];
    std::size_t filter_count_ = 0;
    platform::CanFrame ring_[Depth];
    std::atomic<std::uint32_t> head_{0};
    std::atomic<std::uint32_t> tail_{0};
    std::atomic<std::uint32_t> tx_frames_{0};
    std::atomic<std::uint32_t> tx_dropped_{0};
    std::atomic<std::uint32_t> rx_frames_{0};
    std::atomic<std::uint32_t> rx_overflow_{0};
  };

  LoopbackCanBus() = default;
  LoopbackCanBus(const LoopbackCanBus&) = delete;
  LoopbackCanBus& operator=(const LoopbackCanBus&) = delete;

  // A new port on this bus (accepts every frame until set_filters). nullptr when all
  // MaxPorts are in use. Call during set-up, before frames flow.
  Port* attach(bool fd_enabled = true) {
    lock();
    Port* port = nullptr;
    if (attached_ < MaxPorts) {
      port = &ports_[attached_++];
      port->bus_ = this;
      port->fd_enabled_ = fd_enabled;
      port->filters_[0] = platform::CanFilter{};
      port->filter_count_ = 1;
    }
    unlock();
    return port;
  }

  std::size_t attached() const { return attached_; }
  static constexpr std::size_t depth() { return Depth; }

 private:
  void broadcast(const Port& sender, const platform::CanFrame& frame) {
    lock();
    for (std::size_t i = 0; i < attached_; ++i) {
      if (&ports_[i] != &sender) ports_[i].deliver(frame);
    }
    unlock();
  }

  void lock() {
    while (lock_.test_and_set(std::memory_order_acquire)) {
    }
  }
  void unlock() { lock_.clear(std::memory_order_release); }

  Port ports_[MaxPorts];
  std::size_t attached_ = 0;
  std::atomic_flag lock_ = ATOMIC_FLAG_INIT;
};

}  // namespace drivers
}  // namespace momenta
