// Writes the generated seed corpora (frames encoded by the catalogue codec, candump logs of
// them, controller-node scripts) into tests/fuzz/corpus/. Run once after a catalogue change:
//   build/fuzz/make_seeds tests/fuzz/corpus
// (file seeds — URDFs, configs, scenarios, the DBC — are copies of shipped files.)
#include <momenta/protocol/catalogue.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

namespace can = momenta::can;
using momenta::platform::CanFrame;

namespace {
std::string out_dir;
int failures = 0;

void write(const std::string& harness, const std::string& name, const std::vector<std::uint8_t>& bytes) {
  std::ofstream f(out_dir + "/" + harness + "/" + name, std::ios::binary);
  f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!f) {
    std::fprintf(stderr, "cannot write %s/%s\n", harness.c_str(), name.c_str());
    ++failures;
  }
}

std::vector<CanFrame> frames;
std::vector<std::string> names;

template <class Msg>
void add(const char* name, const Msg& m) {
  CanFrame f;
  const can::CodecResult r = can::encode(m, f);
  if (!r.ok()) {
    std::fprintf(stderr, "encode %s: %s\n", name, r.reason);
    ++failures;
    return;
  }
  frames.push_back(f);
  names.push_back(name);
}

// fuzz_can_catalogue layout (see the harness): default IdMap, flags, id, length, payload.
std::vector<std::uint8_t> catalogue_input(const CanFrame& f) {
  const can::IdMap ids;
  std::vector<std::uint8_t> b;
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<std::uint8_t>(ids.base_id >> (8 * i)));
  b.push_back(ids.node);
  b.push_back(static_cast<std::uint8_t>((ids.extended ? 1 : 0) | (ids.fd_bit_rate_switch ? 2 : 0) |
                                        (f.extended ? 4 : 0) | (f.fd ? 8 : 0) | (f.bit_rate_switch ? 16 : 0)));
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<std::uint8_t>(f.id >> (8 * i)));
  b.push_back(f.length);
  b.insert(b.end(), f.data, f.data + f.length);
  return b;
}

std::string candump_line(const CanFrame& f, int k) {
  char head[64];
  std::snprintf(head, sizeof head, "(1700000000.%06d) vcan0 %03X#", k, f.id);
  std::string s = head;
  if (f.fd) s += f.bit_rate_switch ? "#1" : "#0";
  for (int i = 0; i < f.length; ++i) {
    char h[3];
    std::snprintf(h, sizeof h, "%02X", f.data[i]);
    s += h;
  }
  return s + "\n";
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_seeds CORPUS_DIR\n");
    return 2;
  }
  out_dir = argv[1];

  can::JointState js;
  js.joint = 3;
  js.q_rad = -2.356;
  js.qd_rad_s = 0.25;
  js.effort = -12.5;
  js.sequence = 7;
  add("joint_state", js);
  can::JointStatesFd jsfd;
  jsfd.joint_count = 7;
  for (int j = 0; j < 7; ++j) jsfd.q_rad[static_cast<std::size_t>(j)] = 0.1 * j;
  jsfd.timestamp_us = 123456;
  add("joint_states_fd", jsfd);
  can::JointCommand jc;
  jc.joint = 1;
  jc.tau_Nm = 3.5;
  jc.mode = can::DriveMode::kTorque;
  add("joint_command", jc);
  can::JointCommandsFd jcfd;
  jcfd.joint_count = 7;
  add("joint_commands_fd", jcfd);
  can::ResidualBlock rb;
  rb.high = true;
  rb.r_Nm = {{1.0, -2.0, 0.5, 0.0}};
  add("residual_hi", rb);
  can::ResidualStreamFd rs;
  rs.joint_count = 7;
  rs.sigma_W = 1.5;
  add("residual_stream_fd", rs);
  can::EnergyResidual er;
  er.sigma_W = -3.25;
  add("energy_residual", er);
  can::CollisionEvent ce;
  ce.detected = true;
  ce.level = can::EventLevel::kCollision;
  ce.severity = 2;
  ce.reaction = 2;
  ce.isolated_body = 4;
  ce.timestamp_us = 99000;
  add("collision_event", ce);
  can::Status st;
  add("status", st);
  can::ConfigWrite cw;
  cw.parameter = static_cast<std::uint8_t>(can::ConfigParameter::kContactThreshold);
  cw.joint = 2;
  cw.value = 7.0;
  cw.transaction = 1;
  add("config_write", cw);
  can::ConfigAck ca;
  ca.parameter = cw.parameter;
  ca.joint = 2;
  ca.value = 7.0;
  add("config_ack", ca);

  std::string log;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    write("fuzz_can_catalogue", names[i], catalogue_input(frames[i]));
    log += candump_line(frames[i], static_cast<int>(i));
  }
  write("fuzz_candump_decoder", "catalogue_frames.log", std::vector<std::uint8_t>(log.begin(), log.end()));
  const std::string odd = "(1700000000.000001) vcan0 20000080#0000000000000000\n"
                          "(1700000000.000002) vcan1 12345678#00\n"
                          "(1700000000.000003) vcan0 100#R\n";
  write("fuzz_candump_decoder", "error_extended_remote.log", std::vector<std::uint8_t>(odd.begin(), odd.end()));

  // Controller scripts: op 1|4 = a cycle with a sample at rest; 0 = raw frame; 3 = ConfigWrite.
  std::vector<std::uint8_t> idle(300, 5);
  write("fuzz_controller_intake", "cycles_at_rest", idle);
  std::vector<std::uint8_t> cfg(20, 5);
  cfg.push_back(3);
  cfg.push_back(cw.parameter);
  cfg.push_back(cw.joint);
  cfg.push_back(9);
  const double v = 7.0;
  const auto* vb = reinterpret_cast<const std::uint8_t*>(&v);
  cfg.insert(cfg.end(), vb, vb + sizeof v);
  cfg.insert(cfg.end(), 20, 5);
  write("fuzz_controller_intake", "config_write", cfg);
  std::vector<std::uint8_t> raw(10, 5);
  for (const CanFrame& f : frames) {
    raw.push_back(0);
    raw.push_back(static_cast<std::uint8_t>((f.extended ? 1 : 0) | (f.fd ? 2 : 0) | (f.bit_rate_switch ? 4 : 0)));
    const std::uint16_t id = static_cast<std::uint16_t>(f.id - 0x100u);
    raw.push_back(static_cast<std::uint8_t>(id & 0xFF));
    raw.push_back(static_cast<std::uint8_t>(id >> 8));
    raw.push_back(f.length);
    raw.insert(raw.end(), f.data, f.data + f.length);
    raw.push_back(5);
  }
  write("fuzz_controller_intake", "catalogue_frames", raw);
  return failures == 0 ? 0 : 1;
}
