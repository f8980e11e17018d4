// Closed loop over the LOOPBACK bus: ControllerNode + SilDrivesNode (SIL plant behind the
// catalogue) + a monitor port that records the bus like candump. A scripted force on
// panda_link4 (body 3) must give a CollisionEvent within the delay bound, isolated to body 3,
// with no sequence gap in any stream and the heartbeat present.
//
// Delay bound. The momentum residual fed with the reduced-order observer's velocity is, at
// rest, the cascade r = K_I/(s + K_I) · k0/(s + k0) τ_K (observer error M e ≈ τ_K/k0 filtered
// by k0; residual ṙ = −K_I r + K_I τ_K; seed slides "momentum residual" and "reduced-order
// observer"). For a step τ_K its response is
//   y(t) = 1 − (k0 e^{−K_I t} − K_I e^{−k0 t}) / (k0 − K_I),
// and detection needs |r_j| >= γ_j for some joint j: t_c = min_j y⁻¹(γ_j / |τ_K,j|). Without
// the observer this is the first-order t_d = −ln(1 − γ/τ_K)/K_I (a lower bound here, since
// the cascade is slower). Transport and quantisation: the force starts on a sample instant;
// the first sample that shows it is one period later, and detection happens on the sampling
// grid (ceil): + 2 T. The arm yields a little under the force (stiff PD hold), so τ_K = J(q)ᵀF
// is taken with a 10 % allowance. Bound = y⁻¹(γ/(0.9 |τ_K|)) + 2 T; lower bound t_d − T.
#include "node_test_support.h"

#include <momenta/sim/drives/sil_drives_node.h>
#include <momenta/drivers/loopback_can_bus.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <CppUTest/TestHarness.h>

using namespace node_test;
using momenta_test::NoHeapScope;

namespace {

using Vec3 = Eigen::Vector3d;
using Drives = momenta::controller::SilDrivesNode<Robot>;
using Bus = momenta::drivers::LoopbackCanBus<3, 512>;

// Step response of the cascade K_I k0 / ((s + K_I)(s + k0)), crossing time of level y by bisection.
double cascade_crossing_s(double level, double K_I, double k0) {
  auto y = [&](double t) { return 1.0 - (k0 * std::exp(-K_I * t) - K_I * std::exp(-k0 * t)) / (k0 - K_I); };
  double lo = 0.0, hi = 1.0;  // 1 s: far beyond any bound here, and e^{-k0 t} stays normal
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (y(mid) < level ? lo : hi) = mid;
  }
  return hi;
}

struct Monitor {  // what candump would record, decoded
  std::vector<CanFrame> frames;
  void drain(Bus::Port& port) {
    CanFrame f;
    while (port.receive(f) == momenta::platform::RxResult::kFrame) frames.push_back(f);
  }
};

// +1 mod 256 between consecutive values; returns the number of gaps.
int gaps(const std::vector<std::uint8_t>& s) {
  int n = 0;
  for (std::size_t i = 1; i < s.size(); ++i) n += static_cast<std::uint8_t>(s[i - 1] + 1) != s[i] ? 1 : 0;
  return n;
}

struct ClosedLoop {
  Bus bus;
  Bus::Port* controller_port = bus.attach(true);
  Bus::Port* drives_port = bus.attach(true);
  Bus::Port* monitor_port = bus.attach(true);
  Node node{*controller_port};
  Drives drives{*drives_port};
  Monitor monitor;
  double T = 1e-3;

  Vec3 direction = Vec3::UnitX();
  double force_N = 0.0;
  Vec tau_K = Vec::Zero();
  static constexpr int kBody = 3;
  const Vec3 point{0.1, 0.1, 0.0};

  void setup(bool fd, double t_contact_s, double duration_s, double tau_target_Nm) {
    Node::Config c = Node::default_config();
    c.fd_commands = fd;
    c.fd_reports = fd;
    CHECK_TRUE(node.configure(c) == momenta::Status::kOk);
    Drives::Options o;
    o.fd_states = fd;
    std::string error;
    CHECK_TRUE_TEXT(drives.init(Drives::Plant::Options{}, Drives::Sensors::Options{}, o, home_pose(), &error),
                    error.c_str());
    // The force direction that turns joint 3 hardest: the point's linear velocity under q̇_3.
    Robot::Jacobian<double> J;
    Robot::point_jacobian(kBody, point, home_pose(), J);
    const Vec3 column = J.block<3, 1>(0, kBody);
    direction = column.normalized();
    force_N = tau_target_Nm / column.norm();
    tau_K = J.topRows<3>().transpose() * (force_N * direction);  // independent of the plant
    momenta::sil::ScriptedForce push;
    push.body = kBody;
    push.point_in_body_m = point;
    push.direction_root = direction;
    push.profile.kind = momenta::sil::ProfileKind::kPulse;
    push.profile.magnitude_N = force_N;
    push.profile.start_s = t_contact_s;
    push.profile.duration_s = duration_s;
    CHECK_TRUE_TEXT(drives.plant().contacts().add_scripted_force(push, &error) >= 0, error.c_str());
  }

