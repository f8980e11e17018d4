// Momenta SIL — contact models acting on the simulated arm (sim/plant/README.md).
//
// Everything the outside world does to the robot in a scenario lives here:
//   - fixed obstacles (sphere, box, half-space plane) and a balloon (a soft sphere), touched
//     by the robot's collision primitives (Robot::kCollision) through a penalty
//     spring-damper normal force  F_n = max(0, k*delta + d*delta_dot)  (no tangential
//     friction, no pulling);
//   - scripted forces at a point of a link (step, ramp, pulse, table), also used for an
//     intentional human push;
//   - a dummy head: a mass-spring-damper (its own 3-D state, integrated with the arm) with
//     a spherical contact surface; it reports its acceleration (seed: collision tests with a
//     dummy head, head acceleration as the injury measure);
//   - a human body region (ISO/TS 15066 Annex A, body_regions.h): the region's effective mass
//     on a mount spring (the rest of the body; a hand's mount can move its rest point towards
//     a target: a push as an impedance), touched through the region's tissue spring K_H, or
//     clamped against a rigid backstop (quasi-static contact). The force follows the relative
//     motion, so a robot that yields really relieves it;
//   - a payload: a point mass attached to the tip body at a given time (and optionally
//     detached) — part of the arm's dynamics, not an external force.
// Seed: tau_K = J_K(q)^T F_K for a contact force F_K at the contact point (linear rows of the
// point Jacobian, root frame); tau_external() of the plant is the sum over all contacts.
//
// Approximations (documented, deliberate):
//   - robot cylinders are treated as capsules of the same radius and cylinder length (the
//     flat ends become hemispheres, so a capsule reaches r further along its axis); robot
//     boxes as capsules along their longest axis with radius = the larger of the other two
//     half sizes; robot spheres exactly;
//   - primitives on the root (body -1) are ignored: they cannot move and exert no joint
//     torque; more robot shapes (a tool, a gripper) can be added with add_robot_capsule();
//   - one contact point per (robot primitive, obstacle) pair: the deepest point of the
//     primitive's axis segment; a report sums the forces of all primitives touching the
//     obstacle and names the primitive carrying the largest force;
//   - the dummy head and the balloon are spheres; the head moves, obstacles do not.
//
// Setup (add_*) may allocate and returns an id >= 0, or -1 with a message in *error.
// Evaluation (called by Plant during advance()) never allocates.
#pragma once

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <momenta/model_types.h>
#include <momenta/sim/plant/body_regions.h>

namespace momenta::sil {

template <class Robot>
class Plant;

namespace detail {
// Coefficient-wise std::isfinite: unlike Eigen's allFinite() (which computes x - x) it raises
// no floating-point exception on an infinite input.
template <class Derived>
bool all_finite(const Eigen::MatrixBase<Derived>& m) {
  bool ok = true;
  for (Eigen::Index j = 0; j < m.cols(); ++j) {
    for (Eigen::Index i = 0; i < m.rows(); ++i) ok = std::isfinite(m(i, j)) && ok;
  }
  return ok;
}
}  // namespace detail

enum class ContactKind : std::uint8_t {
  kSphereObstacle = 0,
  kBoxObstacle = 1,
  kPlaneObstacle = 2,
  kScriptedForce = 3,
  kDummyHead = 4,
  kBalloon = 5,
  kPayload = 6,
  kHumanBody = 7,
};

inline const char* contact_kind_name(ContactKind kind) {
  switch (kind) {
    case ContactKind::kSphereObstacle: return "sphere obstacle";
    case ContactKind::kBoxObstacle: return "box obstacle";
    case ContactKind::kPlaneObstacle: return "plane obstacle";
    case ContactKind::kScriptedForce: return "scripted force";
    case ContactKind::kDummyHead: return "dummy head";
    case ContactKind::kBalloon: return "balloon";
    case ContactKind::kPayload: return "payload";
    case ContactKind::kHumanBody: return "human body region";
  }
  return "?";
}

// Normal penalty law of a geometric contact: F_n = max(0, k*delta + d*delta_dot), delta the
// penetration depth, delta_dot its rate.
struct Penalty {
  double stiffness_N_per_m = 2.0e4;
  double damping_Ns_per_m = 50.0;
};

enum class ProfileKind : std::uint8_t {
  kStep = 0,   // magnitude_N from start_s on (until start_s + duration_s when duration_s > 0)
  kRamp = 1,   // 0 -> magnitude_N linearly over rise_s from start_s, then held (same end rule)
  kPulse = 2,  // magnitude_N for start_s <= t < start_s + duration_s (duration_s > 0 required)
  kTable = 3,  // piecewise linear through (t_s, F_N) pairs, t strictly increasing; the first
               // and last values are held outside the table
};

struct ForceProfile {
  ProfileKind kind = ProfileKind::kStep;
  double magnitude_N = 0.0;
  double start_s = 0.0;
  double rise_s = 0.0;
  double duration_s = 0.0;
  std::vector<std::pair<double, double>> table;  // kTable only

