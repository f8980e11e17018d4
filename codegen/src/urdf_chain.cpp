// codegen front end, part 1: URDF file (+ lock values) -> validated Chain (chain.h).
//
// Stages, each a small function below:
//   1. read_robot:      XML (tinyxml2) -> LinkSpec/JointSpec with source lines; every
//                       number, vector, joint type, inertia and shape is checked here.
//   2. connect_tree:    resolve parent/child names; reject duplicates, links with two
//                       parents and kinematic loops.
//   3. find_path:       root -> tip through parent joints; check_locks: --lock values.
//   4. place_links:     every link of the root's subtree gets (body, offset); fixed and
//                       locked joints fold into offsets, a free movable joint off the
//                       chain is rejected.
//   5. chain joints, merged body inertias, collision shapes.
// Any rejection throws Rejection internally; load_chain turns it into an InputError, so
// the caller's Chain is untouched on failure.
//
// Why tinyxml2 rather than urdfdom: urdfdom reports a bad file by logging and returning
// no model, without line numbers, so it cannot give "file:line: element: reason"; the
// physical checks (mass, inertia, axes, tree shape, locks) are ours either way.
// tinyxml2 is one small Debian library and keeps the line of every element.
//
// Snapping, so constant folding in the generator sees exact zeros and ones (tolerances
// are chain.h kAngleSnap = 1e-4 rad and kLengthSnap = 1e-12):
//   - each rpy angle (joint, inertial and collision origins) within kAngleSnap of k*pi/2
//     becomes exactly k*pi/2, and its sin/cos are taken as exact 0/+-1, so e.g.
//     rpy="3.1416 1e-16 -1.5708" gives a rotation matrix of exact 0/+-1 entries;
//   - xyz components with |v| < kLengthSnap become 0;
//   - axis components with |v| < kLengthSnap become 0, the axis is normalised, and an
//     axis with a component within kUnitAxisSnap = 1e-12 of +-1 becomes that exact unit
//     axis;
//   - composed transforms (folded fixed/locked joints, link offsets, shape poses): a
//     rotation whose entries are all within kUnitAxisSnap of a signed permutation matrix
//     becomes that matrix (two folded 45 degree joints give an exact 90), translation
//     components with |v| < kLengthSnap become 0. -0.0 is stored as 0.0 throughout.
//
// Massless links: no <inertial>, or an <inertial> with mass 0 AND an all-zero tensor
// (real URDFs, e.g. franka's panda_link8, write massless frames that way; a warning is
// added). Mass < 0, or mass 0 with a non-zero tensor, is rejected.
#include "chain.h"
#include "text_safety.h"

#include <tinyxml2.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <set>
#include <utility>

