// momenta-sil — the CAN sensor path's round trips (can_path.h): the catalogue's own encoders
// and decoders, one sample at a time. Compiled -O3 (sim/runner/CMakeLists.txt; the figures: can_path.h).
#include <momenta/sim/runner/can_path.h>

namespace momenta::sil_runner::can_path_detail {

namespace {

bool fail(const char* step, const can::CodecResult& r, int joint, std::string& why) {
  why = std::string(step) + " " + (r.message != nullptr ? r.message : "?");
  if (joint >= 0) why += std::to_string(joint);
  if (r.signal != nullptr) why += std::string(".") + r.signal;
  why += std::string(": ") + can::to_string(r.status) + " (" + (r.reason != nullptr ? r.reason : "") + ")";
  return false;
}

}  // namespace

bool pass_classic(int n, std::uint8_t sequence, Sample& x, long long& frames, std::string& why) {
  for (int j = 0; j < n; ++j) {
    const auto u = static_cast<std::size_t>(j);
    can::JointState m;
    m.joint = j;
    m.q_rad = x.q[u];
    m.qd_rad_s = x.qd[u];
    m.effort = x.tau[u];
    m.effort_kind = can::EffortKind::kJointTorque;
    m.sequence = sequence;
    platform::CanFrame f;
    const can::CodecResult e = can::encode(m, f);
    if (!e.ok()) return fail("encode", e, j, why);
    can::JointState d;
    const can::CodecResult r = can::decode(f, d);
    if (!r.ok()) return fail("decode", r, j, why);
    if (d.joint != j || d.effort_kind != can::EffortKind::kJointTorque || d.sequence != sequence) {
      why = "JointState" + std::to_string(j) + ": decoded joint/effort kind/sequence differ from the sent ones";
      return false;
    }
    x.q[u] = d.q_rad;
    x.qd[u] = d.qd_rad_s;
    x.tau[u] = d.effort;
    ++frames;
  }
  return true;
}

bool pass_fd(int n, std::uint8_t sequence, double t_s, Sample& x, long long& frames, std::string& why) {
  can::JointStatesFd m;
  m.joint_count = n;
  m.effort_kind = can::EffortKind::kJointTorque;
  m.timestamp_us = static_cast<std::uint64_t>(t_s * 1e6 + 0.5);
  m.sequence = sequence;
  for (int j = 0; j < n; ++j) {
    const auto u = static_cast<std::size_t>(j);
    m.q_rad[u] = x.q[u];
    m.qd_rad_s[u] = x.qd[u];
    m.effort[u] = x.tau[u];
  }
  platform::CanFrame f;
  const can::CodecResult e = can::encode(m, f);
  if (!e.ok()) return fail("encode", e, -1, why);
  can::JointStatesFd d;
  const can::CodecResult r = can::decode(f, d);
  if (!r.ok()) return fail("decode", r, -1, why);
  if (d.joint_count != n || d.effort_kind != can::EffortKind::kJointTorque || d.sequence != sequence) {
    why = "JointStatesFd: decoded joint count/effort kind/sequence differ from the sent ones";
    return false;
  }
  for (int j = 0; j < n; ++j) {
    const auto u = static_cast<std::size_t>(j);
    x.q[u] = d.q_rad[u];
    x.qd[u] = d.qd_rad_s[u];
    x.tau[u] = d.effort[u];
  }
  ++frames;
  return true;
}

}  // namespace momenta::sil_runner::can_path_detail