  // Signed force magnitude at time t_s (no allocation).
  double value_N(double t_s) const {
    const bool ended = duration_s > 0.0 && t_s >= start_s + duration_s;
    switch (kind) {
      case ProfileKind::kStep: return (t_s >= start_s && !ended) ? magnitude_N : 0.0;
      case ProfileKind::kRamp: {
        if (t_s < start_s || ended) return 0.0;
        if (rise_s <= 0.0) return magnitude_N;
        return magnitude_N * std::min(1.0, (t_s - start_s) / rise_s);
      }
      case ProfileKind::kPulse: return (t_s >= start_s && !ended) ? magnitude_N : 0.0;
      case ProfileKind::kTable: {
        if (table.empty()) return 0.0;
        if (t_s <= table.front().first) return table.front().second;
        if (t_s >= table.back().first) return table.back().second;
        // Tables are short (a handful of knots): a linear scan keeps this simple.
        for (std::size_t i = 1; i < table.size(); ++i) {
          if (t_s < table[i].first) {
            const auto& a = table[i - 1];
            const auto& b = table[i];
            const double w = (t_s - a.first) / (b.first - a.first);
            return a.second + w * (b.second - a.second);
          }
        }
        return table.back().second;
      }
    }
    return 0.0;
  }
};

// A force of prescribed magnitude profile along a fixed root-frame direction, applied at a
// point fixed on a link. The link is named by its URDF name (any entry of Robot::kLinks,
// the point given in that link's frame) or, when link is empty, by chain body index (the
// point given in the body frame).
struct ScriptedForce {
  std::string link;
  int body = -1;
  Eigen::Vector3d point_in_body_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction_root = Eigen::Vector3d::UnitX();  // normalised when added
  ForceProfile profile;
};

// Dummy head: m x_dd = -k (x - x_rest) - d x_d + F_contact (seed: head impact tests).
struct DummyHead {
  double mass_kg = 4.5;
  double stiffness_N_per_m = 2.0e4;   // neck / mounting spring
  double damping_Ns_per_m = 60.0;
  Eigen::Vector3d rest_position_m = Eigen::Vector3d::Zero();  // centre of the head sphere
  double radius_m = 0.08;
  Penalty contact{1.0e5, 100.0};      // skin/skull penalty against the robot
};

// A human body region (body_regions.h) as a sphere of radius_m: the region's effective mass
// m_H on a mount spring-damper towards its rest point (the rest of the body),
//   m_H x_dd = -k_m (x - x_rest(t)) - d_m x_d + F_contact,
// touched through the tissue spring K_H of the region (Table A.2) with damping d_c:
//   F_n = max(0, K_H delta + d_c delta_dot).
// clamped: the region lies against a rigid backstop (quasi-static, clamping contact): it
// does not move, the force is K_H delta.
// A push is a hand whose rest point moves from rest_position_m to push_target_m over
// [push_start_s, push_start_s + push_duration_s] (a smooth quintic blend): the hand pushes
// with its mount stiffness (an arm impedance) and the force drops when the robot yields.
// Defaults (stated assumptions, not from the standard): the mount returns the region to rest
// with a 1 Hz critically damped posture response (k_m = m_H (2 pi)^2, d_m = 2 sqrt(k_m m_H))
// unless given; tissue damping d_c = 0.1 sqrt(K_H m_H) (10 % of critical for the region on
// its tissue spring).
struct HumanBody {
  BodyRegion region = BodyRegion::kHandFinger;
  Eigen::Vector3d rest_position_m = Eigen::Vector3d::Zero();  // centre of the region's sphere
  double radius_m = 0.04;
  bool clamped = false;
  double mount_stiffness_N_per_m = -1.0;  // < 0: the 1 Hz default above
  double mount_damping_Ns_per_m = -1.0;   // < 0: critical for the mount
  double tissue_damping_Ns_per_m = -1.0;  // < 0: the 10 % default above
  double contact_area_cm2 = 1.0;          // pressure = force / area (body_regions.h)
  bool push = false;
  Eigen::Vector3d push_target_m = Eigen::Vector3d::Zero();
  double push_start_s = 0.0;
  double push_duration_s = 1.0;
};

// A soft sphere fixed in space (a low-stiffness obstacle).
struct Balloon {
  Eigen::Vector3d center_m = Eigen::Vector3d::Zero();
  double radius_m = 0.15;
  double stiffness_N_per_m = 500.0;
  double damping_Ns_per_m = 5.0;
};

// A point mass carried by the tip body from attach_s to detach_s. It adds m J_c^T J_c to M,
// m J_c^T (Jdot_c qd - gravity) to the bias (J_c: linear point Jacobian of the CoM).
struct Payload {
  double attach_s = 0.0;
  double detach_s = std::numeric_limits<double>::infinity();
  double mass_kg = 1.0;
  Eigen::Vector3d com_in_tip_body_m = Eigen::Vector3d::Zero();  // frame of body Robot::kTipBody
  // Rotational inertia about its CoM [kg m^2], tip-body axes (zero: a point mass). A rigid
  // body adds its spatial inertia to the tip body (RigidBodyModel::add_rigid_body).
  Eigen::Matrix3d inertia_com_kgm2 = Eigen::Matrix3d::Zero();
};

// State of one contact after the last evaluation (end of the last advance()).
struct ContactReport {
  ContactKind kind = ContactKind::kScriptedForce;
  bool enabled = true;
  bool active = false;         // a non-zero force acts on the robot
  int body = -1;               // chain body the force acts on (-1 when inactive)
  const char* link = "";       // URDF link of that body's primitive / of the scripted force
  Eigen::Vector3d point_root_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d force_root_N = Eigen::Vector3d::Zero();  // force ON the robot
  double force_N = 0.0;        // |force_root_N|
  double penetration_m = 0.0;  // geometric contacts: deepest penetration
  int body_region = -1;        // human body region (BodyRegion value), -1 otherwise
  double pressure_N_per_cm2 = 0.0;  // human body region: force_N / contact_area_cm2
};

template <class Robot>
class ContactSet {
 public:
  static constexpr int N = Robot::kDof;
  using Vec = Eigen::Matrix<double, N, 1>;
  using Vec3 = Eigen::Vector3d;
  using Jac = typename Robot::template Jacobian<double>;
  using BodyPoses = typename Robot::template BodyPoses<double>;

  ContactSet() { build_robot_shapes(); }

  // --- setup (may allocate) -------------------------------------------------------------
  int add_sphere_obstacle(const Vec3& center_m, double radius_m, const Penalty& penalty,
                          std::string* error) {
    if (!check_vec(center_m, "sphere obstacle centre", error) ||
        !check_positive(radius_m, "sphere obstacle radius_m", error) ||
        !check_penalty(penalty, "sphere obstacle", error)) {
      return -1;
    }
    Entry e = geometric_entry(ContactKind::kSphereObstacle, center_m, penalty);
    e.radius = radius_m;
    return push(e);
  }

