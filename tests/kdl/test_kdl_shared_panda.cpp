// The example-robot-data Panda (tests/codegen/fixtures/third_party/panda.urdf, with hand and
// fingers) generated at build time by momenta_add_robot(), fingers locked at 0.02 m: the
// "bring your own robot" path, against KDL built from the same file by our own converter.
// Also proves that the agreement check itself fails, with a useful message, when model and
// reference differ.
#include <momenta/robots/shared_panda.h>

#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "kdl_agreement.h"

#include <CppUTest/TestTestingFixture.h>

namespace {
using Panda = momenta::robots::shared_panda;
const Eigen::Vector3d kGravity(0.0, 0.0, -9.81);
const std::map<std::string, double> kFingers{{"panda_finger_joint1", 0.02}, {"panda_finger_joint2", 0.02}};

void fingers_locked_elsewhere() {
  momenta_test::check_against_kdl<Panda>(MOMENTA_SHARED_PANDA_URDF, "panda_link0", "panda_hand",
                                         {{"panda_finger_joint1", 0.025}, {"panda_finger_joint2", 0.02}}, kGravity,
                                         20, 1);
}
void other_gravity() {
  momenta_test::check_against_kdl<Panda>(MOMENTA_SHARED_PANDA_URDF, "panda_link0", "panda_hand", kFingers,
                                         Eigen::Vector3d(0.0, 0.0, -9.80665), 20, 1);
}
void other_chain() {  // ends at panda_link6 with joint 7 locked
  std::map<std::string, double> locks = kFingers;
  locks["panda_joint7"] = 0.0;
  momenta_test::check_against_kdl<Panda>(MOMENTA_SHARED_PANDA_URDF, "panda_link0", "panda_link6", locks, kGravity, 20,
                                         1);
}
void other_tip_same_joints() {  // the hand frame is panda_link8 turned by -pi/4 about z
  momenta_test::check_against_kdl<Panda>(MOMENTA_SHARED_PANDA_URDF, "panda_link0", "panda_link8", kFingers, kGravity,
                                         20, 1);
}
void heavier_hand() {  // the same URDF text with a 0.93 kg hand instead of 0.73 kg
  std::ifstream in(MOMENTA_SHARED_PANDA_URDF);
  std::stringstream text;
  text << in.rdbuf();
  std::string urdf = text.str();
  const std::string hand_mass = "<mass value=\"0.73\"/>";
  CHECK_TRUE(urdf.find(hand_mass) != std::string::npos);
  urdf.replace(urdf.find(hand_mass), hand_mass.size(), "<mass value=\"0.93\"/>");
  momenta_test::check_against_kdl<Panda>(urdf, "panda_link0", "panda_hand", kFingers, kGravity, 20, 1);
}
}  // namespace

TEST_GROUP(KdlAgreementSharedPanda){};

TEST(KdlAgreementSharedPanda, HandWithLockedFingersMatchesKdl) {
  momenta_test::check_against_kdl<Panda>(MOMENTA_SHARED_PANDA_URDF, "panda_link0", "panda_hand", kFingers, kGravity,
                                         500, 7);
}

TEST(KdlAgreementSharedPanda, HandAndFingersAreMergedIntoTheLastBody) {
  // link7 + hand + 2 fingers (link8 and hand_tcp are massless): 0.735522 + 0.73 + 2 * 0.015
  DOUBLES_EQUAL(0.735522 + 0.73 + 0.03, Panda::kBodyMass[6], 1e-12);
}

TEST_GROUP(KdlAgreementCheckFails) {
  TestTestingFixture fixture;
  void run(void (*fn)()) {
    fixture.setTestFunction(fn);
    fixture.runAllTests();
    CHECK_TRUE(fixture.hasTestFailed());
  }
};

TEST(KdlAgreementCheckFails, OnAFingerLockedFiveMillimetresAway) {
  run(fingers_locked_elsewhere);
  fixture.assertPrintContains("differs by more than 1e-9 * max(1, |KDL|)");
  fixture.assertPrintContains("M(");
  fixture.assertPrintContains("q   = [");
}

TEST(KdlAgreementCheckFails, OnADifferentGravity) {
  run(other_gravity);
  fixture.assertPrintContains("gravity");
}

TEST(KdlAgreementCheckFails, OnADifferentChain) {
  run(other_chain);
  fixture.assertPrintContains("DoF 7 generated vs 6 in KDL");
}

TEST(KdlAgreementCheckFails, OnADifferentTipFrame) {
  run(other_tip_same_joints);
  fixture.assertPrintContains("tip R(");
}

TEST(KdlAgreementCheckFails, OnADifferentMergedMass) {
  run(heavier_hand);
  fixture.assertPrintContains("<inline URDF>");
  fixture.assertPrintContains("total moving mass");
}