  // Lock-step: cycle k of the controller processes sample k (t = k T).
  void run(int cycles) {
    drives.start();
    for (int k = 0; k < cycles; ++k) {
      {
        NoHeapScope no_heap;  // the node's per-cycle path allocates nothing
        node.run_cycle(static_cast<std::uint64_t>(k) * 1000u);
      }
      drives.step();
      monitor.drain(*monitor_port);
    }
  }
};

struct Streams {
  std::vector<std::uint8_t> joint_state[can::kMaxJoints], command[can::kMaxJoints];
  std::vector<std::uint8_t> states_fd, commands_fd, residual_lo, residual_hi, residual_fd, status, event;
  std::vector<can::CollisionEvent> events;
  std::vector<std::uint8_t> budget;       // BusBudget sequence, one after each Status
  std::vector<int> samples_before_event;  // joint-state samples on the bus before each event frame
  int undecodable = 0;

  void read(const std::vector<CanFrame>& frames) {
    int samples = 0;
    for (const CanFrame& f : frames) {
      const can::Identified w = can::identify(f);
      bool ok = true;
      if (w.kind == can::MessageKind::kJointState) {
        can::JointState m;
        ok = can::decode(f, m).ok();
        if (ok) joint_state[m.joint].push_back(m.sequence);
        if (ok && m.joint == Robot::kDof - 1) ++samples;
      } else if (w.kind == can::MessageKind::kJointStatesFd) {
        can::JointStatesFd m;
        ok = can::decode(f, m).ok();
        if (ok) states_fd.push_back(m.sequence);
        ++samples;
      } else if (w.kind == can::MessageKind::kJointCommand) {
        can::JointCommand m;
        ok = can::decode(f, m).ok();
        if (ok) command[m.joint].push_back(m.sequence);
      } else if (w.kind == can::MessageKind::kJointCommandsFd) {
        can::JointCommandsFd m;
        ok = can::decode(f, m).ok();
        if (ok) commands_fd.push_back(m.sequence);
      } else if (w.kind == can::MessageKind::kResidualLo || w.kind == can::MessageKind::kResidualHi) {
        can::ResidualBlock m;
        ok = can::decode(f, m).ok();
        if (ok) (m.high ? residual_hi : residual_lo).push_back(m.sequence);
      } else if (w.kind == can::MessageKind::kResidualStreamFd) {
        can::ResidualStreamFd m;
        ok = can::decode(f, m).ok();
        if (ok) residual_fd.push_back(m.sequence);
      } else if (w.kind == can::MessageKind::kStatus) {
        can::Status m;
        ok = can::decode(f, m).ok();
        if (ok) status.push_back(m.sequence);
      } else if (w.kind == can::MessageKind::kBusBudget) {
        can::BusBudget m;
        ok = can::decode(f, m).ok();
        if (ok) budget.push_back(m.sequence);
      } else if (w.kind == can::MessageKind::kCollisionEvent) {
        can::CollisionEvent m;
        ok = can::decode(f, m).ok();
        if (ok) {
          event.push_back(m.sequence);
          events.push_back(m);
          samples_before_event.push_back(samples);
        }
      } else {
        ok = false;
      }
      if (!ok) ++undecodable;
    }
  }
  int total_gaps() const {
    int n = gaps(states_fd) + gaps(commands_fd) + gaps(residual_lo) + gaps(residual_hi) + gaps(residual_fd) +
            gaps(status) + gaps(event) + gaps(budget);
    for (int j = 0; j < can::kMaxJoints; ++j) n += gaps(joint_state[j]) + gaps(command[j]);
    return n;
  }
};

