// momenta-dbc-decode end to end: frames encoded by the C++ codec are written as a candump -L
// log, decoded by the CLI with momenta.dbc, and the JSON lines are compared with the messages;
// bad log lines give "file:line: reason" on stderr and exit status 1, a bad DBC exit status 2.
#include <momenta/protocol/catalogue.h>

#include <nlohmann/json.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <CppUTest/TestHarness.h>

using momenta::platform::CanFrame;

namespace {

std::string candump_line(double t, const CanFrame& f) {
  char id[16];
  std::snprintf(id, sizeof id, f.extended ? "%08X" : "%03X", static_cast<unsigned>(f.id));
  std::string hex;
  for (unsigned i = 0; i < f.length; ++i) {
    char b[3];
    std::snprintf(b, sizeof b, "%02X", f.data[i]);
    hex += b;
  }
  char ts[32];
  std::snprintf(ts, sizeof ts, "(%.6f)", t);
  return std::string(ts) + " vcan0 " + id + (f.fd ? (f.bit_rate_switch ? "##1" : "##0") : "#") + hex;
}

struct Run {
  int status = -1;
  std::vector<nlohmann::json> lines;
  std::string err;
};

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Run run_decoder(const std::string& dbc, const std::string& log_text) {
  const std::string base = "/tmp/momenta_dbc_cli_" + std::to_string(getpid());
  {
    std::ofstream log(base + ".log");
    log << log_text;
  }
  const std::string cmd = std::string(MOMENTA_DBC_DECODE) + " --dbc " + dbc + " " + base + ".log > " + base +
                          ".out 2> " + base + ".err";
  Run r;
  const int raw = std::system(cmd.c_str());
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  std::istringstream out(slurp(base + ".out"));
  std::string line;
  while (std::getline(out, line)) {
    const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);  // no exceptions
    CHECK_TEXT(!j.is_discarded(), ("not JSON: " + line).c_str());
    r.lines.push_back(j);
  }
  r.err = slurp(base + ".err");
  std::remove((base + ".log").c_str());
  std::remove((base + ".out").c_str());
  std::remove((base + ".err").c_str());
  return r;
}

// j[a][b] as a string, "" when absent (a missing key must fail the check, not throw).
std::string text_at(const nlohmann::json& j, const char* a, const char* b) {
  if (!j.contains(a) || !j[a].contains(b) || !j[a][b].is_string()) return "";
  return j[a][b].get<std::string>();
}

}  // namespace

TEST_GROUP(DecodeCli){};

TEST(DecodeCli, DecodesCatalogueFramesToJsonLines) {
  momenta::can::CollisionEvent event;
  event.detected = true;
  event.level = momenta::can::EventLevel::kCollision;
  event.severity = 3;
  event.reaction = 3;
  event.isolated_body = 4;
  event.timestamp_us = 1234567;
  event.sequence = 17;
  momenta::can::Status status;
  status.faults.set(momenta::fault::kSequenceGap | momenta::fault::kNonFiniteInput);
  status.mode = momenta::can::ControllerMode::kReacting;
  status.sequence = 200;
  momenta::can::JointStatesFd states;
  states.joint_count = 7;
  states.timestamp_us = 42;
  for (int j = 0; j < 7; ++j) states.q_rad[static_cast<std::size_t>(j)] = -0.5 + 0.25 * j;
  momenta::can::ConfigAck ack;
  ack.parameter = static_cast<std::uint8_t>(momenta::can::ConfigParameter::kContactThreshold);
  ack.joint = 2;
  ack.transaction = 9;
  ack.value = 4.35;

  CanFrame fe, fs, fj, fa;
  CHECK(momenta::can::encode(event, fe).ok());
  CHECK(momenta::can::encode(status, fs).ok());
  CHECK(momenta::can::encode(states, fj).ok());
  CHECK(momenta::can::encode(ack, fa).ok());
  const std::string log = candump_line(10.0, fe) + "\n" + candump_line(10.001, fs) + "\n" +
                          candump_line(10.002, fj) + "\n" + candump_line(10.003, fa) + "\n" +
                          "(10.004000) vcan0 555#01\n" + "(10.005000) vcan0 20000004#0004000000000000\n";
  const Run r = run_decoder(MOMENTA_CAN_DBC, log);
  STRCMP_EQUAL("", r.err.c_str());
  CHECK_EQUAL(0, r.status);
  CHECK_EQUAL(6u, r.lines.size());

  const nlohmann::json& e = r.lines[0];
  STRCMP_EQUAL("CollisionEvent", e["name"].get<std::string>().c_str());
  DOUBLES_EQUAL(10.0, e["t"].get<double>(), 1e-9);
  CHECK_EQUAL(0x100, e["id"].get<int>());
  CHECK_EQUAL(4, e["signals"]["isolated_body"].get<int>());
  CHECK_EQUAL(1234567, e["signals"]["timestamp_us"].get<long long>());
  CHECK_EQUAL(17, e["signals"]["sequence"].get<int>());
  STRCMP_EQUAL("collision", text_at(e, "labels", "level").c_str());
  STRCMP_EQUAL("reflex", text_at(e, "labels", "reaction").c_str());

  const nlohmann::json& s = r.lines[1];
  STRCMP_EQUAL("Status", s["name"].get<std::string>().c_str());
  CHECK_EQUAL(status.faults.raw, s["signals"]["fault_word"].get<std::uint32_t>());
  STRCMP_EQUAL("reacting", text_at(s, "labels", "mode").c_str());

  const nlohmann::json& j = r.lines[2];
  STRCMP_EQUAL("JointStatesFd", j["name"].get<std::string>().c_str());
  CHECK(j["fd"].get<bool>());
  CHECK_EQUAL(7, j["signals"]["joint_count"].get<int>());
  for (int k = 0; k < 7; ++k) {
    DOUBLES_EQUAL(-0.5 + 0.25 * k, j["signals"]["J" + std::to_string(k) + "_q_rad"].get<double>(), 1e-9);
  }

  const nlohmann::json& a = r.lines[3];
  STRCMP_EQUAL("ConfigAck", a["name"].get<std::string>().c_str());
  DOUBLES_EQUAL(4.35, a["signals"]["value"].get<double>(), 1e-9);
  STRCMP_EQUAL("contact_threshold", text_at(a, "labels", "parameter").c_str());
  STRCMP_EQUAL("applied", text_at(a, "labels", "result").c_str());

  CHECK(r.lines[4]["name"].is_null());
  CHECK(r.lines[5]["error"].get<bool>());
}

