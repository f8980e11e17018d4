// Shared helpers of the controller-node tests: a drive that answers from a fixed pose, and a
// decoded view of what the node transmitted. Test-only (std library allowed).
#pragma once

#include <momenta/protocol/catalogue.h>
#include <momenta/platform/controller/controller_node.h>
#include <momenta/drivers/fake_can_port.h>
#include <momenta/robots/panda.h>

#include <cstdint>
#include <vector>

namespace node_test {

using Robot = momenta::robots::panda;
using Node = momenta::controller::ControllerNode<Robot, double>;
using Vec = Robot::Vector<double>;
namespace can = momenta::can;
namespace fault = momenta::fault;
using momenta::platform::CanFrame;

// For CHECK_EQUAL on event levels (one definition: the sanitizer build compiles these files as
// one translation unit, tests/sanitize).
inline int as_int(can::EventLevel l) { return static_cast<int>(l); }

// The panda's "ready" pose (inside every joint range).
inline Vec home_pose() {
  Vec q;
  q << 0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785;
  return q;
}

// A drive at rest at q that applies exactly the gravity torque: the rigid model's momentum
// residual is then identically zero (ṗ = 0 = τ − g + Sᵀq̇, τ_K = 0), so any detection or
// fault in these tests comes from the condition under test.
struct StaticDrive {
  Vec q = home_pose();
  Vec tau = Vec::Zero();
  std::uint8_t seq = 0;
  can::IdMap ids;
  StaticDrive() { Robot::gravity_torque(q, tau); }

  // One sample of per-joint frames into the node's port (sequence advances).
  void send(momenta::drivers::FakeCanPort& port) { send_with_sequence(port, seq++); }
  void send_with_sequence(momenta::drivers::FakeCanPort& port, std::uint8_t s) const {
    for (int j = 0; j < Robot::kDof; ++j) {
      can::JointState m;
      m.joint = j;
      m.q_rad = q(j);
      m.qd_rad_s = 0.0;
      m.effort = tau(j);
      m.sequence = s;
      CanFrame f;
      can::encode(m, f, ids);
      port.inject_rx(f);
    }
  }
};

// What the node sent in one or more cycles, decoded with the catalogue.
struct TxLog {
  std::vector<can::JointCommand> commands;
  std::vector<can::CollisionEvent> events;
  std::vector<can::Status> statuses;
  std::vector<can::ResidualBlock> residuals;
  std::vector<can::ConfigAck> acks;
  std::vector<can::BusBudget> budgets;
  std::vector<can::EnergyResidual> energies;
  int undecodable = 0;

  void take_all(momenta::drivers::FakeCanPort& port) {
    CanFrame f;
    while (port.take_tx(f)) add(f);
  }
  void add(const CanFrame& f) {
    const can::Identified which = can::identify(f);
    bool ok = true;
    switch (which.kind) {
      case can::MessageKind::kJointCommand: {
        can::JointCommand m;
        ok = can::decode(f, m).ok();
        if (ok) commands.push_back(m);
        break;
      }
      case can::MessageKind::kCollisionEvent: {
        can::CollisionEvent m;
        ok = can::decode(f, m).ok();
        if (ok) events.push_back(m);
        break;
      }
      case can::MessageKind::kStatus: {
        can::Status m;
        ok = can::decode(f, m).ok();
        if (ok) statuses.push_back(m);
        break;
      }
      case can::MessageKind::kResidualLo:
      case can::MessageKind::kResidualHi: {
        can::ResidualBlock m;
        ok = can::decode(f, m).ok();
        if (ok) residuals.push_back(m);
        break;
      }
      case can::MessageKind::kConfigAck: {
        can::ConfigAck m;
        ok = can::decode(f, m).ok();
        if (ok) acks.push_back(m);
        break;
      }
      case can::MessageKind::kBusBudget: {
        can::BusBudget m;
        ok = can::decode(f, m).ok();
        if (ok) budgets.push_back(m);
        break;
      }
      case can::MessageKind::kEnergyResidual: {
        can::EnergyResidual m;
        ok = can::decode(f, m).ok();
        if (ok) energies.push_back(m);
        break;
      }
      default:
        ok = false;
    }
    if (!ok) ++undecodable;
  }
  void clear() { *this = TxLog{}; }
  // Mode of the commands of the last cycle (all joints agree in these tests).
  bool all_commands(can::DriveMode mode) const {
    if (commands.empty()) return false;
    for (const auto& c : commands) {
      if (c.mode != mode) return false;
    }
    return true;
  }
};

}  // namespace node_test
