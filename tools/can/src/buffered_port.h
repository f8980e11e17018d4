// momenta tools/can — a CanPort that reads ahead from another port into a fixed buffer, so
// the lock-step controller can wait until a complete joint-state sample is there before it
// runs a cycle (the node itself never blocks and never peeks). Host tool code.
#pragma once

#include <momenta/protocol/catalogue.h>
#include <momenta/hal/can_port.h>

#include <cstddef>
#include <cstdint>

namespace momenta {
namespace tools {

class BufferedPort final : public platform::CanPort {
 public:
  static constexpr std::size_t kCapacity = 512;
  BufferedPort(platform::CanPort& inner, int dof, const can::IdMap& ids) : inner_(inner), dof_(dof), ids_(ids) {}

  // Moves whatever the inner port has into the buffer. Returns the number of complete
  // joint-state samples buffered (dof classic frames of the last joint, or FD frames).
  int fill() {
    while (count_ < kCapacity) {
      platform::CanFrame f;
      const platform::RxResult r = inner_.receive(f);
      if (r != platform::RxResult::kFrame && r != platform::RxResult::kErrorFrame) break;
      frames_[(first_ + count_) % kCapacity] = f;
      results_[(first_ + count_) % kCapacity] = r;
      ++count_;
      const can::Identified w = can::identify(f, ids_);
      if (w.kind == can::MessageKind::kJointStatesFd || (w.kind == can::MessageKind::kJointState && w.joint == dof_ - 1)) {
        ++samples_;
      }
    }
    return samples_;
  }
  // The node took everything: the sample count starts again.
  void consumed() { samples_ = 0; }
  std::uint32_t overflow() const { return overflow_; }

  platform::TxResult send(const platform::CanFrame& frame) override { return inner_.send(frame); }
  platform::RxResult receive(platform::CanFrame& frame) override {
    if (count_ == 0) return platform::RxResult::kEmpty;
    frame = frames_[first_];
    const platform::RxResult r = results_[first_];
    first_ = (first_ + 1) % kCapacity;
    --count_;
    return r;
  }
  platform::PortStatus set_filters(const platform::CanFilter* filters, std::size_t count) override {
    return inner_.set_filters(filters, count);
  }
  platform::BusState state() const override { return inner_.state(); }
  platform::PortStatus restart() override { return inner_.restart(); }
  platform::CanPortCounters counters() const override { return inner_.counters(); }
  bool fd_enabled() const override { return inner_.fd_enabled(); }

 private:
  platform::CanPort& inner_;
  int dof_;
  can::IdMap ids_;
  platform::CanFrame frames_[kCapacity];
  platform::RxResult results_[kCapacity] = {};
  std::size_t first_ = 0, count_ = 0;
  int samples_ = 0;
  std::uint32_t overflow_ = 0;
};

}  // namespace tools
}  // namespace momenta