TEST(DecodeCli, BadLogLinesAreReportedWithFileAndLineAndDecodingGoesOn) {
  momenta::can::Status status;
  CanFrame fs;
  CHECK(momenta::can::encode(status, fs).ok());
  const std::string good = candump_line(1.0, fs);
  const std::string log = good + "\n" + "garbage\n" + "(1.1) vcan0 117#0000\n" +  // Status id, 2 bytes
                          "(1.2) vcan0 117##1" + std::string(16, '0') + "\n" + good + "\n";
  const Run r = run_decoder(MOMENTA_CAN_DBC, log);
  CHECK_EQUAL(1, r.status);
  CHECK_EQUAL(2u, r.lines.size());
  CHECK_TEXT(r.err.find(".log:2: expected '(timestamp)'") != std::string::npos, r.err.c_str());
  CHECK_TEXT(r.err.find(".log:3: frame length 2 differs from DBC message Status (8 bytes)") != std::string::npos,
             r.err.c_str());
  CHECK_TEXT(r.err.find(".log:4: CAN FD frame for DBC message Status") != std::string::npos, r.err.c_str());
}

// issue 13: invalid UTF-8 in an interface name made j.dump() throw: the decoder aborted,
// the frames still buffered were lost and the last line was cut. Now every line comes out
// (the bad bytes as U+FFFD) and the run is clean.
TEST(DecodeCli, InvalidUtf8InTheLogNeitherThrowsNorLosesLines) {
  momenta::can::Status status;
  CanFrame fs;
  CHECK(momenta::can::encode(status, fs).ok());
  const std::string good = candump_line(1.0, fs);
  std::string log;
  for (int i = 0; i < 100; ++i) log += good + "\n";
  std::string bad = good;
  bad.replace(bad.find("vcan0"), 5, "vc\xff\xfe" "0");
  log += bad + "\n" + good + "\n";
  const Run r = run_decoder(MOMENTA_CAN_DBC, log);
  CHECK_EQUAL(0, r.status);
  CHECK_EQUAL(102u, r.lines.size());
  STRCMP_EQUAL("vc\xef\xbf\xbd\xef\xbf\xbd" "0", r.lines[100]["interface"].get<std::string>().c_str());
  STRCMP_EQUAL("Status", r.lines[101]["name"].get<std::string>().c_str());
}

