// Robot config file (codegen/CONFIG_FORMAT.md): defaults from the chain, a good file with
// comments read over them, and each kind of bad file rejected with its key path.
#include <string>

#include "chain.h"
#include "robot_config.h"

// last: it includes CppUTest/TestHarness.h, which must follow Eigen and the std headers
#include "frontend_test_support.h"

using frontend_test::line_of;
using momenta::codegen::Chain;
using momenta::codegen::ChainRequest;
using momenta::codegen::InputError;
using momenta::codegen::JointDrive;
using momenta::codegen::RobotConfig;

namespace {

// Chain base -> l5 of axes_and_types.urdf: tilted, slide, spin, default_axis, almost_y
// with URDF efforts 50, 100, 5, 0, 0.
Chain fixture_chain() {
  ChainRequest request;
  request.urdf_path = frontend_test::fixture("axes_and_types.urdf");
  request.root_link = "base";
  request.tip_link = "l5";
  Chain chain;
  InputError err;
  const bool ok = momenta::codegen::load_chain(request, chain, err);
  CHECK_TEXT(ok, err.message().c_str());
  return chain;
}

struct Outcome {
  bool loaded;
  std::string path;
  InputError err;
  RobotConfig config;
};

Outcome load_config_text(const std::string& name, const std::string& json) {
  Outcome outcome{false, frontend_test::write_scratch(name + ".json", json), {}, {}};
  outcome.config.gravity = {{1.0, 2.0, 3.0}};  // sentinel: a failed load must not touch it
  outcome.loaded = momenta::codegen::load_robot_config(outcome.path, fixture_chain(),
                                                       outcome.config, outcome.err);
  return outcome;
}

}  // namespace

#define CHECK_CONFIG_REJECTED(outcome, expected_line, expected_key, expected_reason)     \
  do {                                                                                   \
    const Outcome& rejected_ = (outcome);                                                \
    CHECK_FALSE_TEXT(rejected_.loaded, "bad config was accepted");                       \
    STRCMP_EQUAL(rejected_.path.c_str(), rejected_.err.file.c_str());                    \
    LONGS_EQUAL((expected_line), rejected_.err.line);                                    \
    STRCMP_EQUAL(std::string(expected_key).c_str(), rejected_.err.element.c_str());      \
    STRCMP_CONTAINS(std::string(expected_reason).c_str(), rejected_.err.reason.c_str()); \
    DOUBLES_EQUAL(1.0, rejected_.config.gravity[0], 0.0); /* failed load: untouched */   \
  } while (false)

TEST_GROUP(RobotConfig){};

TEST(RobotConfig, DefaultsTakeTorqueLimitsFromUrdfEffort) {
  RobotConfig config;
  momenta::codegen::default_robot_config(fixture_chain(), config);
  LONGS_EQUAL(5, config.joints.size());
  DOUBLES_EQUAL(-9.81, config.gravity[2], 0.0);
  DOUBLES_EQUAL(0.0, config.gravity[0], 0.0);
  DOUBLES_EQUAL(50.0, config.joints[0].torque_limit_Nm, 0.0);
  DOUBLES_EQUAL(100.0, config.joints[1].torque_limit_Nm, 0.0);
  DOUBLES_EQUAL(5.0, config.joints[2].torque_limit_Nm, 0.0);
  DOUBLES_EQUAL(0.0, config.joints[3].torque_limit_Nm, 0.0);  // no effort in the URDF
  DOUBLES_EQUAL(1.0, config.joints[0].gear_ratio, 0.0);
  DOUBLES_EQUAL(config.joints[0].coulomb_Nm, config.joints[0].stribeck_Nm, 0.0);
}

