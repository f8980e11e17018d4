// Controller node frame intake (platform/controller: ControllerNode<panda> on the fake CAN
// port). The input is a script of records; the first byte of each picks the operation:
//   op 0  raw frame: flags (bit0 extended, bit1 fd, bit2 brs, bit3 error), id (2 bytes LE,
//         + base 0x100 unless extended), length, payload       -> port.inject_rx
//   op 1  one cycle: a consistent joint-state sample at rest (bit2 of the op byte), then
//         run_cycle                                              -> the pipeline runs
//   op 2  one JointState of joint (byte % 7) with fuzzed q, qd, effort (3 doubles: NaN, Inf,
//         huge values reach the encoder, which must refuse them; the ones it accepts go in)
//   op 3  a ConfigWrite (parameter, joint, value double) through the codec
// Invariants: no crash / sanitizer report, and every frame the node transmits decodes with
// the catalogue (the node never puts a frame on the bus its peers cannot read).
#include "fuzz_support.h"

#include <momenta/protocol/catalogue.h>
#include <momenta/platform/controller/controller_node.h>
#include <momenta/drivers/fake_can_port.h>
#include <momenta/robots/panda.h>

#include <cstring>

namespace can = momenta::can;
using momenta::platform::CanFrame;
using Robot = momenta::robots::panda;
using Node = momenta::controller::ControllerNode<Robot, double>;

namespace {

struct Reader {
  const std::uint8_t* p;
  std::size_t n;
  bool take(void* out, std::size_t k) {
    if (k > n) return false;
    std::memcpy(out, p, k);
    p += k;
    n -= k;
    return true;
  }
  bool byte(std::uint8_t& b) { return take(&b, 1); }
};

template <class Msg>
bool decodes(const CanFrame& f) {
  Msg m;
  return can::decode(f, m).ok();
}

void check_tx(momenta::drivers::FakeCanPort& port) {
  CanFrame f;
  while (port.take_tx(f)) {
    bool ok = false;
    switch (can::identify(f).kind) {
      case can::MessageKind::kJointCommand: ok = decodes<can::JointCommand>(f); break;
      case can::MessageKind::kJointCommandsFd: ok = decodes<can::JointCommandsFd>(f); break;
      case can::MessageKind::kCollisionEvent: ok = decodes<can::CollisionEvent>(f); break;
      case can::MessageKind::kStatus: ok = decodes<can::Status>(f); break;
      case can::MessageKind::kResidualLo:
      case can::MessageKind::kResidualHi: ok = decodes<can::ResidualBlock>(f); break;
      case can::MessageKind::kResidualStreamFd: ok = decodes<can::ResidualStreamFd>(f); break;
      case can::MessageKind::kEnergyResidual: ok = decodes<can::EnergyResidual>(f); break;
      case can::MessageKind::kConfigAck: ok = decodes<can::ConfigAck>(f); break;
      case can::MessageKind::kBusBudget: ok = decodes<can::BusBudget>(f); break;
      default: ok = false; break;
    }
    if (!ok) fuzz::fail("the controller node transmitted a frame the catalogue does not decode");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  momenta::drivers::FakeCanPort port{true};
  Node node{port};
  Robot::Vector<double> q;
  q << 0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785;  // the Panda's ready pose (in range)
  Robot::Vector<double> g;
  Robot::gravity_torque(q, g);
  std::uint8_t seq = 0;
  std::uint64_t now_us = 0;
  Reader in{data, size};
  std::uint8_t op = 0;
  int cycles = 0;
  while (in.byte(op) && cycles < 400) {
    switch (op & 3u) {
      case 0: {
        std::uint8_t flags = 0, len = 0;
        std::uint16_t id = 0;
        if (!in.byte(flags) || !in.take(&id, 2) || !in.byte(len)) break;
        CanFrame f;
        f.extended = (flags & 1u) != 0;
        f.fd = (flags & 2u) != 0;
        f.bit_rate_switch = (flags & 4u) != 0;
        f.error = (flags & 8u) != 0;
        f.id = f.extended ? id : (0x100u + (id & 0x3Fu));  // mostly inside node 0's block
        f.length = len;
        const std::size_t k = len < CanFrame::kMaxFdLength ? len : CanFrame::kMaxFdLength;
        if (!in.take(f.data, k < in.n ? k : in.n)) break;
        port.inject_rx(f);
        break;
      }
      case 1: {
        if (op & 4u) {
          for (int j = 0; j < Robot::kDof; ++j) {
            can::JointState m;
            m.joint = j;
            m.q_rad = q(j);
            m.effort = g(j);
            m.sequence = seq;
            CanFrame f;
            if (can::encode(m, f).ok()) port.inject_rx(f);
          }
          ++seq;
        }
        node.run_cycle(now_us, (op & 8u) != 0);
        now_us += 1000u;
        ++cycles;
        check_tx(port);
        break;
      }
      case 2: {
        std::uint8_t j = 0;
        double v[3];
        if (!in.byte(j) || !in.take(v, sizeof v)) break;
        can::JointState m;
        m.joint = j % Robot::kDof;
        m.q_rad = v[0];
        m.qd_rad_s = v[1];
        m.effort = v[2];
        m.sequence = seq;
        CanFrame f;
        if (can::encode(m, f).ok()) port.inject_rx(f);
        break;
      }
      default: {
        can::ConfigWrite w;
        if (!in.byte(w.parameter) || !in.byte(w.joint) || !in.byte(w.transaction) ||
            !in.take(&w.value, sizeof w.value))
          break;
        CanFrame f;
        if (can::encode(w, f).ok()) port.inject_rx(f);
        break;
      }
    }
  }
  return 0;
}
