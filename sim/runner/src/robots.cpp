// momenta-sil — the robots this runner is built for: their RobotInfo (for the loader) from
// the generated models. Adding a robot: include its header here and in run.cpp. A runner
// built for a URDF robot (robot_variant.h) has MOMENTA_SIL_EXTRA_ROBOT (its id),
// MOMENTA_SIL_EXTRA_ROBOT_HEADER and MOMENTA_SIL_EXTRA_ROBOT_KEY (its description key), and
// knows only that robot (shipped scenarios run in the ordinary runner).
#include <momenta/sim/runner/scenario.h>

#ifdef MOMENTA_SIL_EXTRA_ROBOT
#include MOMENTA_SIL_EXTRA_ROBOT_HEADER
#else
#include <momenta/robots/panda.h>
#include <momenta/robots/planar2r.h>
#include <momenta/robots/ur5.h>
#endif

namespace momenta::sil_runner {
namespace {

template <class Robot>
RobotInfo info_of() {
  RobotInfo r;
  r.name = Robot::kName;
  r.dof = Robot::kDof;
  for (int j = 0; j < Robot::kDof; ++j) {
    const auto u = static_cast<std::size_t>(j);
    r.joint_names.emplace_back(Robot::kJointNames[u]);
    r.body_link_names.emplace_back(Robot::kBodyLinkNames[u]);
    r.position_lower.push_back(Robot::kPositionLower[u]);
    r.position_upper.push_back(Robot::kPositionUpper[u]);
    r.velocity_limit.push_back(Robot::kVelocityLimit[u]);
    r.effort_limit.push_back(Robot::kEffortLimit[u]);
    r.has_position_limits.push_back(Robot::kHasPositionLimits[u]);
  }
  for (const auto& l : Robot::kLinks) {
    RobotInfo::Link link;
    link.name = l.name;
    link.body = l.body;
    for (int a = 0; a < 3; ++a) {
      link.p[a] = l.offset.p[a];
      for (int b = 0; b < 3; ++b) link.R[a][b] = l.offset.R[a][b];
    }
    r.links.push_back(link);
  }
  return r;
}

}  // namespace

const std::vector<RobotInfo>& known_robots() {
#ifdef MOMENTA_SIL_EXTRA_ROBOT
  // only the URDF robot: its variant is compiled for it alone (a third of the compile time)
  static const std::vector<RobotInfo> robots = {info_of<robots::MOMENTA_SIL_EXTRA_ROBOT>()};
#else
  static const std::vector<RobotInfo> robots = {info_of<robots::panda>(), info_of<robots::ur5>(),
                                                info_of<robots::planar2r>()};
#endif
  return robots;
}

const std::string& extra_robot_key() {
#ifdef MOMENTA_SIL_EXTRA_ROBOT
  static const std::string key = MOMENTA_SIL_EXTRA_ROBOT_KEY;
#else
  static const std::string key;
#endif
  return key;
}

const RobotInfo* extra_robot() {
#ifdef MOMENTA_SIL_EXTRA_ROBOT
  return &known_robots().back();
#else
  return nullptr;
#endif
}

const RobotInfo* find_robot(const std::string& name) {
  for (const auto& r : known_robots()) {
    if (r.name == name) return &r;
  }
  return nullptr;
}

}  // namespace momenta::sil_runner