TEST(RobotConfig, GoodFileWithCommentsOverridesDefaultsPerJoint) {
  RobotConfig config;
  InputError err;
  const bool ok = momenta::codegen::load_robot_config(frontend_test::fixture("good_config.json"),
                                                      fixture_chain(), config, err);
  CHECK_TEXT(ok, err.message().c_str());
  LONGS_EQUAL(5, config.joints.size());
  DOUBLES_EQUAL(0.0, config.gravity[0], 0.0);
  DOUBLES_EQUAL(-9.81, config.gravity[1], 0.0);
  DOUBLES_EQUAL(0.0, config.gravity[2], 0.0);

  const JointDrive& tilted = config.joints[0];
  DOUBLES_EQUAL(0.0628, tilted.viscous_Nms, 0.0);  // joint entry beats "defaults"
  DOUBLES_EQUAL(0.5, tilted.coulomb_Nm, 0.0);      // from "defaults"
  DOUBLES_EQUAL(0.75, tilted.stribeck_Nm, 0.0);
  DOUBLES_EQUAL(0.2, tilted.stribeck_velocity, 0.0);
  DOUBLES_EQUAL(0.002, tilted.smoothing_velocity, 0.0);
  DOUBLES_EQUAL(0.3, tilted.motor_inertia, 0.0);
  DOUBLES_EQUAL(7000.0, tilted.stiffness, 0.0);
  DOUBLES_EQUAL(12.5, tilted.damping, 0.0);
  DOUBLES_EQUAL(100.0, tilted.gear_ratio, 0.0);  // integer JSON number is fine
  DOUBLES_EQUAL(40.0, tilted.torque_limit_Nm, 0.0);

  const JointDrive& slide = config.joints[1];
  DOUBLES_EQUAL(2.0, slide.coulomb_Nm, 0.0);
  DOUBLES_EQUAL(2.0, slide.stribeck_Nm, 0.0);  // follows its own coulomb
  DOUBLES_EQUAL(1.0, slide.gear_ratio, 0.0);
  DOUBLES_EQUAL(0.1, slide.viscous_Nms, 0.0);
  DOUBLES_EQUAL(100.0, slide.torque_limit_Nm, 0.0);  // URDF effort

  const JointDrive& spin = config.joints[2];  // only "defaults" apply
  DOUBLES_EQUAL(0.5, spin.coulomb_Nm, 0.0);
  DOUBLES_EQUAL(0.5, spin.stribeck_Nm, 0.0);
  DOUBLES_EQUAL(100.0, spin.gear_ratio, 0.0);
  DOUBLES_EQUAL(0.1, spin.stribeck_velocity, 0.0);  // built-in default
  DOUBLES_EQUAL(1e-3, spin.smoothing_velocity, 0.0);
  DOUBLES_EQUAL(5.0, spin.torque_limit_Nm, 0.0);
}

TEST(RobotConfig, EmptyObjectGivesTheDefaults) {
  const Outcome outcome = load_config_text("empty_object", "{ /* nothing */ }\n");
  CHECK_TEXT(outcome.loaded, outcome.err.message().c_str());
  DOUBLES_EQUAL(-9.81, outcome.config.gravity[2], 0.0);
  DOUBLES_EQUAL(50.0, outcome.config.joints[0].torque_limit_Nm, 0.0);
}

TEST(RobotConfig, MissingFile) {
  RobotConfig config;
  InputError err;
  const std::string path = std::string(MOMENTA_FRONTEND_SCRATCH) + "/no_such_config.json";
  CHECK_FALSE(momenta::codegen::load_robot_config(path, fixture_chain(), config, err));
  STRCMP_EQUAL(path.c_str(), err.file.c_str());
  STRCMP_EQUAL("config file", err.element.c_str());
  STRCMP_CONTAINS("cannot open file", err.reason.c_str());
}

TEST(RobotConfig, MalformedJsonReportsTheLine) {
  const std::string json = "{\n  \"joints\": {\n    \"tilted\": { \"viscous\": 0.1, }\n  }\n}\n";
  const Outcome outcome = load_config_text("malformed", json);
  CHECK_CONFIG_REJECTED(outcome, line_of(json, "\"tilted\""), "JSON", "malformed JSON");
  STRCMP_CONTAINS(
      ("malformed.json:" + std::to_string(line_of(json, "\"tilted\"")) + ": JSON: ").c_str(),
      outcome.err.message().c_str());
}

TEST(RobotConfig, UnknownTopLevelKey) {
  CHECK_CONFIG_REJECTED(load_config_text("unknown_top", "{ \"gravitation\": [0, 0, -9.81] }"), 0,
                        "gravitation", "unknown key");
}

TEST(RobotConfig, UnknownJointKey) {
  CHECK_CONFIG_REJECTED(
      load_config_text("unknown_joint_key",
                       "{ \"joints\": { \"tilted\": { \"viscous_friction\": 1 } } }"),
      0, "joints.tilted.viscous_friction", "unknown key");
}

TEST(RobotConfig, UnknownKeyInDefaults) {
  CHECK_CONFIG_REJECTED(
      load_config_text("unknown_default_key", "{ \"defaults\": { \"ratio\": 2 } }"), 0,
      "defaults.ratio", "unknown key");
}

