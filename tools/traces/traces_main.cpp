// momenta-traces — change-indication traces (in the manner of PX4's EKF2 replay traces).
//
//   momenta-traces --out DIR        writes DIR/<name>.trace for each traced scenario
//
// Three short, deterministic runs whose residual / detector / reaction signals are written
// as fixed-decimal text, so that any change of behaviour shows up as a diff in review even
// when every test bound still passes (tests/traces/README.md; ctest change_traces compares
// a fresh run with the committed files):
//   planar2r_step_force     SIL runner: momentum residual + observer, detection, isolation
//                           (tests/sil/good/planar2r_step_force.json)
//   panda_obstacle_stop     SIL runner on the truth plant: Cartesian line into a sphere,
//                           detection, isolation on link 6, stop_hold reaction
//                           (tests/sil/scenarios/01_panda_cartesian_obstacle.json)
//   panda_node_loopback     ControllerNode + SilDrivesNode over the loopback CAN bus: sample
//                           assembly from classic frames, the pipeline, config writes and their
//                           acks, a contact-level push (no reaction), then a collision push
//                           (stop + hold, latched), the Status / CollisionEvent reports.
//
// Format: '#' lines describe; one header line of column names; one row per traced cycle.
// Rounding: printf("%.Nf") of the binary double (glibc rounds the exact binary value to
// nearest), N fixed per column kind (below); "-0.000" is written "0.000" so a sign of zero
// cannot flip a line. With 4 decimals on torques (0.1 mNm) a last-bit difference between
// x86-64 compilers or -O levels (no x87, no FMA contraction on x86-64 by default) changes a
// line only if the value lies within ~1e-12 of a rounding boundary.
// Host tool: exceptions and the standard library allowed. Exit 0 written, 2 bad usage or a
// scenario that does not load, 3 a run or a file write failed (no file is left half-written:
// each is written to NAME.tmp and renamed).
#include <momenta/protocol/catalogue.h>
#include <momenta/platform/controller/controller_node.h>
#include <momenta/sim/drives/sil_drives_node.h>
#include <momenta/drivers/loopback_can_bus.h>
#include <momenta/robots/panda.h>
#include <momenta/sim/runner/run.h>
#include <momenta/sim/runner/scenario.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#ifndef MOMENTA_TRACES_SOURCE_DIR
#error "MOMENTA_TRACES_SOURCE_DIR must name the source tree (tools/traces/CMakeLists.txt)"
#endif

namespace {

namespace fs = std::filesystem;

// Fixed decimals, no negative zero.
std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  std::string s = buf;
  if (s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  return s;
}

bool write_atomically(const fs::path& file, const std::string& text, std::string& error) {
  const fs::path tmp = file.string() + ".tmp";
  {
    std::ofstream o(tmp, std::ios::binary | std::ios::trunc);
    o << text;
    o.flush();
    if (!o) {
      error = tmp.string() + ": write failed";
      std::error_code ignored;
      fs::remove(tmp, ignored);
      return false;
    }
  }
  std::error_code ec;
  fs::rename(tmp, file, ec);
  if (ec) {
    error = file.string() + ": rename failed: " + ec.message();
    fs::remove(tmp, ec);
    return false;
  }
  return true;
}

// ------------------------------------------------------------------ SIL runner scenarios
// Keeps the residual / detector / reaction columns of run.cpp's trace (by name), rounded.
class SelectingSink final : public momenta::sil_runner::TraceSink {
 public:
  explicit SelectingSink(std::ostringstream& out) : out_(out) {}
  void columns(const std::vector<std::string>& names) override {
    for (std::size_t i = 0; i < names.size(); ++i) {
      const int d = decimals(names[i]);
      if (d < 0) continue;
      keep_.push_back({i, d});
      out_ << (keep_.size() == 1 ? "" : " ") << names[i];
    }
    out_ << '\n';
  }
  void row(const std::vector<double>& values) override {
    for (std::size_t k = 0; k < keep_.size(); ++k) {
      out_ << (k == 0 ? "" : " ") << fixed(values[keep_[k].index], keep_[k].decimals);
    }
    out_ << '\n';
  }

