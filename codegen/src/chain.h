// codegen front end: URDF (+ lock values) -> a validated kinematic chain with merged bodies.
//
// This is the only thing the dynamics generator sees of a URDF. Everything is expressed
// in SI units and in the frames defined below, with fixed joints already merged.
#pragma once

#include <Eigen/Dense>

#include <map>
#include <string>
#include <vector>

namespace momenta::codegen {

// A rigid transform: x_parent = R * x_child + p.
struct Transform {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
};

// Rigid-body inertia expressed in a body frame: mass, centre of mass, and rotational
// inertia about the centre of mass (axes of the body frame).
struct BodyInertia {
  double mass = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inertia_com = Eigen::Matrix3d::Zero();
};

enum class ChainJointType { kRevolute, kPrismatic };  // continuous = revolute w/o limits

// One movable joint on the root->tip path and the body it moves.
// Body i frame = frame of joint i's child link (URDF convention: joint frame).
//   T_body(i) = T_body(i-1) * origin * Motion(axis, q_i),  T_body(-1) = root frame.
struct ChainJoint {
  std::string name;
  std::string child_link;
  ChainJointType type = ChainJointType::kRevolute;
  Transform origin;              // body i-1 (or root) frame -> joint frame at q = 0;
                                 // already includes any fixed joints in between
  Eigen::Vector3d axis;          // unit axis in the joint frame
  bool has_position_limits = false;  // false for continuous joints
  double lower = 0.0, upper = 0.0;   // [rad] or [m]
  double velocity_limit = 0.0;       // 0 = not given
  double effort_limit = 0.0;         // 0 = not given
  BodyInertia body;              // child link + everything merged into it, in body i frame
};

// Where a URDF link ends up: link frame = T_body(body) * offset (body -1 = root).
struct PlacedLink {
  std::string name;
  int body = -1;
  Transform offset;
};

enum class ShapeKind { kBox, kCylinder, kSphere, kCapsule };

struct Shape {
  std::string link;
  int body = -1;
  ShapeKind kind = ShapeKind::kBox;
  Transform pose;                // shape frame in the body frame
  double dims[3] = {0, 0, 0};    // see core/include/momenta/model_types.h
};

struct Chain {
  std::string robot_name;        // <robot name="...">
  std::string root_link, tip_link;
  std::vector<ChainJoint> joints;    // root -> tip order; size = DoF
  int tip_body = -1;                 // body the tip link is attached to (-1 = root)
  Transform tip_offset;              // tip link frame in the tip body frame
  std::vector<PlacedLink> links;     // every link in the root's subtree, in URDF order
  std::vector<Shape> shapes;         // collision primitives (meshes ignored)
  std::vector<std::string> warnings; // e.g. "link 'x': mesh collision ignored"
};

struct ChainRequest {
  std::string urdf_path;
  std::string root_link;
  std::string tip_link;
  std::map<std::string, double> locked_joints;  // joint name -> value [rad or m]
};

// Why the input was rejected: file, element (e.g. "joint 'j2' <axis>"), line, reason.
struct InputError {
  std::string file;
  std::string element;
  int line = 0;
  std::string reason;
  std::string message() const;  // "file:line: element: reason"
};

// Parses and validates the URDF and extracts the chain. Returns false (and fills err)
// on any bad input; see codegen/README.md "Input checks" for the full list.
bool load_chain(const ChainRequest& request, Chain& chain, InputError& err);

// Tolerances for snapping URDF noise so constant folding keeps working:
// angles within kAngleSnap of a multiple of pi/2 become exact; lengths and axis
// components within kLengthSnap of zero become 0.
// Most movable joints on one chain: the generator's expression graph holds 64 variables
// and inverse dynamics needs q, qd, qdd per joint (3 n <= 64).
constexpr std::size_t kMaxDof = 21;

constexpr double kAngleSnap = 1e-4;   // [rad]
constexpr double kLengthSnap = 1e-12; // [m] / unitless for axis components

}  // namespace momenta::codegen