// issue 13: the same j.dump() threw on invalid UTF-8 in a VAL_ label of the DBC. A copy of
// momenta.dbc whose CollisionEvent level 2 is named "coll\xff\xfeision": the event decodes,
// the label comes out with U+FFFD for each bad byte, the following frame is not lost.
TEST(DecodeCli, InvalidUtf8InAValueLabelNeitherThrowsNorLosesLines) {
  std::string dbc = slurp(MOMENTA_CAN_DBC);
  const std::string label = "2 \"collision\"";
  const std::size_t at = dbc.find(label, dbc.find("VAL_ 256 level"));
  CHECK(at != std::string::npos);
  dbc.replace(at, label.size(), "2 \"coll\xff\xfeision\"");
  const std::string path = "/tmp/momenta_dbc_cli_val_" + std::to_string(getpid()) + ".dbc";
  {
    std::ofstream out(path);
    out << dbc;
  }
  momenta::can::CollisionEvent event;
  event.detected = true;
  event.level = momenta::can::EventLevel::kCollision;
  event.severity = 3;
  momenta::can::Status status;
  CanFrame fe, fs;
  CHECK(momenta::can::encode(event, fe).ok());
  CHECK(momenta::can::encode(status, fs).ok());
  const Run r = run_decoder(path, candump_line(1.0, fe) + "\n" + candump_line(1.1, fs) + "\n");
  std::remove(path.c_str());
  CHECK_EQUAL(0, r.status);
  CHECK_EQUAL(2u, r.lines.size());
  STRCMP_EQUAL("coll\xef\xbf\xbd\xef\xbf\xbd" "ision", text_at(r.lines[0], "labels", "level").c_str());
  STRCMP_EQUAL("Status", r.lines[1]["name"].get<std::string>().c_str());
}

TEST(DecodeCli, OutOfRangeValuesAreFlagged) {
  // A JointState0 whose q count is the most negative code (-2^23): outside [min|max].
  const Run r = run_decoder(MOMENTA_CAN_DBC, "(1.0) vcan0 102#0000800000000000\n");
  CHECK_EQUAL(0, r.status);
  CHECK_EQUAL(1u, r.lines.size());
  STRCMP_EQUAL("q_rad", r.lines[0]["out_of_range"][0].get<std::string>().c_str());
}

TEST(DecodeCli, BadDbcAndUsageErrorsExitWithStatus2AndNoOutput) {
  const std::string bad_dbc = "/tmp/momenta_bad_" + std::to_string(getpid()) + ".dbc";
  {
    std::ofstream out(bad_dbc);
    out << "VERSION \"\"\nBO_ 1 M: 8 A\n SG_ a : 0|8@3+ (1,0) [0|0] \"\" B\n";
  }
  const Run r = run_decoder(bad_dbc, "(1.0) vcan0 001#00\n");
  std::remove(bad_dbc.c_str());
  CHECK_EQUAL(2, r.status);
  CHECK(r.lines.empty());
  CHECK_TEXT(r.err.find(bad_dbc + ":3: signal a: byte order") != std::string::npos, r.err.c_str());

  const int raw = std::system((std::string(MOMENTA_DBC_DECODE) + " > /dev/null 2>&1").c_str());
  CHECK_EQUAL(2, WEXITSTATUS(raw));
}

TEST(DecodeCli, IdShiftDecodesAnotherNodesBlock) {
  momenta::can::IdMap node1;
  node1.node = 1;
  momenta::can::EnergyResidual m;
  m.sigma_W = -12.345;
  m.sequence = 3;
  CanFrame f;
  CHECK(momenta::can::encode(m, f, node1).ok());
  CHECK_EQUAL(0x136u, f.id);
  const std::string log = candump_line(2.0, f) + "\n";
  Run plain = run_decoder(MOMENTA_CAN_DBC, log);
  CHECK_EQUAL(1u, plain.lines.size());
  CHECK(plain.lines[0]["name"].is_null());  // 0x136 is no message of node 0

  const std::string base = "/tmp/momenta_dbc_shift_" + std::to_string(getpid());
  {
    std::ofstream out(base + ".log");
    out << log;
  }
  const std::string cmd = std::string(MOMENTA_DBC_DECODE) + " --dbc " + MOMENTA_CAN_DBC + " --id-shift 0x20 < " +
                          base + ".log > " + base + ".out";  // the log from stdin
  const int raw = std::system(cmd.c_str());
  CHECK_EQUAL(0, WEXITSTATUS(raw));
  const nlohmann::json j = nlohmann::json::parse(slurp(base + ".out"), nullptr, false);
  std::remove((base + ".log").c_str());
  std::remove((base + ".out").c_str());
  CHECK(!j.is_discarded());
  CHECK(j.contains("name") && j["name"].is_string());
  STRCMP_EQUAL("EnergyResidual", j["name"].get<std::string>().c_str());
  DOUBLES_EQUAL(-12.345, j["signals"]["sigma_W"].get<double>(), 1e-9);
}

namespace {
std::string write_temp_dbc(const std::string& tag, const std::string& text) {
  const std::string path = "/tmp/momenta_" + tag + "_" + std::to_string(getpid()) + ".dbc";
  std::ofstream out(path);
  out << text;
  return path;
}
}  // namespace