TEST(RobotConfig, WrongTypeForANumber) {
  CHECK_CONFIG_REJECTED(
      load_config_text("wrong_type", "{ \"joints\": { \"tilted\": { \"viscous\": \"0.1\" } } }"), 0,
      "joints.tilted.viscous", "expected a number, got a string");
}

TEST(RobotConfig, BooleanIsNotANumber) {
  CHECK_CONFIG_REJECTED(load_config_text("bool_type", "{ \"defaults\": { \"stiffness\": true } }"),
                        0, "defaults.stiffness", "expected a number, got a boolean");
}

TEST(RobotConfig, GravityWithTwoComponents) {
  CHECK_CONFIG_REJECTED(load_config_text("short_gravity", "{ \"gravity\": [0, -9.81] }"), 0,
                        "gravity", "expected an array of 3 numbers");
}

TEST(RobotConfig, JointsMustBeAnObject) {
  CHECK_CONFIG_REJECTED(load_config_text("joints_array", "{ \"joints\": [1, 2] }"), 0, "joints",
                        "expected an object, got an array");
}

TEST(RobotConfig, NegativeFriction) {
  CHECK_CONFIG_REJECTED(
      load_config_text("negative", "{ \"joints\": { \"slide\": { \"coulomb\": -0.2 } } }"), 0,
      "joints.slide.coulomb", "must be >= 0 (got -0.2)");
}

TEST(RobotConfig, ZeroGearRatio) {
  CHECK_CONFIG_REJECTED(load_config_text("zero_gear", "{ \"defaults\": { \"gear_ratio\": 0 } }"), 0,
                        "defaults.gear_ratio", "must be > 0 (got 0)");
}

TEST(RobotConfig, StribeckBelowCoulomb) {
  CHECK_CONFIG_REJECTED(load_config_text("stribeck_low",
                                         "{ \"defaults\": { \"stribeck\": 0.3 },\n"
                                         "  \"joints\": { \"spin\": { \"coulomb\": 0.5 } } }"),
                        0, "defaults.stribeck",
                        "stribeck 0.3 must be >= coulomb 0.5 for joint 'spin'");
}

TEST(RobotConfig, JointNotOnTheChain) {
  CHECK_CONFIG_REJECTED(
      load_config_text("unknown_joint", "{ \"joints\": { \"panda_joint1\": { \"viscous\": 1 } } }"),
      0, "joints.panda_joint1", "no joint 'panda_joint1' on the chain base -> l5");
}

TEST(RobotConfig, DuplicateKey) {
  CHECK_CONFIG_REJECTED(
      load_config_text("duplicate",
                       "{ \"joints\": { \"tilted\": { \"viscous\": 1, \"viscous\": 2 } } }"),
      1, "joints.tilted.viscous", "duplicate key");
  // the line of the second key, not the first
  const std::string text = "{\n  \"gravity\": [0, 0, -9.81],\n  \"gravity\": [0, 0, 0]\n}";
  CHECK_CONFIG_REJECTED(load_config_text("duplicate_line", text), 3, "gravity", "duplicate key");
}

// issue 13: 1e999 made nlohmann throw out_of_range (not parse_error) and the generator abort
TEST(RobotConfig, NumberOverflowIsAnInputErrorWithItsLine) {
  const std::string text = "{\n  \"joints\": {\n    \"tilted\": { \"viscous\": 1e999 }\n  }\n}";
  CHECK_CONFIG_REJECTED(load_config_text("overflow", text), 3, "JSON", "number out of range");
  CHECK_CONFIG_REJECTED(load_config_text("overflow_unknown", "{\"x\": -1e400}"), 1, "JSON", "number out of range");
}

// text after a NUL byte was ignored
TEST(RobotConfig, NulByteIsAnError) {
  const std::string text("{ \"gravity\": [0, 0, -9.81] }\n\0{ \"joints\": 1 }", 45);
  CHECK_CONFIG_REJECTED(load_config_text("nul", text), 2, "JSON", "NUL byte");
}

TEST(RobotConfig, JointNameOutsideTheGrammar) {
  CHECK_CONFIG_REJECTED(load_config_text("bad_joint_name", "{ \"joints\": { \"a\\nb\": { \"viscous\": 1 } } }"), 0,
                        "joints.'a\\012b'", "joint name contains '\\x0a'");
}