 private:
  struct Kept {
    std::size_t index;
    int decimals;
  };
  static bool starts(const std::string& s, const char* p) { return s.rfind(p, 0) == 0; }
  // -1: column not traced. Time 1 ms grid -> 3 decimals; torques [Nm] 0.1 mNm; velocity
  // estimate [rad/s] 1e-4; contact force [N] 1 mN; discrete columns as integers.
  static int decimals(const std::string& n) {
    if (n == "t_s") return 3;
    if (starts(n, "r") && n.size() <= 3 && n != "r") return 4;  // r1..r15
    if (starts(n, "qd_est")) return 4;
    if (n == "contact_force_N") return 3;
    if (n == "detected" || n == "level" || n == "severity" || n == "isolated_body" || n == "reaction_active" ||
        n == "strategy" || n == "supervisor")
      return 0;
    return -1;
  }
  std::ostringstream& out_;
  std::vector<Kept> keep_;
};

struct SilTrace {
  const char* name;
  const char* file;  // relative to the source tree
  int decimation;    // trace row every n cycles (plus every row where a detector flag changes)
};

int sil_trace(const SilTrace& t, std::string& text, std::string& error) {
  using namespace momenta::sil_runner;
  const std::string path = std::string(MOMENTA_TRACES_SOURCE_DIR) + "/" + t.file;
  Scenario s;
  std::vector<std::string> errors;
  if (!load_scenario(path, s, errors)) {
    error = path + ": does not load: " + (errors.empty() ? std::string("?") : errors.front());
    return 2;
  }
  s.output.trace_decimation = t.decimation;
  std::ostringstream out;
  out << "# momenta change-indication trace: " << t.name << " (tools/traces/traces_main.cpp)\n"
      << "# source: " << t.file << " (momenta-sil run_scenario), robot " << s.robot << ", " << s.duration_s
      << " s at " << s.control_dt_s * 1e3 << " ms\n"
      << "# rows: every " << t.decimation << " cycles and every cycle where a detector/reaction flag changes\n"
      << "# rounding: t 3 decimals; r_j [Nm] and qd_est_j [rad/s] 4; contact_force_N 3; flags integers\n";
  SelectingSink sink(out);
  RunResult r;
  if (!run_scenario(s, &sink, r, error)) {
    error = path + ": run failed: " + error;
    return 3;
  }
  evaluate_expectations(s, r);
  out << "# end: passed " << (r.passed ? 1 : 0) << ", detected " << (r.detected ? 1 : 0) << ", isolated_link "
      << (r.isolated_link.empty() ? "-" : r.isolated_link) << ", false_positives " << r.false_positives << "\n";
  text = out.str();
  return 0;
}

// --------------------------------------------------------------- ControllerNode on CAN
using Robot = momenta::robots::panda;
using Node = momenta::controller::ControllerNode<Robot, double>;
using Drives = momenta::controller::SilDrivesNode<Robot>;
using Bus = momenta::drivers::LoopbackCanBus<3, 512>;
using Vec = Robot::Vector<double>;
namespace can = momenta::can;
using momenta::platform::CanFrame;

std::string hex32(std::uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%08x", v);
  return buf;
}

// The node's report frames in the trace: "<kind> t=<t>" and the message's fields, one line
// per frame that decodes (the field order and rounding are the trace format's).
void print_fields(std::ostream& out, const can::Status& m) {
  out << " mode=" << static_cast<int>(m.mode) << " faults=" << hex32(m.faults.raw)
      << " reaction=" << static_cast<int>(m.reaction) << " dropped=" << m.dropped_reports
      << " seq=" << static_cast<int>(m.sequence);
}
void print_fields(std::ostream& out, const can::CollisionEvent& m) {
  out << " level=" << static_cast<int>(m.level) << " severity=" << static_cast<int>(m.severity)
      << " reaction=" << static_cast<int>(m.reaction) << " body=" << m.isolated_body << " stamp_us=" << m.timestamp_us
      << " seq=" << static_cast<int>(m.sequence);
}
void print_fields(std::ostream& out, const can::ConfigAck& m) {
  out << " parameter=" << static_cast<int>(m.parameter) << " joint=" << static_cast<int>(m.joint)
      << " result=" << static_cast<int>(m.result) << " transaction=" << static_cast<int>(m.transaction)
      << " value=" << fixed(m.value, 4);
}
template <class Message>
void print_report(std::ostream& out, const CanFrame& f, const char* kind, double t) {
  Message m;
  if (!can::decode(f, m).ok()) return;
  out << kind << " t=" << fixed(t, 3);
  print_fields(out, m);
  out << '\n';
}

// The host's ConfigWrites: (cycle, parameter, joint, value). The first two are applied, the
// third is refused by the detector's own rule (γ_contact >= γ_collision), the fourth by the
// catalogue table (unknown parameter id).
struct HostWrite {
  int cycle;
  std::uint8_t parameter;
  std::uint8_t joint;
  double value;
};

int node_trace(std::string& text, std::string& error) {
  Bus bus;
  Bus::Port* controller_port = bus.attach(false);
  Bus::Port* drives_port = bus.attach(false);
  Bus::Port* host_port = bus.attach(false);  // records the bus like candump and sends ConfigWrites
  Node node(*controller_port);
  Drives drives(*drives_port);

  Node::Config c = Node::default_config();
  if (node.configure(c) != momenta::Status::kOk) {
    error = "node: default configuration refused";
    return 3;
  }
  Vec q0;
  q0 << 0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785;
  Drives::Sensors::Options sensors;
  sensors.encoder_resolution_rad = 2.3968e-5;  // 2^18 counts per turn, as scenario 01
  sensors.joint_torque_noise_std_Nm = 0.02;
  sensors.seed = 7;
  if (!drives.init(Drives::Plant::Options{}, sensors, Drives::Options{}, q0, &error)) return 3;

  // Two pushes on panda_link4 (body 3) along the direction that turns joint 4 hardest: 6 Nm
  // on joint 4 (above γ_contact = 5 % of 87 Nm = 4.35 Nm, below γ_collision = 8.7 Nm: contact
  // level, no reaction) and 20 Nm (collision: stop + hold, latched).
  const int body = 3;
  const Eigen::Vector3d point(0.1, 0.1, 0.0);
  Robot::Jacobian<double> J;
  Robot::point_jacobian(body, point, q0, J);
  const Eigen::Vector3d column = J.block<3, 1>(0, body);
  struct Push {
    double start_s, duration_s, tau_Nm;
  };
  for (const Push p : {Push{0.20, 0.15, 6.0}, Push{0.55, 0.10, 20.0}}) {
    momenta::sil::ScriptedForce f;
    f.body = body;
    f.point_in_body_m = point;
    f.direction_root = column.normalized();
    f.profile.kind = momenta::sil::ProfileKind::kPulse;
    f.profile.magnitude_N = p.tau_Nm / column.norm();
    f.profile.start_s = p.start_s;
    f.profile.duration_s = p.duration_s;
    if (drives.plant().contacts().add_scripted_force(f, &error) < 0) return 3;
  }
  const HostWrite writes[] = {
      {50, static_cast<std::uint8_t>(can::ConfigParameter::kHeartbeatPeriod), can::kAllJoints, 20.0},
      {60, static_cast<std::uint8_t>(can::ConfigParameter::kDebounceOnSamples), can::kAllJoints, 2.0},
      {70, static_cast<std::uint8_t>(can::ConfigParameter::kContactThreshold), 3, 50.0},
      {80, 99, can::kAllJoints, 1.0},
  };

  std::ostringstream out;
  out << "# momenta change-indication trace: panda_node_loopback (tools/traces/traces_main.cpp)\n"
      << "# ControllerNode<panda> default_config + SilDrivesNode (nominal rigid plant, encoder 2.3968e-5 rad,\n"
      << "# torque noise 0.02 Nm seed 7) over the loopback bus, classic frames, lock-step, 1 ms, 900 cycles;\n"
      << "# pushes on panda_link4: 6 Nm on joint 4 at 0.20-0.35 s, 20 Nm at 0.55-0.65 s; ConfigWrites at\n"
      << "# cycles 50 (heartbeat 20 ms), 60 (debounce_on 2), 70 (contact 50 Nm on joint 4: refused), 80 (unknown id)\n"
      << "# rows: every 10 cycles and every cycle where level/body/strategy/mode/stop changes; then every\n"
      << "# Status / CollisionEvent / ConfigAck frame the node sent; then frame counts per id and an\n"
      << "# FNV-1a hash over every frame on the bus (id, length, data)\n"
      << "# rounding: t 3 decimals; r_j, cmd_j [Nm] and qd_est_j [rad/s] 4; fault words hex\n";
  out << "t_s";
  for (int j = 1; j <= Robot::kDof; ++j) out << " r" << j;
  for (int j = 1; j <= Robot::kDof; ++j) out << " qd_est" << j;
  for (int j = 1; j <= Robot::kDof; ++j) out << " cmd" << j;
  out << " level severity body strategy latched mode faults stop\n";

  std::ostringstream frames;
  std::map<std::uint32_t, int> per_id;
  std::uint64_t hash = 1469598103934665603ull;  // FNV-1a 64
  auto mix = [&](std::uint8_t b) {
    hash ^= b;
    hash *= 1099511628211ull;
  };
  const int cycles = 900;
  std::string last_state;
  drives.start();
  for (int k = 0; k < cycles; ++k) {
    for (const HostWrite& w : writes) {
      if (w.cycle != k) continue;
      can::ConfigWrite m;
      m.parameter = w.parameter;
      m.joint = w.joint;
      m.transaction = static_cast<std::uint8_t>(k);
      m.value = w.value;
      CanFrame f;
      if (!can::encode(m, f).ok() || host_port->send(f) != momenta::platform::TxResult::kOk) {
        error = "node: ConfigWrite could not be sent";
        return 3;
      }
    }
    node.run_cycle(static_cast<std::uint64_t>(k) * 1000u);
    drives.step();
    const double t = k * 1e-3;
    CanFrame f;
    while (host_port->receive(f) == momenta::platform::RxResult::kFrame) {
      ++per_id[f.id];
      for (int b = 0; b < 4; ++b) mix(static_cast<std::uint8_t>(f.id >> (8 * b)));
      mix(f.length);
      for (int b = 0; b < f.length; ++b) mix(f.data[b]);
      switch (can::identify(f).kind) {
        case can::MessageKind::kStatus: print_report<can::Status>(frames, f, "status", t); break;
        case can::MessageKind::kCollisionEvent: print_report<can::CollisionEvent>(frames, f, "event", t); break;
        case can::MessageKind::kConfigAck: print_report<can::ConfigAck>(frames, f, "ack", t); break;
        default: break;  // commands and joint states: counted and hashed only
      }
    }

    std::ostringstream state;
    state << static_cast<int>(node.detection().level) << ' ' << node.detection().severity << ' ' << node.isolated_body()
          << ' ' << static_cast<int>(node.reaction_state().strategy) << ' ' << (node.reaction_state().latched ? 1 : 0)
          << ' ' << static_cast<int>(node.mode()) << ' ';
    const std::string discrete = state.str() + hex32(node.stop_reasons());
    if (k % 10 == 0 || discrete != last_state || k == cycles - 1) {
      out << fixed(t, 3);
      for (int j = 0; j < Robot::kDof; ++j) out << ' ' << fixed(node.residual()(j), 4);
      for (int j = 0; j < Robot::kDof; ++j) out << ' ' << fixed(node.velocity_estimate()(j), 4);
      for (int j = 0; j < Robot::kDof; ++j) out << ' ' << fixed(node.command().value(j), 4);
      out << ' ' << state.str() << hex32(node.fault_word()) << ' ' << hex32(node.stop_reasons()) << '\n';
    }
    last_state = discrete;
  }
  out << frames.str();
  for (const auto& [id, n] : per_id) out << "frames id=" << hex32(id) << " count=" << n << '\n';
  char h[32];
  std::snprintf(h, sizeof h, "%016llx", static_cast<unsigned long long>(hash));
  out << "# end: fnv1a64 " << h << "\n";
  text = out.str();
  return 0;
}

int usage(const char* why) {
  std::fprintf(stderr, "momenta-traces: %s\nusage: momenta-traces --out DIR\n", why);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string out_dir;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out" && i + 1 < argc) {
      out_dir = argv[++i];
    } else {
      return usage(("unknown or incomplete argument '" + a + "'").c_str());
    }
  }
  if (out_dir.empty()) return usage("--out DIR is required");
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) {
    std::fprintf(stderr, "momenta-traces: %s: %s\n", out_dir.c_str(), ec.message().c_str());
    return 2;
  }
  const SilTrace sil[] = {
      {"planar2r_step_force", "tests/sil/good/planar2r_step_force.json", 20},
      {"panda_obstacle_stop", "tests/sil/scenarios/01_panda_cartesian_obstacle.json", 25},
  };
  for (const SilTrace& t : sil) {
    std::string text, error;
    if (const int st = sil_trace(t, text, error); st != 0) {
      std::fprintf(stderr, "momenta-traces: %s\n", error.c_str());
      return st;
    }
    if (!write_atomically(fs::path(out_dir) / (std::string(t.name) + ".trace"), text, error)) {
      std::fprintf(stderr, "momenta-traces: %s\n", error.c_str());
      return 3;
    }
  }
  std::string text, error;
  if (const int st = node_trace(text, error); st != 0) {
    std::fprintf(stderr, "momenta-traces: panda_node_loopback: %s\n", error.c_str());
    return st;
  }
  if (!write_atomically(fs::path(out_dir) / "panda_node_loopback.trace", text, error)) {
    std::fprintf(stderr, "momenta-traces: %s\n", error.c_str());
    return 3;
  }
  return 0;
}