// issue 13: a DBC offset beyond the 64-bit range went through static_cast<uint64_t> (UB; it
// printed 18446744073709551615). The JSON value is the exact integer when it fits 64 bits,
// else the double raw * factor + offset.
TEST(DecodeCli, IntegerValuesBeyond64BitsComeOutAsDoubles) {
  const std::string dbc = write_temp_dbc(
      "big_offset", "VERSION \"\"\nBO_ 1 M: 4 A\n"
                    " SG_ a : 0|8@1+ (1,1e30) [0|0] \"\" B\n"
                    " SG_ b : 8|8@1+ (1,9223372036854775808) [0|0] \"\" B\n"   // 2^63: still exact
                    " SG_ c : 16|8@1+ (1,18446744073709551615) [0|0] \"\" B\n"  // rounds to 2^64
                    " SG_ d : 24|8@1- (1,-1e30) [0|0] \"\" B\n");
  const Run r = run_decoder(dbc, "(1.0) vcan0 001#05050505\n");
  std::remove(dbc.c_str());
  CHECK_EQUAL(0, r.status);
  CHECK_EQUAL(1u, r.lines.size());
  const nlohmann::json& sig = r.lines[0]["signals"];
  CHECK(sig["a"].is_number_float());
  DOUBLES_EQUAL(1e30, sig["a"].get<double>(), 0.0);
  CHECK(sig["b"].is_number_unsigned());
  CHECK(sig["b"].get<std::uint64_t>() == 9223372036854775813ull);  // 2^63 + 5, exactly
  CHECK(sig["c"].is_number_float());  // 5 + 2^64 does not fit
  DOUBLES_EQUAL(18446744073709551616.0, sig["c"].get<double>(), 0.0);
  CHECK(sig["d"].is_number_float());
  DOUBLES_EQUAL(-1e30, sig["d"].get<double>(), 0.0);
}

// issue 13: a directory as DBC or as log exited 0 with no output (an ifstream opens a
// directory and reads nothing). Now exit 2 and the reason.
TEST(DecodeCli, ADirectoryAsDbcOrLogIsAnInputError) {
  const std::string base = "/tmp/momenta_dbc_dir_" + std::to_string(getpid());
  int raw = std::system((std::string(MOMENTA_DBC_DECODE) + " --dbc /tmp /dev/null > " + base + ".out 2> " + base +
                         ".err").c_str());
  CHECK_EQUAL(2, WEXITSTATUS(raw));
  CHECK_TEXT(slurp(base + ".err").find("/tmp: is a directory, not a DBC file") != std::string::npos,
             slurp(base + ".err").c_str());
  CHECK(slurp(base + ".out").empty());
  raw = std::system((std::string(MOMENTA_DBC_DECODE) + " --dbc " + MOMENTA_CAN_DBC + " /tmp > " + base + ".out 2> " +
                     base + ".err").c_str());
  CHECK_EQUAL(2, WEXITSTATUS(raw));
  CHECK_TEXT(slurp(base + ".err").find("/tmp: is a directory, not a candump log") != std::string::npos,
             slurp(base + ".err").c_str());
  CHECK(slurp(base + ".out").empty());
  std::remove((base + ".out").c_str());
  std::remove((base + ".err").c_str());
}

// issue 13: a log with CR-only line ends (and a DBC with them) decoded nothing and exited
// 0. The log is one line with carriage returns inside: a bad line with the reason, exit 1;
// the DBC is an input error, exit 2.
TEST(DecodeCli, CarriageReturnOnlyLineEndsAreReported) {
  momenta::can::Status status;
  CanFrame fs;
  CHECK(momenta::can::encode(status, fs).ok());
  const std::string good = candump_line(1.0, fs);
  Run r = run_decoder(MOMENTA_CAN_DBC, good + "\r" + good + "\r");
  CHECK_EQUAL(1, r.status);
  CHECK(r.lines.empty());
  CHECK_TEXT(r.err.find(".log:1: carriage return inside the line") != std::string::npos, r.err.c_str());
  // CR LF is fine.
  r = run_decoder(MOMENTA_CAN_DBC, good + "\r\n" + good + "\r\n");
  CHECK_EQUAL(0, r.status);
  CHECK_EQUAL(2u, r.lines.size());

  const std::string dbc = write_temp_dbc("cr_only", "VERSION \"\"\rBO_ 1 M: 1 A\r SG_ a : 0|8@1+ (1,0) [0|0] \"\" B\r");
  r = run_decoder(dbc, "(1.0) vcan0 001#05\n");
  std::remove(dbc.c_str());
  CHECK_EQUAL(2, r.status);
  CHECK(r.lines.empty());
  CHECK_TEXT(r.err.find(dbc + ":1: carriage return inside the line") != std::string::npos, r.err.c_str());
}