namespace momenta::codegen {

std::string InputError::message() const {
  std::string text = file;
  if (line > 0) text += ":" + std::to_string(line);
  text += ": ";
  if (!element.empty()) text += element + ": ";
  return text + reason;
}

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kUnitAxisSnap = 1e-12;
// Inertia checks are relative to the trace: tolerate rounding in published tensors
// (a thin disc sits exactly on the triangle inequality) but nothing physical.
constexpr double kInertiaRelativeTolerance = 1e-9;

// Internal: why the input was rejected; load_chain adds the file name.
struct Rejection {
  std::string element;
  int line;
  std::string reason;
};

[[noreturn]] void reject(std::string element, int line, std::string reason) {
  throw Rejection{std::move(element), line, std::move(reason)};
}

// Names in messages are escaped: a rejected name may hold a newline or terminal escapes.
std::string quoted(const std::string& name) { return display_name(name); }

// Every name the URDF or the command line gives must follow the grammar of text_safety.h
// (codegen/README.md "Names"): it ends up in C++ string literals and comments.
void check_name(const std::string& name, const std::string& element, int line, const std::string& what) {
  std::string why;
  if (!valid_name(name, why)) reject(element, line, what + " " + quoted(name) + " " + why);
}

std::string format_number(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.10g", value);
  return text;
}

// ---------------------------------------------------------------- numbers and snapping

double without_negative_zero(double value) { return value == 0.0 ? 0.0 : value; }

double snap_length(double value) {
  return std::abs(value) < kLengthSnap ? 0.0 : without_negative_zero(value);
}

// Whole token must be one finite number: tinyxml2's QueryDoubleAttribute would accept
// "0.1m" as 0.1 and "nan" as NaN.
bool parse_finite(const std::string& token, double& value) {
  if (token.empty()) return false;
  errno = 0;
  char* end = nullptr;
  value = std::strtod(token.c_str(), &end);
  return end == token.c_str() + token.size() && errno != ERANGE && std::isfinite(value);
}

std::vector<std::string> split_whitespace(const char* text) {
  std::vector<std::string> tokens;
  std::string current;
  for (const char* c = text; *c != '\0'; ++c) {
    if (*c == ' ' || *c == '\t' || *c == '\n' || *c == '\r') {
      if (!current.empty()) tokens.push_back(current);
      current.clear();
    } else {
      current += *c;
    }
  }
  if (!current.empty()) tokens.push_back(current);
  return tokens;
}

// Largest magnitude of any URDF number (m, kg, kg m^2, rad, N, Nm, m/s): far beyond any
// robot, small enough that products of a few of them stay finite (codegen/README.md).
constexpr double kMaxMagnitude = 1e9;

// Reads `count` whitespace-separated finite numbers from attribute `name` of `e`.
std::vector<double> read_numbers(const tinyxml2::XMLElement* e, const char* name, std::size_t count,
                                 const std::string& where) {
  const char* text = e->Attribute(name);
  if (text == nullptr)
    reject(where, e->GetLineNum(), "missing attribute '" + std::string(name) + "'");
  const std::vector<std::string> tokens = split_whitespace(text);
  const std::string attribute = std::string(name) + "=\"" + text + "\"";
  if (tokens.size() != count) {
    reject(where, e->GetLineNum(),
           attribute + ": expected " + std::to_string(count) + " number" + (count == 1 ? "" : "s") +
               ", got " + std::to_string(tokens.size()));
  }
  std::vector<double> values(count);
  for (std::size_t i = 0; i < count; ++i) {
    if (!parse_finite(tokens[i], values[i])) {
      reject(where, e->GetLineNum(), attribute + ": '" + tokens[i] + "' is not a finite number");
    }
    // Products in the dynamics (m l^2, inertia transfers, gravity terms) must stay finite:
    // 1e308 kg or a 1e200 m offset overflowed inside the generator ("internal error").
    if (std::abs(values[i]) > kMaxMagnitude) {
      reject(where, e->GetLineNum(),
             attribute + ": '" + tokens[i] + "' is out of range (|value| <= " + format_number(kMaxMagnitude) + ")");
    }
  }
  return values;
}

double read_number(const tinyxml2::XMLElement* e, const char* name, const std::string& where) {
  return read_numbers(e, name, 1, where)[0];
}

double read_number_or(const tinyxml2::XMLElement* e, const char* name, double fallback,
                      const std::string& where) {
  return e->Attribute(name) == nullptr ? fallback : read_number(e, name, where);
}

Eigen::Vector3d read_vector3_or(const tinyxml2::XMLElement* e, const char* name,
                                const Eigen::Vector3d& fallback, const std::string& where) {
  if (e->Attribute(name) == nullptr) return fallback;
  const std::vector<double> v = read_numbers(e, name, 3, where);
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

struct SinCos {
  double sin, cos;
};

// Exact sine and cosine for angles within kAngleSnap of a quarter turn.
SinCos snapped_sin_cos(double angle) {
  const double quarters = std::round(angle / (kPi / 2));
  if (std::abs(angle - quarters * (kPi / 2)) <= kAngleSnap) {
    static const SinCos kQuarterTurns[4] = {{0, 1}, {1, 0}, {0, -1}, {-1, 0}};
    const double k = std::fmod(std::fmod(quarters, 4.0) + 4.0, 4.0);  // 0..3, exact
    return kQuarterTurns[static_cast<int>(k)];
  }
  return {std::sin(angle), std::cos(angle)};
}

// URDF rpy: fixed-axis roll (x), pitch (y), yaw (z): R = Rz(yaw) * Ry(pitch) * Rx(roll).
Eigen::Matrix3d rpy_rotation(const Eigen::Vector3d& rpy) {
  const SinCos r = snapped_sin_cos(rpy.x()), p = snapped_sin_cos(rpy.y()),
               y = snapped_sin_cos(rpy.z());
  Eigen::Matrix3d rx, ry, rz;
  rx << 1, 0, 0, 0, r.cos, -r.sin, 0, r.sin, r.cos;
  ry << p.cos, 0, p.sin, 0, 1, 0, -p.sin, 0, p.cos;
  rz << y.cos, -y.sin, 0, y.sin, y.cos, 0, 0, 0, 1;
  return (rz * ry * rx).unaryExpr(&without_negative_zero);
}

// A rotation that is a signed permutation up to rounding becomes exactly that.
Eigen::Matrix3d snap_rotation(const Eigen::Matrix3d& R) {
  Eigen::Matrix3d snapped = Eigen::Matrix3d::Zero();
  std::set<int> columns;
  for (int row = 0; row < 3; ++row) {
    int column = 0;
    R.row(row).cwiseAbs().maxCoeff(&column);
    if (std::abs(std::abs(R(row, column)) - 1.0) > kUnitAxisSnap) return R;
    for (int c = 0; c < 3; ++c) {
      if (c != column && std::abs(R(row, c)) > kUnitAxisSnap) return R;
    }
    snapped(row, column) = R(row, column) > 0 ? 1.0 : -1.0;
    columns.insert(column);
  }
  return columns.size() == 3 ? snapped : R;
}

Transform tidy(const Transform& t) {
  Transform out;
  out.R = snap_rotation(t.R).unaryExpr(&without_negative_zero);
  out.p = t.p.unaryExpr(&snap_length);
  return out;
}

Transform compose(const Transform& a, const Transform& b) {
  Transform out;
  out.R = a.R * b.R;
  out.p = a.R * b.p + a.p;
  return out;
}

// <origin xyz rpy> child of `parent`; absent element or attributes mean zero.
Transform read_origin(const tinyxml2::XMLElement* parent, const std::string& where) {
  Transform t;
  const tinyxml2::XMLElement* origin = parent->FirstChildElement("origin");
  if (origin == nullptr) return t;
  const std::string here = where + " <origin>";
  t.p = read_vector3_or(origin, "xyz", Eigen::Vector3d::Zero(), here).unaryExpr(&snap_length);
  t.R = rpy_rotation(read_vector3_or(origin, "rpy", Eigen::Vector3d::Zero(), here));
  return t;
}

// ---------------------------------------------------------------- URDF model

struct CollisionSpec {
  bool is_mesh = false;
  ShapeKind kind = ShapeKind::kBox;
  Transform origin;
  double dims[3] = {0, 0, 0};
};

struct LinkSpec {
  std::string name;
  int line = 0;
  double mass = 0.0;                                      // 0: massless
  Eigen::Vector3d com = Eigen::Vector3d::Zero();          // link frame
  Eigen::Matrix3d inertia_com = Eigen::Matrix3d::Zero();  // about com, link frame axes
  bool zero_mass_inertial = false;                        // <inertial> with mass 0 and zero tensor
  std::vector<CollisionSpec> collisions;
  int parent_joint = -1;
  std::vector<int> child_joints;  // URDF order
};

enum class JointKind { kRevolute, kContinuous, kPrismatic, kFixed };

struct JointSpec {
  std::string name;
  int line = 0;
  JointKind kind = JointKind::kFixed;
  std::string parent_name, child_name;
  int parent_line = 0, child_line = 0;
  int parent_link = -1, child_link = -1;
  Transform origin;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
  bool has_position_limits = false;
  double lower = 0.0, upper = 0.0, velocity = 0.0, effort = 0.0;
  std::string mimic_of;  // empty: not a mimic joint
  int mimic_line = 0;
  bool is_movable() const { return kind != JointKind::kFixed; }
};

struct RobotSpec {
  std::string name;
  std::vector<LinkSpec> links;
  std::vector<JointSpec> joints;
  std::map<std::string, int> link_by_name, joint_by_name;
};

// ---------------------------------------------------------------- links

std::string link_element(const std::string& link, const std::string& sub = "") {
  return "link " + quoted(link) + (sub.empty() ? "" : " " + sub);
}

// Inertia must be a physical rigid body: positive definite, and each principal moment at
// most the sum of the other two (I = tr(C) 1 - C with C the PSD second-moment matrix).
void check_inertia(const Eigen::Matrix3d& inertia, const std::string& where, int line) {
  const double trace = inertia.trace();
  if (!(trace > 0.0)) {
    reject(where, line,
           "inertia tensor is not positive definite (trace " + format_number(trace) + " <= 0)");
  }
  // Scaled to unit trace so the tolerance is relative and tiny tensors cannot underflow.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(inertia / trace,
                                                              Eigen::EigenvaluesOnly);
  const Eigen::Vector3d moments = solver.eigenvalues();  // ascending
  const std::string listed = "principal moments " + format_number(moments[0] * trace) + ", " +
                             format_number(moments[1] * trace) + ", " +
                             format_number(moments[2] * trace);
  if (moments[0] <= kInertiaRelativeTolerance) {
    reject(where, line, "inertia tensor is not positive definite (" + listed + ")");
  }
  if (moments[2] > moments[0] + moments[1] + kInertiaRelativeTolerance) {
    reject(where, line,
           "inertia tensor violates the triangle inequality (" + listed +
               "; the largest must not exceed the sum of the other two)");
  }
}

void read_inertial(const tinyxml2::XMLElement* inertial, LinkSpec& link) {
  const std::string where = link_element(link.name, "<inertial>");
  const Transform origin = read_origin(inertial, where);

  const tinyxml2::XMLElement* mass_element = inertial->FirstChildElement("mass");
  if (mass_element == nullptr) reject(where, inertial->GetLineNum(), "missing <mass>");
  const double mass = read_number(mass_element, "value", where + " <mass>");

  const tinyxml2::XMLElement* tensor = inertial->FirstChildElement("inertia");
  if (tensor == nullptr) reject(where, inertial->GetLineNum(), "missing <inertia>");
  const std::string tensor_where = where + " <inertia>";
  auto component = [&](const char* name) { return read_number(tensor, name, tensor_where); };
  const double ixx = component("ixx"), ixy = component("ixy"), ixz = component("ixz"),
               iyy = component("iyy"), iyz = component("iyz"), izz = component("izz");
  Eigen::Matrix3d inertia;
  inertia << ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz;

  // Real URDFs (e.g. franka's panda_link8, *_tcp frames) write massless frames as an
  // all-zero <inertial>; that is exactly "no inertial", so accept it as massless.
  if (mass == 0.0 && inertia.isZero(0.0)) {
    link.zero_mass_inertial = true;
    return;
  }
  if (mass <= 0.0) {
    reject(where + " <mass>", mass_element->GetLineNum(),
           "mass must be > 0 (got " + format_number(mass) +
               "); remove the <inertial> element for a massless link");
  }
  check_inertia(inertia, tensor_where, tensor->GetLineNum());
  link.mass = mass;
  link.com = origin.p;
  link.inertia_com = origin.R * inertia * origin.R.transpose();
}

double read_dimension(const tinyxml2::XMLElement* shape, const char* name,
                      const std::string& where) {
  const double value = read_number(shape, name, where);
  if (value <= 0.0) {
    reject(where, shape->GetLineNum(),
           std::string(name) + " must be > 0 (got " + format_number(value) + ")");
  }
  return value;
}

CollisionSpec read_collision(const tinyxml2::XMLElement* collision, const std::string& link) {
  const std::string where = link_element(link, "<collision>");
  CollisionSpec spec;
  spec.origin = read_origin(collision, where);
  const tinyxml2::XMLElement* geometry = collision->FirstChildElement("geometry");
  if (geometry == nullptr) reject(where, collision->GetLineNum(), "missing <geometry>");
  const tinyxml2::XMLElement* shape = geometry->FirstChildElement();
  if (shape == nullptr) reject(where + " <geometry>", geometry->GetLineNum(), "empty <geometry>");

  const std::string kind = shape->Name();
  const std::string here = where + " <geometry> <" + kind + ">";
  if (kind == "mesh") {
    spec.is_mesh = true;
  } else if (kind == "box") {
    spec.kind = ShapeKind::kBox;
    const std::vector<double> size = read_numbers(shape, "size", 3, here);
    for (int i = 0; i < 3; ++i) {
      if (size[i] <= 0.0) {
        reject(here, shape->GetLineNum(),
               "size components must be > 0 (got " + format_number(size[i]) + ")");
      }
      spec.dims[i] = size[i];
    }
  } else if (kind == "cylinder" || kind == "capsule") {
    spec.kind = kind == "cylinder" ? ShapeKind::kCylinder : ShapeKind::kCapsule;
    spec.dims[0] = read_dimension(shape, "radius", here);
    spec.dims[1] = read_dimension(shape, "length", here);
  } else if (kind == "sphere") {
    spec.kind = ShapeKind::kSphere;
    spec.dims[0] = read_dimension(shape, "radius", here);
  } else {
    reject(here, shape->GetLineNum(),
           "unknown geometry <" + kind + "> (expected box, cylinder, sphere, capsule or mesh)");
  }
  return spec;
}

std::string required_name(const tinyxml2::XMLElement* e, const std::string& what) {
  const char* name = e->Attribute("name");
  if (name == nullptr || *name == '\0') {
    reject("<" + what + ">", e->GetLineNum(), "missing attribute 'name'");
  }
  check_name(name, "<" + what + ">", e->GetLineNum(), "name");
  return name;
}

LinkSpec read_link(const tinyxml2::XMLElement* e) {
  LinkSpec link;
  link.name = required_name(e, "link");
  link.line = e->GetLineNum();
  const tinyxml2::XMLElement* inertial = e->FirstChildElement("inertial");
  if (inertial != nullptr) {
    if (inertial->NextSiblingElement("inertial") != nullptr) {
      reject(link_element(link.name), inertial->NextSiblingElement("inertial")->GetLineNum(),
             "more than one <inertial>");
    }
    read_inertial(inertial, link);
  }
  for (const tinyxml2::XMLElement* c = e->FirstChildElement("collision"); c != nullptr;
       c = c->NextSiblingElement("collision")) {
    link.collisions.push_back(read_collision(c, link.name));
  }
  return link;
}

// ---------------------------------------------------------------- joints

std::string joint_element(const std::string& joint, const std::string& sub = "") {
  return "joint " + quoted(joint) + (sub.empty() ? "" : " " + sub);
}

JointKind read_joint_kind(const tinyxml2::XMLElement* e, const std::string& joint) {
  const char* type = e->Attribute("type");
  if (type == nullptr) reject(joint_element(joint), e->GetLineNum(), "missing attribute 'type'");
  const std::string t = type;
  if (t == "revolute") return JointKind::kRevolute;
  if (t == "continuous") return JointKind::kContinuous;
  if (t == "prismatic") return JointKind::kPrismatic;
  if (t == "fixed") return JointKind::kFixed;
  const char* supported = " (supported: revolute, continuous, prismatic, fixed)";
  if (t == "floating" || t == "planar") {
    reject(joint_element(joint), e->GetLineNum(), "unsupported joint type '" + t + "'" + supported);
  }
  reject(joint_element(joint), e->GetLineNum(), "unknown joint type '" + t + "'" + supported);
}

// Unit axis in the joint frame; URDF default (1, 0, 0).
Eigen::Vector3d read_axis(const tinyxml2::XMLElement* joint_element_xml, const std::string& joint) {
  const tinyxml2::XMLElement* axis = joint_element_xml->FirstChildElement("axis");
  if (axis == nullptr) return Eigen::Vector3d::UnitX();
  const std::string where = joint_element(joint, "<axis>");
  Eigen::Vector3d v =
      read_vector3_or(axis, "xyz", Eigen::Vector3d::UnitX(), where).unaryExpr(&snap_length);
  if (v.isZero(0.0)) {
    reject(where, axis->GetLineNum(),
           std::string("zero axis xyz=\"") +
               (axis->Attribute("xyz") ? axis->Attribute("xyz") : "") +
               "\"; a movable joint needs a direction");
  }
  v.normalize();
  for (int i = 0; i < 3; ++i) {
    if (std::abs(std::abs(v[i]) - 1.0) <= kUnitAxisSnap) {
      const double sign = v[i] > 0 ? 1.0 : -1.0;
      v.setZero();
      v[i] = sign;
      return v;
    }
  }
  return v.unaryExpr(&snap_length);
}

void read_limits(const tinyxml2::XMLElement* e, JointSpec& joint) {
  const tinyxml2::XMLElement* limit = e->FirstChildElement("limit");
  const std::string where = joint_element(joint.name, "<limit>");
  const bool needs_position_limits =
      joint.kind == JointKind::kRevolute || joint.kind == JointKind::kPrismatic;
  if (limit == nullptr) {
    if (needs_position_limits) {
      reject(joint_element(joint.name), e->GetLineNum(),
             std::string(joint.kind == JointKind::kRevolute ? "revolute" : "prismatic") +
                 " joint needs <limit lower upper>" +
                 (joint.kind == JointKind::kRevolute
                      ? " (use type=\"continuous\" for an unlimited revolute joint)"
                      : ""));
    }
    return;
  }
  joint.velocity = read_number_or(limit, "velocity", 0.0, where);
  joint.effort = read_number_or(limit, "effort", 0.0, where);
  if (joint.velocity < 0.0 || joint.effort < 0.0) {
    reject(where, limit->GetLineNum(), "velocity and effort limits must be >= 0");
  }
  if (!needs_position_limits) return;  // continuous: lower/upper are meaningless
  joint.has_position_limits = true;
  joint.lower = read_number_or(limit, "lower", 0.0, where);
  joint.upper = read_number_or(limit, "upper", 0.0, where);
  if (joint.lower > joint.upper) {
    reject(where, limit->GetLineNum(),
           "lower limit " + format_number(joint.lower) + " is above upper limit " +
               format_number(joint.upper));
  }
}

// <parent link="..."/> or <child link="..."/>.
std::string read_link_reference(const tinyxml2::XMLElement* e, const char* which,
                                const std::string& joint, int& line) {
  const tinyxml2::XMLElement* ref = e->FirstChildElement(which);
  const std::string where = joint_element(joint, "<" + std::string(which) + ">");
  if (ref == nullptr)
    reject(joint_element(joint), e->GetLineNum(), "missing <" + std::string(which) + ">");
  const char* link = ref->Attribute("link");
  if (link == nullptr || *link == '\0')
    reject(where, ref->GetLineNum(), "missing attribute 'link'");
  line = ref->GetLineNum();
  check_name(link, where, line, "link");
  return link;
}

JointSpec read_joint(const tinyxml2::XMLElement* e) {
  JointSpec joint;
  joint.name = required_name(e, "joint");
  joint.line = e->GetLineNum();
  joint.kind = read_joint_kind(e, joint.name);
  joint.parent_name = read_link_reference(e, "parent", joint.name, joint.parent_line);
  joint.child_name = read_link_reference(e, "child", joint.name, joint.child_line);
  joint.origin = read_origin(e, joint_element(joint.name));
  if (!joint.is_movable()) return joint;  // axis, limits and mimic mean nothing when fixed
  joint.axis = read_axis(e, joint.name);
  read_limits(e, joint);
  if (const tinyxml2::XMLElement* mimic = e->FirstChildElement("mimic")) {
    const char* of = mimic->Attribute("joint");
    if (of == nullptr || *of == '\0') {
      reject(joint_element(joint.name, "<mimic>"), mimic->GetLineNum(),
             "missing attribute 'joint'");
    }
    check_name(of, joint_element(joint.name, "<mimic>"), mimic->GetLineNum(), "joint");
    joint.mimic_of = of;
    joint.mimic_line = mimic->GetLineNum();
  }
  return joint;
}

// ---------------------------------------------------------------- document

void load_document(const std::string& path, tinyxml2::XMLDocument& doc) {
  const tinyxml2::XMLError status = doc.LoadFile(path.c_str());
  if (status == tinyxml2::XML_ERROR_FILE_NOT_FOUND ||
      status == tinyxml2::XML_ERROR_FILE_COULD_NOT_BE_OPENED) {
    reject("URDF file", 0, "cannot open file");
  }
  if (status != tinyxml2::XML_SUCCESS) {
    // ErrorStr() is "Error=<name> ErrorID=.. (0x..) Line number=N[: detail]"; keep the
    // name and the detail, the line goes into InputError::line.
    const std::string text = doc.ErrorStr();
    const std::size_t detail = text.find(": ", text.find("Line number="));
    reject("XML", doc.ErrorLineNum(),
           std::string("malformed XML (") + doc.ErrorName() + ")" +
               (detail == std::string::npos ? "" : text.substr(detail)));
  }
}

// Appends a link or a joint whose name must be new among its kind (other elements refer to
// them by name): a repeat is rejected at its own line, naming the line of the first one.
template <class Spec>
void add_named(std::vector<Spec>& specs, std::map<std::string, int>& by_name, Spec spec, const std::string& where,
               const char* kind) {
  const auto [it, inserted] = by_name.emplace(spec.name, int(specs.size()));
  if (!inserted) {
    reject(where, spec.line,
           std::string("duplicate ") + kind + " name (first defined on line " +
               std::to_string(specs[std::size_t(it->second)].line) + ")");
  }
  specs.push_back(std::move(spec));
}

RobotSpec read_robot(const tinyxml2::XMLDocument& doc) {
  const tinyxml2::XMLElement* robot = doc.RootElement();
  if (robot == nullptr || std::string(robot->Name()) != "robot") {
    reject(robot ? "<" + std::string(robot->Name()) + ">" : "XML", robot ? robot->GetLineNum() : 0,
           "the document element must be <robot>");
  }
  RobotSpec spec;
  if (const char* name = robot->Attribute("name")) {
    check_name(name, "<robot>", robot->GetLineNum(), "name");
    spec.name = name;
  }
  for (const tinyxml2::XMLElement* e = robot->FirstChildElement(); e != nullptr;
       e = e->NextSiblingElement()) {
    const std::string tag = e->Name();
    if (tag == "link") {
      LinkSpec link = read_link(e);
      const std::string where = link_element(link.name);
      add_named(spec.links, spec.link_by_name, std::move(link), where, "link");
    } else if (tag == "joint") {
      JointSpec joint = read_joint(e);
      const std::string where = joint_element(joint.name);
      add_named(spec.joints, spec.joint_by_name, std::move(joint), where, "joint");
    }
    // <material>, <gazebo>, <transmission>, ... carry nothing the dynamics need.
  }
  return spec;
}

// ---------------------------------------------------------------- tree

int find_link(const RobotSpec& robot, const std::string& name) {
  const auto it = robot.link_by_name.find(name);
  return it == robot.link_by_name.end() ? -1 : it->second;
}

void reject_loop(const RobotSpec& robot, int start_link) {
  // Walk parents from a link known to be on a cycle until it comes round again.
  std::vector<int> cycle_joints;
  int link = start_link;
  do {
    const int j = robot.links[std::size_t(link)].parent_joint;
    cycle_joints.push_back(j);
    link = robot.joints[std::size_t(j)].parent_link;
  } while (link != start_link);
  std::string path;
  for (auto it = cycle_joints.rbegin(); it != cycle_joints.rend(); ++it) {
    path += (path.empty() ? "" : " -> ") + quoted(robot.joints[std::size_t(*it)].name);
  }
  // Name the joint defined last: reading the file top-down, it is the one closing the loop.
  const JointSpec& closing =
      robot.joints[std::size_t(*std::max_element(cycle_joints.begin(), cycle_joints.end()))];
  reject(joint_element(closing.name), closing.line,
         "kinematic loop through joints " + path + "; URDF must describe a tree");
}

// Resolves names; a URDF is a tree: one parent joint per link, no cycles.
void connect_tree(RobotSpec& robot) {
  for (std::size_t j = 0; j < robot.joints.size(); ++j) {
    JointSpec& joint = robot.joints[j];
    joint.parent_link = find_link(robot, joint.parent_name);
    if (joint.parent_link < 0) {
      reject(joint_element(joint.name, "<parent>"), joint.parent_line,
             "unknown link " + quoted(joint.parent_name));
    }
    joint.child_link = find_link(robot, joint.child_name);
    if (joint.child_link < 0) {
      reject(joint_element(joint.name, "<child>"), joint.child_line,
             "unknown link " + quoted(joint.child_name));
    }
    LinkSpec& child = robot.links[std::size_t(joint.child_link)];
    if (child.parent_joint >= 0) {
      const JointSpec& other = robot.joints[std::size_t(child.parent_joint)];
      reject(joint_element(joint.name, "<child>"), joint.child_line,
             "link " + quoted(child.name) + " already has parent joint " + quoted(other.name) +
                 " (line " + std::to_string(other.line) +
                 "); a link with two parents closes a kinematic loop, which URDF cannot express");
    }
    child.parent_joint = int(j);
    robot.links[std::size_t(joint.parent_link)].child_joints.push_back(int(j));
  }
  for (const JointSpec& joint : robot.joints) {
    if (!joint.mimic_of.empty() && robot.joint_by_name.count(joint.mimic_of) == 0) {
      reject(joint_element(joint.name, "<mimic>"), joint.mimic_line,
             "mimics unknown joint " + quoted(joint.mimic_of));
    }
  }
  // With one parent per link, a cycle is a walk up the parents that never ends. Each link
  // is walked over once: a walk stops at a link already known to reach a root (kDone); a
  // link met again in the current walk (kOnWalk) is on a cycle. Walking every link up to
  // its root was O(n * depth): a 20,000-link chain took 8 s (issue 13).
  enum : unsigned char { kUnseen, kOnWalk, kDone };
  std::vector<unsigned char> state(robot.links.size(), kUnseen);
  std::vector<int> walk;
  for (std::size_t start = 0; start < robot.links.size(); ++start) {
    walk.clear();
    int link = int(start);
    while (state[std::size_t(link)] == kUnseen) {
      state[std::size_t(link)] = kOnWalk;
      walk.push_back(link);
      const int j = robot.links[std::size_t(link)].parent_joint;
      if (j < 0) break;
      link = robot.joints[std::size_t(j)].parent_link;
    }
    // Stopped on a link of this walk that has a parent: the walk came round to it.
    if (state[std::size_t(link)] == kOnWalk && robot.links[std::size_t(link)].parent_joint >= 0) {
      reject_loop(robot, link);
    }
    for (int w : walk) state[std::size_t(w)] = kDone;
  }
}

std::vector<bool> subtree_of(const RobotSpec& robot, int root) {
  std::vector<bool> inside(robot.links.size(), false);
  std::vector<int> stack{root};
  while (!stack.empty()) {
    const int link = stack.back();
    stack.pop_back();
    inside[std::size_t(link)] = true;
    for (int j : robot.links[std::size_t(link)].child_joints) {
      stack.push_back(robot.joints[std::size_t(j)].child_link);
    }
  }
  return inside;
}

// Joints from root to tip, in that order.
std::vector<int> find_path(const RobotSpec& robot, int root, int tip) {
  std::vector<int> path;
  for (int link = tip; link != root;) {
    const int j = robot.links[std::size_t(link)].parent_joint;
    if (j < 0) {
      const LinkSpec& t = robot.links[std::size_t(tip)];
      reject("tip link " + quoted(t.name), t.line,
             "not below root link " + quoted(robot.links[std::size_t(root)].name) +
                 " (root and tip must be on one branch, root above tip)");
    }
    path.push_back(j);
    link = robot.joints[std::size_t(j)].parent_link;
  }
  return {path.rbegin(), path.rend()};
}

void check_locks(const RobotSpec& robot, const std::map<std::string, double>& locks,
                 const std::vector<int>& path, const std::vector<bool>& in_subtree,
                 const std::string& root_name) {
  for (const auto& [name, value] : locks) {
    check_name(name, "--lock", 0, "joint");
    const std::string where = "--lock " + name;
    const auto it = robot.joint_by_name.find(name);
    if (it == robot.joint_by_name.end()) reject(where, 0, "no joint named " + quoted(name));
    const JointSpec& joint = robot.joints[std::size_t(it->second)];
    if (!joint.is_movable()) reject(where, joint.line, "joint is fixed; there is nothing to lock");
    for (int j : path) {
      if (j == it->second) {
        reject(where, joint.line,
               "joint is on the chain root->tip; only joints off the chain can be locked");
      }
    }
    if (!in_subtree[std::size_t(joint.parent_link)]) {
      reject(where, joint.line,
             "joint is not below root link " + quoted(root_name) + "; locking it has no effect");
    }
    if (!std::isfinite(value)) reject(where, joint.line, "lock value is not a finite number");
    if (joint.has_position_limits && (value < joint.lower || value > joint.upper)) {
      reject(where, joint.line,
             "lock value " + format_number(value) + " is outside the joint limits [" +
                 format_number(joint.lower) + ", " + format_number(joint.upper) + "]");
    }
  }
}

// Joint frame -> child link frame for a joint held at `value`.
Transform joint_motion(const JointSpec& joint, double value) {
  Transform motion;
  if (joint.kind == JointKind::kPrismatic) {
    motion.p = joint.axis * value;
  } else {
    motion.R = Eigen::AngleAxisd(value, joint.axis).toRotationMatrix();
  }
  return motion;
}

struct Placement {
  bool in_subtree = false;
  int body = -1;
  Transform offset;  // link frame in the body frame
};

// Breadth-first from the root: a chain joint starts a new body; a fixed or locked joint
// keeps the parent's body and composes the offset; anything else cannot be represented.
std::vector<Placement> place_links(const RobotSpec& robot, int root,
                                   const std::vector<int>& body_of_joint,
                                   const std::map<std::string, double>& locks) {
  std::vector<Placement> placement(robot.links.size());
  placement[std::size_t(root)].in_subtree = true;
  std::deque<int> queue{root};
  while (!queue.empty()) {
    const int link = queue.front();
    queue.pop_front();
    const Placement parent = placement[std::size_t(link)];
    for (int j : robot.links[std::size_t(link)].child_joints) {
      const JointSpec& joint = robot.joints[std::size_t(j)];
      Placement& child = placement[std::size_t(joint.child_link)];
      child.in_subtree = true;
      if (body_of_joint[std::size_t(j)] >= 0) {
        child.body = body_of_joint[std::size_t(j)];
      } else if (!joint.is_movable()) {
        child.body = parent.body;
        child.offset = tidy(compose(parent.offset, joint.origin));
      } else if (const auto lock = locks.find(joint.name); lock != locks.end()) {
        child.body = parent.body;
        child.offset =
            tidy(compose(parent.offset, compose(joint.origin, joint_motion(joint, lock->second))));
      } else {
        reject(joint_element(joint.name), joint.line,
               "movable joint " + quoted(joint.name) +
                   " is off the chain root->tip; lock it with --lock " + joint.name + "=VALUE");
      }
      queue.push_back(joint.child_link);
    }
  }
  return placement;
}

ChainJoint make_chain_joint(const JointSpec& joint, const std::vector<Placement>& placement) {
  if (!joint.mimic_of.empty()) {
    reject(joint_element(joint.name, "<mimic>"), joint.mimic_line,
           "mimic joints on the chain root->tip are not supported");
  }
  ChainJoint out;
  out.name = joint.name;
  out.child_link = joint.child_name;
  out.type =
      joint.kind == JointKind::kPrismatic ? ChainJointType::kPrismatic : ChainJointType::kRevolute;
  out.origin = tidy(compose(placement[std::size_t(joint.parent_link)].offset, joint.origin));
  out.axis = joint.axis;
  out.has_position_limits = joint.has_position_limits;
  out.lower = joint.lower;
  out.upper = joint.upper;
  out.velocity_limit = joint.velocity;
  out.effort_limit = joint.effort;
  return out;
}

// Mass-weighted merge of every link rigidly attached to `body`, in the body frame;
// inertia about the merged COM by the parallel-axis theorem.
BodyInertia merge_body(const RobotSpec& robot, const std::vector<Placement>& placement, int body) {
  struct Part {
    double mass;
    Eigen::Vector3d com;
    Eigen::Matrix3d inertia_com;
  };
  std::vector<Part> parts;
  double total = 0.0;
  for (std::size_t l = 0; l < robot.links.size(); ++l) {
    const LinkSpec& link = robot.links[l];
    const Placement& place = placement[l];
    if (!place.in_subtree || place.body != body || link.mass == 0.0) continue;
    const Eigen::Matrix3d& R = place.offset.R;
    parts.push_back(
        {link.mass, R * link.com + place.offset.p, R * link.inertia_com * R.transpose()});
    total += link.mass;
  }
  BodyInertia merged;
  if (parts.empty()) return merged;
  merged.mass = total;
  // Weights m/M (not sum(m c)/M) keep a single-link body's COM bit-exact.
  for (const Part& part : parts) merged.com += (part.mass / total) * part.com;
  for (const Part& part : parts) {
    const Eigen::Vector3d d = part.com - merged.com;
    merged.inertia_com +=
        part.inertia_com +
        part.mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
  }
  merged.inertia_com = 0.5 * (merged.inertia_com + merged.inertia_com.transpose());
  return merged;
}

void collect_shapes(const RobotSpec& robot, const std::vector<Placement>& placement, Chain& chain) {
  for (std::size_t l = 0; l < robot.links.size(); ++l) {
    const LinkSpec& link = robot.links[l];
    const Placement& place = placement[l];
    if (!place.in_subtree) continue;
    for (const CollisionSpec& collision : link.collisions) {
      if (collision.is_mesh) {
        chain.warnings.push_back("link " + quoted(link.name) + ": mesh collision ignored");
        continue;
      }
      Shape shape;
      shape.link = link.name;
      shape.body = place.body;
      shape.kind = collision.kind;
      shape.pose = tidy(compose(place.offset, collision.origin));
      for (int i = 0; i < 3; ++i) shape.dims[i] = collision.dims[i];
      chain.shapes.push_back(shape);
    }
  }
}

Chain build_chain(const ChainRequest& request) {
  tinyxml2::XMLDocument doc;
  load_document(request.urdf_path, doc);
  RobotSpec robot = read_robot(doc);
  connect_tree(robot);

  check_name(request.root_link, "--root", 0, "link");
  check_name(request.tip_link, "--tip", 0, "link");
  const int root = find_link(robot, request.root_link);
  if (root < 0) {
    reject("root link " + quoted(request.root_link), 0,
           "no such link in robot " + quoted(robot.name));
  }
  const int tip = find_link(robot, request.tip_link);
  if (tip < 0) {
    reject("tip link " + quoted(request.tip_link), 0,
           "no such link in robot " + quoted(robot.name));
  }
  const std::vector<int> path = find_path(robot, root, tip);
  const std::vector<bool> in_subtree = subtree_of(robot, root);
  check_locks(robot, request.locked_joints, path, in_subtree, request.root_link);

  std::vector<int> body_of_joint(robot.joints.size(), -1);
  std::vector<int> chain_joints;
  for (int j : path) {
    if (robot.joints[std::size_t(j)].is_movable()) {
      body_of_joint[std::size_t(j)] = int(chain_joints.size());
      chain_joints.push_back(j);
    }
  }
  if (chain_joints.empty()) {
    reject("chain " + quoted(request.root_link) + " -> " + quoted(request.tip_link),
           robot.links[std::size_t(tip)].line, "no movable joint between root and tip");
  }

  // The expression graph holds at most 64 variables per function; inverse dynamics uses
  // q, qd and qdd of every joint (symbolic.h), so 3 n <= 64.
  if (chain_joints.size() > kMaxDof) {
    reject("chain " + quoted(request.root_link) + " -> " + quoted(request.tip_link), robot.links[std::size_t(tip)].line,
           std::to_string(chain_joints.size()) + " movable joints; the generator supports at most " +
               std::to_string(kMaxDof) + " (64 symbolic variables: q, qd, qdd per joint)");
  }

  const std::vector<Placement> placement =
      place_links(robot, root, body_of_joint, request.locked_joints);

  Chain chain;
  chain.robot_name = robot.name;
  chain.root_link = request.root_link;
  chain.tip_link = request.tip_link;
  for (std::size_t b = 0; b < chain_joints.size(); ++b) {
    ChainJoint joint = make_chain_joint(robot.joints[std::size_t(chain_joints[b])], placement);
    joint.body = merge_body(robot, placement, int(b));
    if (joint.body.mass == 0.0) {
      chain.warnings.push_back("body " + std::to_string(b) + " (moved by joint " +
                               quoted(joint.name) + ") has no mass");
    }
    chain.joints.push_back(std::move(joint));
  }
  chain.tip_body = placement[std::size_t(tip)].body;
  chain.tip_offset = placement[std::size_t(tip)].offset;
  for (std::size_t l = 0; l < robot.links.size(); ++l) {
    if (!placement[l].in_subtree) continue;
    const LinkSpec& link = robot.links[l];
    chain.links.push_back({link.name, placement[l].body, placement[l].offset});
    if (link.zero_mass_inertial) {
      chain.warnings.push_back("link " + quoted(link.name) +
                               ": <inertial> with zero mass and zero inertia treated as massless");
    }
  }
  collect_shapes(robot, placement, chain);
  return chain;
}

}  // namespace

bool load_chain(const ChainRequest& request, Chain& chain, InputError& err) {
  try {
    chain = build_chain(request);
    return true;
  } catch (const Rejection& rejection) {
    err = InputError{request.urdf_path, rejection.element, rejection.line, rejection.reason};
    return false;
  }
}

}  // namespace momenta::codegen