void check_contact_run(bool fd) {
  ClosedLoop loop;
  const double t_contact = 0.2;
  const int contact_sample = 200;
  loop.setup(fd, t_contact, 0.1, 10.0);
  const int cycles = 400;
  loop.run(cycles);

  Streams s;
  s.read(loop.monitor.frames);
  CHECK_EQUAL(0, s.undecodable);
  CHECK_EQUAL(0, s.total_gaps());
  CHECK_TRUE(static_cast<int>(s.status.size()) >= cycles / loop.node.heartbeat_period_cycles());  // heartbeat
  CHECK_EQUAL(0u, loop.drives.counters().command_gaps);
  CHECK_EQUAL(static_cast<std::uint32_t>(cycles), loop.drives.counters().periods);  // lock-step held

  // The first event that says "detected".
  int first = -1;
  for (std::size_t i = 0; i < s.events.size(); ++i) {
    if (s.events[i].detected) {
      first = static_cast<int>(i);
      break;
    }
  }
  CHECK_TRUE_TEXT(first >= 0, "no CollisionEvent with detected = 1 on the bus");
  const can::CollisionEvent& e = s.events[static_cast<std::size_t>(first)];

  // Bound from the residual's dynamics (header comment).
  const double K_I = loop.node.config().residual.gain_per_s(0);
  const double k0 = loop.node.config().observer.gain_per_s;
  double t_bound = 1e9, t_first_order = 1e9;
  for (int j = 0; j < Robot::kDof; ++j) {
    const double gamma = loop.node.config().detector.cruising.contact(j);
    const double tau = std::fabs(loop.tau_K(j));
    if (0.9 * tau > gamma) t_bound = std::min(t_bound, cascade_crossing_s(gamma / (0.9 * tau), K_I, k0));
    if (tau > gamma) t_first_order = std::min(t_first_order, -std::log(1.0 - gamma / tau) / K_I);
  }
  t_bound += 2.0 * loop.T;
  const double delay_ts = static_cast<double>(e.timestamp_us) * 1e-6 - t_contact;
  const double delay_bus = (s.samples_before_event[static_cast<std::size_t>(first)] - 1 - contact_sample) * loop.T;
  char text[200];
  std::snprintf(text, sizeof text, "delay %.4f s (bus %.4f s), bound %.4f s, first-order %.4f s", delay_ts,
                delay_bus, t_bound, t_first_order);
  CHECK_TRUE_TEXT(delay_ts <= t_bound && delay_ts >= t_first_order - loop.T, text);
  UT_PRINT(text);  // the figures, with -v
  DOUBLES_EQUAL(delay_ts, delay_bus, 1e-9);  // the event's timestamp agrees with its place on the bus

  // Isolation: τ_K,j = 0 beyond the pushed body, and it is significant on that body.
  for (int j = ClosedLoop::kBody + 1; j < Robot::kDof; ++j) DOUBLES_EQUAL(0.0, loop.tau_K(j), 1e-9);
  CHECK_TRUE(std::fabs(loop.tau_K(ClosedLoop::kBody)) > loop.node.config().detector.cruising.contact(ClosedLoop::kBody));
  // Every detected event of the contact names body 3 once the isolation has seen all joints
  // rise (joints cross their thresholds at different times; the last event of the episode).
  int last_detected = -1;
  for (std::size_t i = 0; i < s.events.size(); ++i) {
    if (s.events[i].detected) last_detected = static_cast<int>(i);
  }
  CHECK_EQUAL(ClosedLoop::kBody, s.events[static_cast<std::size_t>(last_detected)].isolated_body);
  for (const auto& ev : s.events) CHECK_TRUE(ev.isolated_body <= ClosedLoop::kBody);  // never beyond the contact
}

}  // namespace

TEST_GROUP(ClosedLoop){};

TEST(ClosedLoop, ScriptedContactClassicFramesDetectedInTimeAndIsolated) { check_contact_run(false); }

TEST(ClosedLoop, ScriptedContactFdFramesDetectedInTimeAndIsolated) { check_contact_run(true); }

TEST(ClosedLoop, NoContactNoEventNoFault) {
  ClosedLoop loop;
  loop.setup(false, 100.0, 0.1, 15.0);  // the push never comes
  loop.run(300);
  Streams s;
  s.read(loop.monitor.frames);
  CHECK_TRUE(s.events.empty());
  CHECK_EQUAL(0, s.total_gaps());
  UNSIGNED_LONGS_EQUAL(0u, loop.node.fault_word());
  CHECK_TRUE(loop.node.residual().cwiseAbs().maxCoeff() < 0.05);  // model = plant: r ≈ 0 (quantisation only)
}

TEST(ClosedLoop, LostStateFramesShowAsOneGapAndAreBridged) {
  ClosedLoop loop;
  loop.setup(false, 100.0, 0.1, 15.0);
  loop.drives.start();
  for (int k = 0; k < 100; ++k) {
    if (k == 50) loop.drives.drop_next_states(1);
    loop.node.run_cycle(static_cast<std::uint64_t>(k) * 1000u);
    loop.drives.step();
  }
  CHECK_EQUAL(1u, loop.node.counters().sequence_gaps);
  UNSIGNED_LONGS_EQUAL(0u, loop.node.stop_reasons());  // one gap: bridged, no stop
  CHECK_TRUE(loop.node.residual().cwiseAbs().maxCoeff() < 0.05);  // dt spanned the gap correctly
}