  // Box: centre, orientation (columns = box axes in the root frame), half sizes.
  int add_box_obstacle(const Vec3& center_m, const Eigen::Matrix3d& orientation,
                       const Vec3& half_extents_m, const Penalty& penalty, std::string* error) {
    if (!check_vec(center_m, "box obstacle centre", error) ||
        !check_penalty(penalty, "box obstacle", error)) {
      return -1;
    }
    if (!detail::all_finite(orientation) ||
        (orientation.transpose() * orientation - Eigen::Matrix3d::Identity()).norm() > 1e-6 ||
        orientation.determinant() < 0.0) {
      set_error(error, "box obstacle: orientation must be a rotation matrix (R^T R = I, det +1)");
      return -1;
    }
    if (!detail::all_finite(half_extents_m) || half_extents_m.minCoeff() <= 0.0) {
      set_error(error, "box obstacle: half_extents_m must be finite and > 0");
      return -1;
    }
    Entry e = geometric_entry(ContactKind::kBoxObstacle, center_m, penalty);
    e.orientation = orientation;
    e.half_extents = half_extents_m;
    return push(e);
  }

  // Half-space {x : normal . (x - point) <= 0} is solid; normal points into free space.
  int add_plane_obstacle(const Vec3& point_m, const Vec3& normal, const Penalty& penalty,
                         std::string* error) {
    if (!check_vec(point_m, "plane obstacle point", error) ||
        !check_penalty(penalty, "plane obstacle", error)) {
      return -1;
    }
    if (!detail::all_finite(normal) || normal.norm() < 1e-9) {
      set_error(error, "plane obstacle: normal must be finite and non-zero");
      return -1;
    }
    Entry e = geometric_entry(ContactKind::kPlaneObstacle, point_m, penalty);
    e.normal = normal.normalized();
    return push(e);
  }

  int add_scripted_force(const ScriptedForce& force, std::string* error) {
    Entry e;
    e.kind = ContactKind::kScriptedForce;
    if (!resolve_point(force.link, force.body, force.point_in_body_m, "scripted force", e, error)) {
      return -1;
    }
    if (!detail::all_finite(force.direction_root) || force.direction_root.norm() < 1e-9) {
      set_error(error, "scripted force: direction_root must be finite and non-zero");
      return -1;
    }
    if (!check_profile(force.profile, error)) return -1;
    e.direction = force.direction_root.normalized();
    e.profile = force.profile;
    return push(e);
  }

  // An intentional push by a human hand: a smooth bell of peak_N over duration_s (raised
  // cosine, sampled into a table), slow compared with an impact (seed: intentional contact is
  // low-frequency, collisions are high-frequency).
  int add_human_push(const std::string& link, const Vec3& point_in_link_m,
                     const Vec3& direction_root, double peak_N, double start_s,
                     double duration_s, std::string* error) {
    if (!std::isfinite(peak_N) || !std::isfinite(start_s) ||
        !check_positive(duration_s, "human push duration_s", error)) {
      if (error != nullptr && error->empty()) *error = "human push: peak_N and start_s must be finite";
      return -1;
    }
    ScriptedForce f;
    f.link = link;
    f.point_in_body_m = point_in_link_m;
    f.direction_root = direction_root;
    f.profile.kind = ProfileKind::kTable;
    constexpr int kKnots = 33;
    for (int i = 0; i < kKnots; ++i) {
      const double s = static_cast<double>(i) / (kKnots - 1);
      constexpr double kTwoPi = 6.283185307179586;
      const double bell = 0.5 * (1.0 - std::cos(kTwoPi * s));
      f.profile.table.emplace_back(start_s + s * duration_s, peak_N * bell);
    }
    return add_scripted_force(f, error);
  }

  int add_dummy_head(const DummyHead& head, std::string* error) {
    if (!check_positive(head.mass_kg, "dummy head mass_kg", error) ||
        !check_positive(head.stiffness_N_per_m, "dummy head stiffness_N_per_m", error) ||
        !check_non_negative(head.damping_Ns_per_m, "dummy head damping_Ns_per_m", error) ||
        !check_vec(head.rest_position_m, "dummy head rest_position_m", error) ||
        !check_positive(head.radius_m, "dummy head radius_m", error) ||
        !check_penalty(head.contact, "dummy head contact", error)) {
      return -1;
    }
    Entry e = geometric_entry(ContactKind::kDummyHead, head.rest_position_m, head.contact);
    e.radius = head.radius_m;
    e.head = head;
    at_rest(e);
    return push(e);
  }

