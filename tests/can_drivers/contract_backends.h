// Contract-suite backends that need no kernel: the fake driver and the loopback bus.
#pragma once

#include "momenta/drivers/fake_can_port.h"
#include "momenta/drivers/loopback_can_bus.h"

#include "can_port_contract.h"

namespace momenta_test {

// Three fakes wired to each other form the bus.
struct FakeBackend {
  momenta::drivers::FakeCanPort a{true};
  momenta::drivers::FakeCanPort b{true};
  momenta::drivers::FakeCanPort classic{false};
  bool open(ContractBus& bus) {
    momenta::drivers::FakeCanPort* ports[] = {&a, &b, &classic};
    for (auto* from : ports) {
      for (auto* to : ports) {
        if (from != to && !from->connect(to)) return false;
      }
    }
    bus.a = &a;
    bus.b = &b;
    bus.classic = &classic;
    bus.asynchronous = false;
    bus.flood_frames = 4 * momenta::drivers::FakeCanPort::kRxCapacity;
    return true;
  }
  const char* error() const { return "FakeCanPort::connect failed"; }
};

struct LoopbackBackend {
  using Bus = momenta::drivers::LoopbackCanBus<4, 64>;
  Bus loopback;
  bool open(ContractBus& bus) {
    bus.a = loopback.attach(true);
    bus.b = loopback.attach(true);
    bus.classic = loopback.attach(false);
    bus.asynchronous = false;
    bus.flood_frames = 4 * Bus::depth();
    return bus.a != nullptr && bus.b != nullptr && bus.classic != nullptr;
  }
  const char* error() const { return "LoopbackCanBus::attach failed"; }
};

}  // namespace momenta_test
