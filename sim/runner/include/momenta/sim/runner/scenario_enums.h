// momenta-sil — every choice a scenario file makes, as an enum (tests/sil/SCENARIO_FORMAT.md).
//
// The loader (scenario_loader.cpp) turns each string of the file into one of these once; an
// unknown value is a load error naming the file, the key and the allowed values (exit 2).
// The runner and its extensions switch on the enums and never compare strings again. Each
// enum has one name table (EnumNames<E>::kNames): the file's spelling, used both to parse
// and to write the choice back (summary.json, messages), so the two cannot drift apart.
//
// Host tool header: the standard library is used freely.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace momenta::sil_runner {

template <class E>
struct Named {
  E value;
  const char* name;
};
template <class E>
struct EnumNames;  // specialised below: static constexpr Named<E> kNames[]

#define MOMENTA_SIL_ENUM_NAMES(E, ...)                    \
  template <>                                             \
  struct EnumNames<E> {                                   \
    static constexpr Named<E> kNames[] = {__VA_ARGS__};   \
  }

// The shipped robots, or the URDF robot a runner variant was built for (robot_variant.h).
enum class RobotId { kPanda, kUr5, kPlanar2r, kUrdf };
MOMENTA_SIL_ENUM_NAMES(RobotId, {RobotId::kPanda, "panda"}, {RobotId::kUr5, "ur5"}, {RobotId::kPlanar2r, "planar2r"});
// trajectory.type
enum class TrajectoryType { kHold, kJointSinusoid, kJointQuintic, kJointWaypoints, kCartesianLine };
MOMENTA_SIL_ENUM_NAMES(TrajectoryType, {TrajectoryType::kHold, "hold"},
                       {TrajectoryType::kJointSinusoid, "joint_sinusoid"},
                       {TrajectoryType::kJointQuintic, "joint_quintic"},
                       {TrajectoryType::kJointWaypoints, "joint_waypoints"},
                       {TrajectoryType::kCartesianLine, "cartesian_line"});
// controller.type (position_loop: a closed architecture, closed_arch.h)
enum class ControllerType { kPdGravity, kComputedTorque, kDecentralised, kCartesianImpedance, kElasticPd, kPositionLoop };
MOMENTA_SIL_ENUM_NAMES(ControllerType, {ControllerType::kPdGravity, "pd_gravity"},
                       {ControllerType::kComputedTorque, "computed_torque"},
                       {ControllerType::kDecentralised, "decentralised"},
                       {ControllerType::kCartesianImpedance, "cartesian_impedance"},
                       {ControllerType::kElasticPd, "elastic_pd"}, {ControllerType::kPositionLoop, "position_loop"});
// controller.elastic_gravity (elastic.h)
enum class ElasticGravityLaw { kModel, kQuasiStatic, kExact };
MOMENTA_SIL_ENUM_NAMES(ElasticGravityLaw, {ElasticGravityLaw::kModel, "model"}, {ElasticGravityLaw::kQuasiStatic, "quasi_static"},
                       {ElasticGravityLaw::kExact, "exact"});
// contacts[].profile.shape
enum class ProfileShape { kStep, kRamp, kPulse, kTable };
MOMENTA_SIL_ENUM_NAMES(ProfileShape, {ProfileShape::kStep, "step"}, {ProfileShape::kRamp, "ramp"},
                       {ProfileShape::kPulse, "pulse"}, {ProfileShape::kTable, "table"});
// contacts[].type
enum class ContactType { kForce, kObstacle, kDummyHead, kBalloon, kHuman };
MOMENTA_SIL_ENUM_NAMES(ContactType, {ContactType::kForce, "force"}, {ContactType::kObstacle, "obstacle"},
                       {ContactType::kDummyHead, "dummy_head"}, {ContactType::kBalloon, "balloon"},
                       {ContactType::kHuman, "human"});