  int add_human_body(const HumanBody& human, std::string* error) {
    if (static_cast<unsigned>(human.region) >= static_cast<unsigned>(kBodyRegionCount)) {
      set_error(error, "human body: region is not a BodyRegion");
      return -1;
    }
    const BodyRegionData& d = body_region_data(human.region);
    const double m = d.effective_mass_kg;
    const double K = 1000.0 * d.spring_N_per_mm;
    constexpr double kTwoPi = 6.283185307179586;
    const double km = human.mount_stiffness_N_per_m < 0.0 ? m * kTwoPi * kTwoPi : human.mount_stiffness_N_per_m;
    const double dm = human.mount_damping_Ns_per_m < 0.0 ? 2.0 * std::sqrt(km * m) : human.mount_damping_Ns_per_m;
    const double dc = human.tissue_damping_Ns_per_m < 0.0 ? 0.1 * std::sqrt(K * m) : human.tissue_damping_Ns_per_m;
    if (!check_vec(human.rest_position_m, "human body rest_position_m", error) ||
        !check_positive(human.radius_m, "human body radius_m", error) ||
        !check_non_negative(km, "human body mount_stiffness_N_per_m", error) ||
        !check_non_negative(dm, "human body mount_damping_Ns_per_m", error) ||
        !check_non_negative(dc, "human body tissue_damping_Ns_per_m", error) ||
        !check_positive(human.contact_area_cm2, "human body contact_area_cm2", error)) {
      return -1;
    }
    if (human.push && (!check_vec(human.push_target_m, "human body push_target_m", error) ||
                       !std::isfinite(human.push_start_s) ||
                       !check_positive(human.push_duration_s, "human body push_duration_s", error))) {
      if (error != nullptr && error->empty()) *error = "human body: push_start_s must be finite";
      return -1;
    }
    if (human.push && human.clamped) {
      set_error(error, "human body: a clamped region cannot push (its backstop holds it)");
      return -1;
    }
    if (human.push && !(km > 0.0)) {
      set_error(error, "human body: a push needs mount_stiffness_N_per_m > 0 (the arm impedance)");
      return -1;
    }
    Entry e = geometric_entry(ContactKind::kHumanBody, human.rest_position_m, Penalty{K, dc});
    e.radius = human.radius_m;
    e.head.mass_kg = m;
    e.head.stiffness_N_per_m = km;
    e.head.damping_Ns_per_m = dm;
    e.head.rest_position_m = human.rest_position_m;
    e.head.radius_m = human.radius_m;
    e.head.contact = e.penalty;
    e.human = human;
    at_rest(e);
    e.report.body_region = static_cast<int>(human.region);
    return push(e);
  }

  int add_balloon(const Balloon& balloon, std::string* error) {
    const Penalty penalty{balloon.stiffness_N_per_m, balloon.damping_Ns_per_m};
    if (!check_vec(balloon.center_m, "balloon center_m", error) ||
        !check_positive(balloon.radius_m, "balloon radius_m", error) ||
        !check_penalty(penalty, "balloon", error)) {
      return -1;
    }
    Entry e = geometric_entry(ContactKind::kBalloon, balloon.center_m, penalty);
    e.radius = balloon.radius_m;
    return push(e);
  }

  static constexpr int kMaxPayloads = 8;

  int add_payload(const Payload& payload, std::string* error) {
    int payloads = 0;
    for (const auto& e : entries_) payloads += e.kind == ContactKind::kPayload ? 1 : 0;
    if (payloads >= kMaxPayloads) {
      set_error(error, "payload: at most " + std::to_string(kMaxPayloads) + " payloads");
      return -1;
    }
    if (!std::isfinite(payload.attach_s) || std::isnan(payload.detach_s) ||
        !(payload.detach_s > payload.attach_s)) {
      set_error(error, "payload: attach_s must be finite and detach_s > attach_s");
      return -1;
    }
    if (!check_positive(payload.mass_kg, "payload mass_kg", error) ||
        !check_vec(payload.com_in_tip_body_m, "payload com_in_tip_body_m", error)) {
      return -1;
    }
    if (!payload.inertia_com_kgm2.allFinite() ||
        !(payload.inertia_com_kgm2 - payload.inertia_com_kgm2.transpose()).isZero(1e-12)) {
      set_error(error, "payload inertia_com_kgm2 must be finite and symmetric");
      return -1;
    }
    Entry e;
    e.kind = ContactKind::kPayload;
    e.payload = payload;
    e.body = Robot::kTipBody;
    e.point_in_body = payload.com_in_tip_body_m;
    e.link = link_of_body(Robot::kTipBody);
    return push(e);
  }

  // A robot collision shape beyond Robot::kCollision (e.g. from a scenario config: a tool,
  // a gripper): a capsule on a URDF link, centre and axis in that link's frame, radius and
  // cylinder length [m] (length 0 = a sphere). Returns the shape's index, or -1 + *error.
  int add_robot_capsule(const std::string& link, const Vec3& center_in_link_m,
                        const Vec3& axis_in_link, double radius_m, double length_m,
                        std::string* error) {
    Entry where;
    if (!resolve_point(link, -1, center_in_link_m, "robot capsule", where, error) ||
        !check_positive(radius_m, "robot capsule radius_m", error) ||
        !check_non_negative(length_m, "robot capsule length_m", error)) {
      return -1;
    }
    if (!detail::all_finite(axis_in_link) || axis_in_link.norm() < 1e-9) {
      set_error(error, "robot capsule: axis_in_link must be finite and non-zero");
      return -1;
    }
    Eigen::Matrix3d R;
    Vec3 p;
    for (const auto& l : Robot::kLinks) {
      if (link == l.name) to_eigen(l.offset, R, p);
    }
    RobotShape s;
    s.body = where.body;
    s.link = where.link;
    s.center_in_body = where.point_in_body;
    s.axis_in_body = R * axis_in_link.normalized();
    s.half_length = 0.5 * length_m;
    s.radius = radius_m;
    shapes_.push_back(s);
    return static_cast<int>(shapes_.size()) - 1;
  }
  int robot_shape_count() const { return static_cast<int>(shapes_.size()); }

  // Switch a contact off/on without removing it (ids stay valid). false: unknown id.
  bool set_enabled(int id, bool enabled) {
    if (id < 0 || id >= count()) return false;
    entries_[static_cast<std::size_t>(id)].report.enabled = enabled;
    return true;
  }

  // Place a dummy head (e.g. to start a free oscillation). false: id is not a head, or the
  // values are not finite.
  bool set_head_state(int id, const Vec3& position_m, const Vec3& velocity_m_per_s) {
    if (id < 0 || id >= count()) return false;
    Entry& e = entries_[static_cast<std::size_t>(id)];
    if (!moves(e.kind) || !detail::all_finite(position_m) ||
        !detail::all_finite(velocity_m_per_s)) {
      return false;
    }
    e.head_x = e.stage_x = position_m;
    e.head_v = e.stage_v = velocity_m_per_s;
    return true;
  }

