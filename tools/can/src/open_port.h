// momenta tools/can — the SocketCAN port the shared options name (options.h BusOptions),
// opened the same way by momenta-controller and momenta-sil-drives (host tools).
#pragma once

#include "options.h"

#include <momenta/drivers/socketcan_port.h>

#include <cstdio>

namespace momenta {
namespace tools {

// Opens bus.iface, with CAN FD when --fd was given. false: said on stderr (the interface
// cannot be opened, or --fd asked on a classic-only interface: its frames could not be sent);
// the caller exits 1.
inline bool open_bus_port(const char* program, const BusOptions& bus, drivers::SocketCanPort& port) {
  drivers::SocketCanOptions so;
  so.enable_fd = bus.fd;
  if (!port.open(bus.iface.c_str(), so)) {
    std::fprintf(stderr, "%s: cannot open %s: %s\n", program, bus.iface.c_str(), port.last_error());
    return false;
  }
  if (bus.fd && !port.fd_enabled()) {
    std::fprintf(stderr, "%s: --fd asked but %s is classic-only (MTU 16)\n", program, bus.iface.c_str());
    return false;
  }
  return true;
}

}  // namespace tools
}  // namespace momenta