// contacts[].shape (obstacle)
enum class ObstacleShape { kSphere, kBox, kPlane };
MOMENTA_SIL_ENUM_NAMES(ObstacleShape, {ObstacleShape::kSphere, "sphere"}, {ObstacleShape::kBox, "box"},
                       {ObstacleShape::kPlane, "plane"});
// contacts[].direction_mode (force)
enum class DirectionMode { kFixed, kLoading };
MOMENTA_SIL_ENUM_NAMES(DirectionMode, {DirectionMode::kFixed, "fixed"}, {DirectionMode::kLoading, "loading"});
// estimator.type: the velocity source of the residual
enum class VelocitySource { kObserver, kNumericalDifferentiation };
MOMENTA_SIL_ENUM_NAMES(VelocitySource, {VelocitySource::kObserver, "observer"},
                       {VelocitySource::kNumericalDifferentiation, "numerical_differentiation"});
// detector.residual: the residual the detector decides on
enum class ResidualKind { kMomentum, kElasticJoint };
MOMENTA_SIL_ENUM_NAMES(ResidualKind, {ResidualKind::kMomentum, "momentum"}, {ResidualKind::kElasticJoint, "elastic_joint"});
// sensors.through_can (can_path.h CanPathMode; false in the file is kOff)
enum class CanBus { kOff, kClassic, kFd };
MOMENTA_SIL_ENUM_NAMES(CanBus, {CanBus::kOff, "off"}, {CanBus::kClassic, "classic"}, {CanBus::kFd, "fd"});
// intent.method
enum class IntentMethod { kNone, kWristFt };
MOMENTA_SIL_ENUM_NAMES(IntentMethod, {IntentMethod::kNone, "none"}, {IntentMethod::kWristFt, "wrist_ft"});
// reaction.time_scaling_action (reaction/time_scaling.h TimeScalingMode)
enum class TimeScalingAction { kSlow, kStop, kReverse };
MOMENTA_SIL_ENUM_NAMES(TimeScalingAction, {TimeScalingAction::kSlow, "slow"}, {TimeScalingAction::kStop, "stop"},
                       {TimeScalingAction::kReverse, "reverse"});
// output.plot_format
enum class PlotFormat { kSvg, kPng };
MOMENTA_SIL_ENUM_NAMES(PlotFormat, {PlotFormat::kSvg, "svg"}, {PlotFormat::kPng, "png"});
// energy_residual.form (energy_phases.h)
enum class EnergyResidualForm { kTotal, kKinetic };
MOMENTA_SIL_ENUM_NAMES(EnergyResidualForm, {EnergyResidualForm::kTotal, "total"},
                       {EnergyResidualForm::kKinetic, "kinetic"});
// closed_architecture.nominal_current and .detect_on (closed_arch.h)
enum class NominalCurrent { kZero, kGravityModel };
MOMENTA_SIL_ENUM_NAMES(NominalCurrent, {NominalCurrent::kZero, "zero"}, {NominalCurrent::kGravityModel, "gravity_model"});
enum class DetectOn { kCollision, kAny };
MOMENTA_SIL_ENUM_NAMES(DetectOn, {DetectOn::kCollision, "collision"}, {DetectOn::kAny, "any"});

#undef MOMENTA_SIL_ENUM_NAMES

// The file's spelling of `v`.
template <class E>
const char* name_of(E v) {
  for (const Named<E>& n : EnumNames<E>::kNames) {
    if (n.value == v) return n.name;
  }
  return "?";  // unreachable: every enumerator has a row
}
// The enumerator spelled `s`; false when there is none.
template <class E>
bool parse_name(const std::string& s, E& out) {
  for (const Named<E>& n : EnumNames<E>::kNames) {
    if (s == n.name) {
      out = n.value;
      return true;
    }
  }
  return false;
}
// Every spelling, in the table's order (the loader's "is not one of: ..." list).
template <class E>
std::vector<std::string> names_of() {
  std::vector<std::string> v;
  for (const Named<E>& n : EnumNames<E>::kNames) v.emplace_back(n.name);
  return v;
}

}  // namespace momenta::sil_runner