  // --- results ---------------------------------------------------------------------------
  int count() const { return static_cast<int>(entries_.size()); }
  // Report of contact `id` (a report of an unknown id is a default, inactive report).
  const ContactReport& report(int id) const {
    static const ContactReport kNone{};
    if (id < 0 || id >= count()) return kNone;
    return entries_[static_cast<std::size_t>(id)].report;
  }
  // Dummy head state (zero for an id that is not a head).
  Vec3 head_acceleration(int id) const { return head_field(id, &Entry::head_a); }
  Vec3 head_position(int id) const { return head_field(id, &Entry::head_x); }
  Vec3 head_velocity(int id) const { return head_field(id, &Entry::head_v); }

  // Chain body of a URDF link name (Robot::kLinks), -2 when the name is unknown.
  static int body_of_link(const std::string& link) {
    for (const auto& l : Robot::kLinks) {
      if (link == l.name) return l.body;
    }
    return -2;
  }

 private:
  friend class Plant<Robot>;

  struct RobotShape {
    int body = 0;
    const char* link = "";
    Vec3 center_in_body = Vec3::Zero();
    Vec3 axis_in_body = Vec3::UnitZ();
    double half_length = 0.0;
    double radius = 0.0;
  };

  struct Entry {
    ContactKind kind = ContactKind::kScriptedForce;
    // geometry (obstacles, head, balloon)
    Vec3 center = Vec3::Zero();
    double radius = 0.0;
    Eigen::Matrix3d orientation = Eigen::Matrix3d::Identity();
    Vec3 half_extents = Vec3::Zero();
    Vec3 normal = Vec3::UnitZ();
    Penalty penalty;
    // scripted force / payload
    int body = -1;
    const char* link = "";
    Vec3 point_in_body = Vec3::Zero();
    Vec3 direction = Vec3::UnitX();
    ForceProfile profile;
    Payload payload;
    // dummy head state: committed (x, v), RK4 stage input and accumulators
    DummyHead head;    // also the mass and mount of a human body region
    HumanBody human;
    Vec3 head_x = Vec3::Zero(), head_v = Vec3::Zero(), head_a = Vec3::Zero();
    Vec3 stage_x = Vec3::Zero(), stage_v = Vec3::Zero(), stage_a = Vec3::Zero();
    Vec3 start_x = Vec3::Zero(), start_v = Vec3::Zero();
    Vec3 sum_dx = Vec3::Zero(), sum_dv = Vec3::Zero();
    ContactReport report;
  };

  // ---- used by Plant (no allocation) ----------------------------------------------------
  bool needs_kinematics() const {
    for (const auto& e : entries_) {
      if (e.report.enabled && e.kind != ContactKind::kPayload) return true;
    }
    return false;
  }

  // Payload active over the substep starting at t_s (activation only changes at substep
  // boundaries, so RK4 stages see smooth dynamics).
  bool payload_active(const Entry& e, double t_s) const {
    return e.kind == ContactKind::kPayload && e.report.enabled && t_s >= e.payload.attach_s &&
           t_s < e.payload.detach_s;
  }

  // External joint torque of all enabled non-payload contacts at (t, q, qd), with the dummy
  // heads at their stage state; writes head stage accelerations. When `report` is true the
  // reports are refreshed and the wrist wrench (contacts on the tip body beyond the sensor
  // plane, torque about the sensor origin) is accumulated into *wrist.
  void evaluate(double t_s, const Vec& q, const Vec& qd, const BodyPoses& poses, bool report,
                Vec& tau_ext, Eigen::Matrix<double, 6, 1>* wrist) {
    tau_ext.setZero();
    Jac J;
    Vec3 sensor_p = Vec3::Zero();
    Eigen::Matrix3d sensor_R = Eigen::Matrix3d::Identity();
    if (report && wrist != nullptr) {
      wrist->setZero();
      sensor_frame(poses, sensor_R, sensor_p);
    }
    for (auto& e : entries_) {
      if (report) {
        e.report.active = false;
        e.report.force_root_N.setZero();
        e.report.force_N = 0.0;
        e.report.penetration_m = 0.0;
        e.report.pressure_N_per_cm2 = 0.0;
        e.report.body = -1;
        if (e.kind == ContactKind::kScriptedForce || e.kind == ContactKind::kPayload) {
          e.report.body = e.body;
          e.report.link = e.link;
        } else {
          e.report.link = "";
        }
      }
      if (moves(e.kind)) e.stage_a = head_free_acceleration(e, t_s);
      if (!e.report.enabled || e.kind == ContactKind::kPayload) continue;
      if (e.kind == ContactKind::kScriptedForce) {
        const double f = e.profile.value_N(t_s);
        if (f == 0.0) continue;
        const Vec3 F = f * e.direction;
        Robot::point_jacobian(e.body, e.point_in_body, q, J);
        tau_ext.noalias() += J.template topRows<3>().transpose() * F;
        if (report) {
          const Vec3 p = poses[static_cast<std::size_t>(e.body)].p +
                         poses[static_cast<std::size_t>(e.body)].R * e.point_in_body;
          e.report.active = true;
          e.report.point_root_m = p;
          e.report.force_root_N = F;
          e.report.force_N = F.norm();
          if (wrist != nullptr) add_wrist(e.body, p, F, sensor_R, sensor_p, *wrist);
        }
        continue;
      }
      // Geometric contact: every moving robot primitive against this obstacle.
      double best_force = 0.0;
      for (const auto& s : shapes_) {
        const auto& pose = poses[static_cast<std::size_t>(s.body)];
        const Vec3 c = pose.p + pose.R * s.center_in_body;
        const Vec3 axis = pose.R * s.axis_in_body;
        const Vec3 a = c - s.half_length * axis;
        const Vec3 b = c + s.half_length * axis;
        if (e.kind == ContactKind::kBoxObstacle) {
          // Cheap rejection before the search: the box lies inside the sphere of radius
          // |half_extents| about its centre, so if even the segment's point closest to the
          // centre is farther than that + r, nothing touches.
          const Vec3 ab = b - a;
          const double len2 = ab.squaredNorm();
          const double t = len2 < 1e-18 ? 0.0 : std::clamp((e.center - a).dot(ab) / len2, 0.0, 1.0);
          if ((a + t * ab - e.center).norm() > e.half_extents.norm() + s.radius) continue;
        }
        Vec3 deepest, n;
        const double sd = deepest_on_segment(e, a, b, deepest, n);
        const double delta = s.radius - sd;
        if (!(delta > 0.0)) continue;
        const Vec3 p = deepest - s.radius * n;  // contact point on the robot's surface
        const Vec3 p_body = pose.R.transpose() * (p - pose.p);
        Robot::point_jacobian(s.body, p_body, q, J);
        const Vec3 v_robot = J.template topRows<3>() * qd;
        const Vec3 v_obstacle = moves(e.kind) ? e.stage_v : Vec3::Zero();
        const double delta_dot = -n.dot(v_robot - v_obstacle);
        const double fn = std::max(0.0, e.penalty.stiffness_N_per_m * delta +
                                            e.penalty.damping_Ns_per_m * delta_dot);
        if (fn == 0.0) continue;
        const Vec3 F = fn * n;
        tau_ext.noalias() += J.template topRows<3>().transpose() * F;
        if (moves(e.kind) && !clamped(e)) e.stage_a -= F / e.head.mass_kg;
        if (report) {
          e.report.active = true;
          e.report.force_root_N += F;
          e.report.penetration_m = std::max(e.report.penetration_m, delta);
          if (fn > best_force) {
            best_force = fn;
            e.report.body = s.body;
            e.report.link = s.link;
            e.report.point_root_m = p;
          }
          if (wrist != nullptr) add_wrist(s.body, p, F, sensor_R, sensor_p, *wrist);
        }
      }
      if (report) {
        e.report.force_N = e.report.force_root_N.norm();
        if (e.kind == ContactKind::kHumanBody) e.report.pressure_N_per_cm2 = e.report.force_N / e.human.contact_area_cm2;
      }
    }
  }

