// momenta-controller --thresholds FILE (tools/can/src/node_thresholds.h): the node detects
// with the calibrated file's thresholds, read by the same reader the SIL scenarios use
// (sim/runner thresholds_file.h), and a bad file is refused with its path and reason.
//
// Physics of the check (as NodeConfig.ThresholdWriteChangesTheDetectedLevel): the drive holds
// the arm still with the gravity torque minus τ_K on joint 1; the momentum residual settles
// at r_1 = τ_K (ṗ = 0 = τ − g + τ_K), the other joints stay at 0. τ_K = 10 Nm lies between
// the default thresholds (5 % / 10 % of the Panda's 87 Nm: γ_contact,1 = 4.35, γ_collision,1
// = 8.7 Nm -> collision) and the file's (γ_contact,1 = 11 Nm -> nothing), 20 Nm between the
// file's contact and collision thresholds (11 / 40 Nm -> contact).
#include "node_test_support.h"
#include "node_thresholds.h"

#include <CppUTest/TestHarness.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <unistd.h>

using namespace node_test;
using momenta::drivers::FakeCanPort;

namespace {

// A thresholds file as `./momenta calibrate` writes it (the fields the reader needs).
std::string thresholds_json(const char* robot, const char* contact, const char* collision) {
  return std::string("{\"format\": \"momenta-thresholds/1\", \"robot\": \"") + robot + "\", \"contact_Nm\": " +
         contact + ", \"collision_Nm\": " + collision + "}\n";
}
const char* const kContact = "[11.0, 11.0, 11.0, 11.0, 2.0, 2.0, 2.0]";
const char* const kCollision = "[40.0, 40.0, 40.0, 40.0, 8.0, 8.0, 8.0]";

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = "/tmp/momenta_node_thresholds_" + std::to_string(::getpid()) + "_" + name;
  std::ofstream(path) << text;
  return path;
}

// Runs `cycles` cycles of a node configured with `config` against a drive offset by -tau_k on
// joint 1 and returns what it sent.
TxLog run_node(const Node::Config& config, double tau_k, int cycles) {
  FakeCanPort port{true};
  Node node{port};
  CHECK_EQUAL(static_cast<int>(momenta::Status::kOk), static_cast<int>(node.configure(config)));
  StaticDrive drive;
  drive.tau(1) -= tau_k;
  TxLog seen;
  for (int i = 0; i < cycles; ++i) {
    drive.send(port);
    node.run_cycle(0);
    seen.take_all(port);
  }
  return seen;
}

}  // namespace

TEST_GROUP(NodeThresholdsFile) {
  std::string file;
  void setup() override { file = write_temp("ok.json", thresholds_json("panda", kContact, kCollision)); }
  void teardown() override { std::remove(file.c_str()); }
};

TEST(NodeThresholdsFile, LoadsTheFileValuesIntoBothMotionPhases) {
  Node::Config c = Node::default_config();
  std::string why;
  CHECK_TRUE_TEXT(momenta::tools::load_node_thresholds<Robot>(file, c, why), why.c_str());
  const double contact[7] = {11, 11, 11, 11, 2, 2, 2}, collision[7] = {40, 40, 40, 40, 8, 8, 8};
  for (int j = 0; j < Robot::kDof; ++j) {
    DOUBLES_EQUAL(contact[j], c.detector.cruising.contact(j), 0.0);
    DOUBLES_EQUAL(collision[j], c.detector.cruising.collision(j), 0.0);
    DOUBLES_EQUAL(contact[j], c.detector.accelerating.contact(j), 0.0);
    DOUBLES_EQUAL(collision[j], c.detector.accelerating.collision(j), 0.0);
  }
}

TEST(NodeThresholdsFile, NodeDetectsWithTheFileThresholds) {
  Node::Config from_file = Node::default_config();
  std::string why;
  CHECK_TRUE_TEXT(momenta::tools::load_node_thresholds<Robot>(file, from_file, why), why.c_str());
  // 10 Nm: the default node sees a collision on link 1, the calibrated one sees nothing.
  const TxLog dflt = run_node(Node::default_config(), 10.0, 300);
  CHECK_FALSE(dflt.events.empty());
  CHECK_EQUAL(as_int(can::EventLevel::kCollision), as_int(dflt.events.back().level));
  const TxLog calibrated = run_node(from_file, 10.0, 300);
  CHECK_TRUE(calibrated.events.empty());
  // 20 Nm: over the file's contact threshold, under its collision threshold -> contact, link 1.
  const TxLog contact = run_node(from_file, 20.0, 300);
  CHECK_FALSE(contact.events.empty());
  for (const auto& e : contact.events) CHECK_EQUAL(as_int(can::EventLevel::kContact), as_int(e.level));
  CHECK_EQUAL(1, contact.events.back().isolated_body);
}

TEST(NodeThresholdsFile, BadFilesAreRefusedWithPathAndReasonAndLeaveTheConfig) {
  struct Case {
    const char* name;
    std::string text;
    const char* reason;
  };
  const Case cases[] = {
      {"robot.json", thresholds_json("ur5", kContact, kCollision), "for robot 'ur5'"},
      {"count.json", thresholds_json("panda", "[11, 11, 11]", kCollision), "3 values"},
      {"negative.json", thresholds_json("panda", "[11, 11, -1, 11, 2, 2, 2]", kCollision), "contact_Nm[2]"},
      {"order.json", thresholds_json("panda", kContact, "[40, 40, 40, 40, 8, 8, 1.5]"), "collision_Nm[6]"},
      {"dup.json", "{\"robot\": \"panda\", \"robot\": \"panda\"}", "line 1"},
      {"text.json", "thresholds", "not valid JSON"},
  };
  for (const Case& k : cases) {
    const std::string path = write_temp(k.name, k.text);
    Node::Config c = Node::default_config();
    const Node::Config before = c;
    std::string why;
    CHECK_FALSE(momenta::tools::load_node_thresholds<Robot>(path, c, why));
    CHECK_TRUE_TEXT(why.find(path) != std::string::npos, why.c_str());
    CHECK_TRUE_TEXT(why.find(k.reason) != std::string::npos, why.c_str());
    CHECK_TRUE(c.detector.cruising.contact == before.detector.cruising.contact);
    CHECK_TRUE(c.detector.cruising.collision == before.detector.cruising.collision);
    std::remove(path.c_str());
  }
  Node::Config c = Node::default_config();
  std::string why;
  CHECK_FALSE(momenta::tools::load_node_thresholds<Robot>("/nonexistent/thresholds.json", c, why));
  CHECK_TRUE_TEXT(why.find("cannot open") != std::string::npos, why.c_str());
}