  // Flange frame (tip link) = pose(kTipBody) * kTipOffset: where the wrist F/T sensor sits.
  static void sensor_frame(const BodyPoses& poses, Eigen::Matrix3d& R, Vec3& p) {
    const auto& tip = poses[static_cast<std::size_t>(Robot::kTipBody)];
    Eigen::Matrix3d Ro;
    Vec3 po;
    to_eigen(Robot::kTipOffset, Ro, po);
    R = tip.R * Ro;
    p = tip.p + tip.R * po;
  }

  // A force on the tip body counts for the wrist sensor when it acts beyond the sensor plane
  // (on the tool side of the flange: (p - p_sensor) . z_sensor >= 0).
  static void add_wrist(int body, const Vec3& p, const Vec3& F, const Eigen::Matrix3d& sensor_R,
                        const Vec3& sensor_p, Eigen::Matrix<double, 6, 1>& wrist) {
    if (body != Robot::kTipBody) return;
    if ((p - sensor_p).dot(sensor_R.col(2)) < -1e-12) return;
    wrist.template head<3>() += F;
    wrist.template tail<3>() += (p - sensor_p).cross(F);
  }

  // RK4 bookkeeping of the dummy heads (the Plant drives the stages). Every step visits only
  // the bodies with their own state (moves()), and every step that sets the committed state
  // (commit, restore, reset) starts the next stage from it.
  template <class F>
  void for_each_moving(F&& f) {
    for (auto& e : entries_) {
      if (moves(e.kind)) f(e);
    }
  }
  static void stage_from_head(Entry& e) {
    e.stage_x = e.head_x;
    e.stage_v = e.head_v;
  }
  void heads_begin() {
    for_each_moving([](Entry& e) {
      e.start_x = e.head_x;
      e.start_v = e.head_v;
      stage_from_head(e);
      e.sum_dx.setZero();
      e.sum_dv.setZero();
    });
  }
  // After stage `weight` (1 or 2 of the 1-2-2-1 rule) was evaluated; next stage starts at
  // start + next_fraction * h * derivative.
  void heads_stage_done(double weight, double next_fraction_h) {
    for_each_moving([weight, next_fraction_h](Entry& e) {
      const Vec3 dx = e.stage_v;
      const Vec3 dv = e.stage_a;
      e.sum_dx += weight * dx;
      e.sum_dv += weight * dv;
      e.stage_x = e.start_x + next_fraction_h * dx;
      e.stage_v = e.start_v + next_fraction_h * dv;
    });
  }
  void heads_commit(double h) {
    for_each_moving([h](Entry& e) {
      e.head_x = e.start_x + h / 6.0 * e.sum_dx;
      e.head_v = e.start_v + h / 6.0 * e.sum_dv;
      stage_from_head(e);
    });
  }
  void heads_restore() {
    for_each_moving([](Entry& e) {
      e.head_x = e.start_x;
      e.head_v = e.start_v;
      stage_from_head(e);
    });
  }
  void heads_latch_acceleration() {
    for_each_moving([](Entry& e) { e.head_a = e.stage_a; });
  }
  bool heads_finite() const {
    for (const auto& e : entries_) {
      if (moves(e.kind) && !(detail::all_finite(e.head_x) && detail::all_finite(e.head_v))) {
        return false;
      }
    }
    return true;
  }
  void reset_heads() {
    for_each_moving([](Entry& e) {
      at_rest(e);
      stage_from_head(e);
    });
  }
  // A head or body region at rest on its mount: at its rest point, not moving.
  static void at_rest(Entry& e) {
    e.head_x = e.head.rest_position_m;
    e.head_v.setZero();
    e.head_a.setZero();
  }

  // Bodies with their own state: the dummy head and the human body regions.
  static bool moves(ContactKind k) { return k == ContactKind::kDummyHead || k == ContactKind::kHumanBody; }
  static bool clamped(const Entry& e) { return e.kind == ContactKind::kHumanBody && e.human.clamped; }

  // Rest point of the mount at t: fixed, or a push's quintic blend 10s^3 - 15s^4 + 6s^5
  // (zero velocity and acceleration at both ends) from rest_position_m to push_target_m.
  static Vec3 rest_at(const Entry& e, double t_s) {
    if (e.kind != ContactKind::kHumanBody || !e.human.push) return e.head.rest_position_m;
    const double u = std::clamp((t_s - e.human.push_start_s) / e.human.push_duration_s, 0.0, 1.0);
    const double b = u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
    return e.head.rest_position_m + b * (e.human.push_target_m - e.head.rest_position_m);
  }

  static Vec3 head_free_acceleration(const Entry& e, double t_s) {
    if (clamped(e)) return Vec3::Zero();  // held by the backstop: x stays at rest, v = 0
    return (-e.head.stiffness_N_per_m * (e.stage_x - rest_at(e, t_s)) -
            e.head.damping_Ns_per_m * e.stage_v) /
           e.head.mass_kg;
  }

  // Signed distance of point x to the obstacle and the outward unit normal there.
  static double signed_distance(const Entry& e, const Vec3& x, Vec3& normal) {
    switch (e.kind) {
      case ContactKind::kPlaneObstacle:
        normal = e.normal;
        return e.normal.dot(x - e.center);
      case ContactKind::kBoxObstacle: {
        const Vec3 local = e.orientation.transpose() * (x - e.center);
        const Vec3 excess = local.cwiseAbs() - e.half_extents;
        const Vec3 outside = excess.cwiseMax(0.0);
        const double out_norm = outside.norm();
        if (out_norm > 0.0) {
          Vec3 g;
          for (int i = 0; i < 3; ++i) g(i) = (local(i) < 0.0 ? -1.0 : 1.0) * outside(i);
          normal = e.orientation * (g / out_norm);
          return out_norm;
        }
        int axis = 0;
        excess.maxCoeff(&axis);
        Vec3 g = Vec3::Zero();
        g(axis) = local(axis) < 0.0 ? -1.0 : 1.0;
        normal = e.orientation * g;
        return excess(axis);
      }
      default: {  // spheres: obstacle, balloon, dummy head (at its stage position)
        const Vec3 c = moves(e.kind) ? e.stage_x : e.center;
        const Vec3 d = x - c;
        const double dn = d.norm();
        normal = dn > 1e-12 ? Vec3(d / dn) : Vec3::UnitZ();
        return dn - e.radius;
      }
    }
  }

  // Deepest point of segment [a, b] in the obstacle's signed distance (convex obstacles:
  // the signed distance is convex along the segment). Returns the signed distance there.
  static double deepest_on_segment(const Entry& e, const Vec3& a, const Vec3& b, Vec3& point,
                                   Vec3& normal) {
    const Vec3 ab = b - a;
    const double len2 = ab.squaredNorm();
    double t = 0.0;
    if (len2 < 1e-18) {
      t = 0.0;
    } else if (e.kind == ContactKind::kPlaneObstacle) {
      const double da = e.normal.dot(a - e.center);
      const double db = e.normal.dot(b - e.center);
      // A segment parallel to the plane touches along its length: take the middle so the
      // contact point does not jump between the ends.
      t = std::abs(da - db) < 1e-9 ? 0.5 : (da < db ? 0.0 : 1.0);
    } else if (e.kind == ContactKind::kBoxObstacle) {
      // Golden-section search of the convex function t -> sd(a + t ab): 48 iterations
      // shrink [0,1] to 1e-10, a fixed cost per call.
      constexpr double kInvPhi = 0.6180339887498949;
      double lo = 0.0, hi = 1.0;
      double x1 = hi - kInvPhi * (hi - lo), x2 = lo + kInvPhi * (hi - lo);
      Vec3 nn;
      double f1 = signed_distance(e, a + x1 * ab, nn), f2 = signed_distance(e, a + x2 * ab, nn);
      for (int i = 0; i < 48; ++i) {
        if (f1 <= f2) {
          hi = x2;
          x2 = x1;
          f2 = f1;
          x1 = hi - kInvPhi * (hi - lo);
          f1 = signed_distance(e, a + x1 * ab, nn);
        } else {
          lo = x1;
          x1 = x2;
          f1 = f2;
          x2 = lo + kInvPhi * (hi - lo);
          f2 = signed_distance(e, a + x2 * ab, nn);
        }
      }
      t = 0.5 * (lo + hi);
    } else {  // sphere-like: closest point of the segment to the centre
      const Vec3 c = moves(e.kind) ? e.stage_x : e.center;
      t = std::clamp((c - a).dot(ab) / len2, 0.0, 1.0);
    }
    point = a + t * ab;
    return signed_distance(e, point, normal);
  }

  static void to_eigen(const ConstPose& cp, Eigen::Matrix3d& R, Vec3& p) {
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) R(i, j) = cp.R[i][j];
      p(i) = cp.p[i];
    }
  }

  static const char* link_of_body(int body) {
    for (const auto& l : Robot::kLinks) {
      if (l.body == body) return l.name;
    }
    return "";
  }

  void build_robot_shapes() {
    for (const auto& c : Robot::kCollision) {
      if (c.body < 0) continue;  // fixed to the root: exerts no joint torque
      RobotShape s;
      s.body = c.body;
      s.link = c.link;
      Eigen::Matrix3d R;
      Vec3 p;
      to_eigen(c.pose, R, p);
      s.center_in_body = p;
      switch (c.type) {
        case ShapeType::kSphere:
          s.radius = c.dims[0];
          s.half_length = 0.0;
          break;
        case ShapeType::kCylinder:
        case ShapeType::kCapsule:
          s.radius = c.dims[0];
          s.half_length = 0.5 * c.dims[1];
          s.axis_in_body = R.col(2);
          break;
        case ShapeType::kBox: {
          int longest = 0;
          const Vec3 half(0.5 * c.dims[0], 0.5 * c.dims[1], 0.5 * c.dims[2]);
          half.maxCoeff(&longest);
          double r = 0.0;
          for (int i = 0; i < 3; ++i) {
            if (i != longest) r = std::max(r, half(i));
          }
          s.radius = r;
          s.half_length = std::max(0.0, half(longest) - r);
          s.axis_in_body = R.col(longest);
          break;
        }
      }
      shapes_.push_back(s);
    }
  }

  bool resolve_point(const std::string& link, int body, const Vec3& point, const char* what,
                     Entry& e, std::string* error) {
    if (!detail::all_finite(point)) {
      set_error(error, std::string(what) + ": point_in_body_m must be finite");
      return false;
    }
    if (!link.empty()) {
      for (const auto& l : Robot::kLinks) {
        if (link != l.name) continue;
        if (l.body < 0) {
          set_error(error, std::string(what) + ": link '" + link +
                               "' is fixed to the root, a force on it exerts no joint torque");
          return false;
        }
        Eigen::Matrix3d R;
        Vec3 p;
        to_eigen(l.offset, R, p);
        e.body = l.body;
        e.link = l.name;
        e.point_in_body = p + R * point;  // link frame -> body frame
        return true;
      }
      std::string known;
      for (const auto& l : Robot::kLinks) known += std::string(known.empty() ? "" : ", ") + l.name;
      set_error(error, std::string(what) + ": unknown link '" + link + "' (robot " + Robot::kName +
                           " has: " + known + ")");
      return false;
    }
    if (body < 0 || body >= N) {
      set_error(error, std::string(what) + ": no link name and body " + std::to_string(body) +
                           " is not a chain body (0.." + std::to_string(N - 1) + ")");
      return false;
    }
    e.body = body;
    e.link = link_of_body(body);
    e.point_in_body = point;
    return true;
  }

  static bool check_profile(const ForceProfile& p, std::string* error) {
    if (!std::isfinite(p.magnitude_N) || !std::isfinite(p.start_s) || !std::isfinite(p.rise_s) ||
        !std::isfinite(p.duration_s) || p.rise_s < 0.0 || p.duration_s < 0.0) {
      set_error(error, "force profile: magnitude_N, start_s, rise_s, duration_s must be finite, "
                       "rise_s and duration_s >= 0");
      return false;
    }
    if (p.kind == ProfileKind::kPulse && !(p.duration_s > 0.0)) {
      set_error(error, "force profile: a pulse needs duration_s > 0");
      return false;
    }
    if (p.kind == ProfileKind::kTable) {
      if (p.table.empty()) {
        set_error(error, "force profile: a table needs at least one (t_s, F_N) pair");
        return false;
      }
      for (std::size_t i = 0; i < p.table.size(); ++i) {
        if (!std::isfinite(p.table[i].first) || !std::isfinite(p.table[i].second)) {
          set_error(error, "force profile: table entry " + std::to_string(i) + " is not finite");
          return false;
        }
        if (i > 0 && !(p.table[i].first > p.table[i - 1].first)) {
          set_error(error, "force profile: table times must increase strictly (entry " +
                               std::to_string(i) + ")");
          return false;
        }
      }
    }
    return true;
  }

  static bool check_vec(const Vec3& v, const char* what, std::string* error) {
    if (detail::all_finite(v)) return true;
    set_error(error, std::string(what) + " must be finite");
    return false;
  }
  static bool check_positive(double v, const char* what, std::string* error) {
    if (std::isfinite(v) && v > 0.0) return true;
    set_error(error, std::string(what) + " must be finite and > 0 (got " + std::to_string(v) + ")");
    return false;
  }
  static bool check_non_negative(double v, const char* what, std::string* error) {
    if (std::isfinite(v) && v >= 0.0) return true;
    set_error(error, std::string(what) + " must be finite and >= 0 (got " + std::to_string(v) + ")");
    return false;
  }
  static bool check_penalty(const Penalty& p, const char* what, std::string* error) {
    return check_positive(p.stiffness_N_per_m, (std::string(what) + ": stiffness_N_per_m").c_str(),
                          error) &&
           check_non_negative(p.damping_Ns_per_m,
                              (std::string(what) + ": damping_Ns_per_m").c_str(), error);
  }
  static void set_error(std::string* error, const std::string& message) {
    if (error != nullptr) *error = message;
  }

  // What a contact with a geometric shape states first: its kind, its centre (a plane's
  // reference point) and its penalty law; the caller adds the shape's own fields.
  static Entry geometric_entry(ContactKind kind, const Vec3& center, const Penalty& penalty) {
    Entry e;
    e.kind = kind;
    e.center = center;
    e.penalty = penalty;
    return e;
  }

  int push(Entry& e) {
    e.report.kind = e.kind;
    if (e.kind == ContactKind::kScriptedForce || e.kind == ContactKind::kPayload) {
      e.report.link = e.link;
    }
    entries_.push_back(e);
    return count() - 1;
  }

  Vec3 head_field(int id, Vec3 Entry::*field) const {
    if (id < 0 || id >= count()) return Vec3::Zero();
    const Entry& e = entries_[static_cast<std::size_t>(id)];
    return moves(e.kind) ? e.*field : Vec3::Zero();
  }

  std::vector<RobotShape> shapes_;
  std::vector<Entry> entries_;
};

}  // namespace momenta::sil
