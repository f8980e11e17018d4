// Target check: calls EVERY generated function (and reads every constexpr table) of one
// shipped robot in the target's scalar, so that the cross build proves the generated code
// compiles with product flags, links, fits, and pulls in no heap (check_elf.cmake).
//
// Built once per robot: -DMOMENTA_ROBOT=<id> -DMOMENTA_ROBOT_HEADER=<momenta/robots/<id>.h>
// -DMOMENTA_SCALAR=<double|float>. Inputs are read from and results written to volatile
// objects, so nothing can be constant-folded or optimised away. Each call sits in its own
// non-inlined function, which makes per-function flash and stack sizes readable from the
// ELF (`nm --size-sort`) and from -fstack-usage. The program need not run (it would, given
// RAM that holds its inputs: main returns 0).
#include MOMENTA_ROBOT_HEADER

#include <cstddef>

namespace {

using Robot = momenta::robots::MOMENTA_ROBOT;
using S = MOMENTA_SCALAR;
constexpr int N = Robot::kDof;

using Vector = Robot::Vector<S>;
using Matrix = Robot::Matrix<S>;
using Jacobian = Robot::Jacobian<S>;
using Vector3 = Robot::Vector3<S>;
using Vector6 = Robot::Vector6<S>;
using Pose = Robot::Pose<S>;
using BodyPoses = Robot::BodyPoses<S>;

// Inputs: q, qd, qdd, tau, a point; the body index for the point Jacobians.
volatile S g_input[4 * N + 3];
volatile int g_body = Robot::kTipBody;
// Every result is stored here coefficient by coefficient.
volatile S g_sink;
volatile double g_sink_data;  // tables are double; copied, never converted (no soft double)
volatile int g_sink_int;
const char* volatile g_sink_name;
volatile bool g_sink_ok;

struct Inputs {
  Vector q, qd, qdd, tau;
  Vector3 point;
};

Inputs read_inputs() {
  Inputs in;
  for (int i = 0; i < N; ++i) {
    in.q(i) = g_input[i];
    in.qd(i) = g_input[N + i];
    in.qdd(i) = g_input[2 * N + i];
    in.tau(i) = g_input[3 * N + i];
  }
  for (int i = 0; i < 3; ++i) in.point(i) = g_input[4 * N + i];
  return in;
}

template <class Derived>
void sink(const Eigen::MatrixBase<Derived>& m) {
  for (Eigen::Index r = 0; r < m.rows(); ++r)
    for (Eigen::Index c = 0; c < m.cols(); ++c) g_sink = m(r, c);
}
void sink(S value) { g_sink = value; }
void sink(const Pose& pose) {
  sink(pose.R);
  sink(pose.p);
}
void sink_data(const momenta::ConstPose& pose) {
  for (const auto& row : pose.R)
    for (double v : row) g_sink_data = v;
  for (double v : pose.p) g_sink_data = v;
}
template <std::size_t K>
void sink_data(const std::array<double, K>& values) {
  for (double v : values) g_sink_data = v;
}

#define MOMENTA_CHECK_FN __attribute__((noinline)) void

MOMENTA_CHECK_FN check_forward_kinematics(const Inputs& in) {
  BodyPoses poses;
  Robot::forward_kinematics(in.q, poses);
  for (const Pose& pose : poses) sink(pose);
}
MOMENTA_CHECK_FN check_tip_pose(const Inputs& in) {
  Pose tip;
  Robot::tip_pose(in.q, tip);
  sink(tip);
}
MOMENTA_CHECK_FN check_tip_jacobian(const Inputs& in) {
  Jacobian J;
  Robot::tip_jacobian(in.q, J);
  sink(J);
}
MOMENTA_CHECK_FN check_tip_pose_and_jacobian(const Inputs& in) {
  Pose tip;
  Jacobian J;
  Robot::tip_pose_and_jacobian(in.q, tip, J);
  sink(tip);
  sink(J);
}
MOMENTA_CHECK_FN check_tip_jacobian_dot_qd(const Inputs& in) {
  Vector6 jdot_qd;
  Robot::tip_jacobian_dot_qd(in.q, in.qd, jdot_qd);
  sink(jdot_qd);
}
MOMENTA_CHECK_FN check_point_jacobian(const Inputs& in) {
  Jacobian J;
  g_sink_ok = Robot::point_jacobian(g_body, in.point, in.q, J);  // every body via the switch
  sink(J);
}
MOMENTA_CHECK_FN check_point_jacobian_dot_qd(const Inputs& in) {
  Vector6 jdot_qd;
  g_sink_ok = Robot::point_jacobian_dot_qd(g_body, in.point, in.q, in.qd, jdot_qd);
  sink(jdot_qd);
}
MOMENTA_CHECK_FN check_mass_matrix(const Inputs& in) {
  Matrix M;
  Robot::mass_matrix(in.q, M);
  sink(M);
}
MOMENTA_CHECK_FN check_gravity_torque(const Inputs& in) {
  Vector g;
  Robot::gravity_torque(in.q, g);
  sink(g);
}
MOMENTA_CHECK_FN check_gravity_jacobian(const Inputs& in) {
  Matrix G;
  Robot::gravity_jacobian(in.q, G);
  sink(G);
}
MOMENTA_CHECK_FN check_gravity_rate_terms(const Inputs& in) {
  Matrix G;
  Vector gdot, g2;
  Robot::gravity_rate_terms(in.q, in.qd, G, gdot, g2);
  sink(G);
  sink(gdot);
  sink(g2);
}
MOMENTA_CHECK_FN check_coriolis_torque(const Inputs& in) {
  Vector c;
  Robot::coriolis_torque(in.q, in.qd, c);
  sink(c);
}
MOMENTA_CHECK_FN check_christoffel_matrix(const Inputs& in) {
  Matrix Sm;
  Robot::christoffel_matrix(in.q, in.qd, Sm);
  sink(Sm);
}
MOMENTA_CHECK_FN check_christoffel_transpose_qd(const Inputs& in) {
  Vector stqd;
  Robot::christoffel_transpose_qd(in.q, in.qd, stqd);
  sink(stqd);
}
MOMENTA_CHECK_FN check_momentum(const Inputs& in) {
  Vector p;
  Robot::momentum(in.q, in.qd, p);
  sink(p);
}
MOMENTA_CHECK_FN check_kinetic_energy(const Inputs& in) {
  sink(Robot::kinetic_energy(in.q, in.qd));
}
MOMENTA_CHECK_FN check_potential_energy(const Inputs& in) {
  sink(Robot::potential_energy(in.q));
}
MOMENTA_CHECK_FN check_inverse_dynamics(const Inputs& in) {
  Vector tau;
  Robot::inverse_dynamics(in.q, in.qd, in.qdd, tau);
  sink(tau);
}
MOMENTA_CHECK_FN check_forward_dynamics(const Inputs& in) {
  Vector qdd;
  Robot::forward_dynamics(in.q, in.qd, in.tau, qdd);
  sink(qdd);
}
MOMENTA_CHECK_FN check_residual_terms(const Inputs& in) {
  Vector p, g, stqd;
  Robot::residual_terms(in.q, in.qd, p, g, stqd);
  sink(p);
  sink(g);
  sink(stqd);
}
MOMENTA_CHECK_FN check_cycle_terms(const Inputs& in) {
  Robot::CycleTerms<S> w;
  Robot::cycle_terms(in.q, in.qd, w);
  sink(w.p);
  sink(w.g);
  sink(w.STqd);
  sink(w.h);
  sink(w.L);
  sink(w.d_inv);
  Vector qdd;
  Robot::forward_dynamics_from_terms(w, in.tau, qdd);
  sink(qdd);
}

// The constexpr description a controller reads (limits, drives, links, shapes).
MOMENTA_CHECK_FN check_tables() {
  g_sink_name = Robot::kName;
  g_sink_name = Robot::kUrdfHash;
  g_sink_name = Robot::kRootLink;
  g_sink_name = Robot::kTipLink;
  for (const char* name : Robot::kJointNames) g_sink_name = name;
  for (const char* name : Robot::kBodyLinkNames) g_sink_name = name;
  for (momenta::JointType type : Robot::kJointTypes) g_sink_int = static_cast<int>(type);
  for (bool limited : Robot::kHasPositionLimits) g_sink_ok = limited;
  sink_data(Robot::kPositionLower);
  sink_data(Robot::kPositionUpper);
  sink_data(Robot::kVelocityLimit);
  sink_data(Robot::kEffortLimit);
  sink_data(Robot::kBodyMass);
  for (const auto& com : Robot::kBodyCom) sink_data(com);
  for (const auto& inertia : Robot::kBodyInertia) sink_data(inertia);
  sink_data(Robot::kGravity);
  sink_data(Robot::kTipOffset);
  for (const momenta::JointDriveParameters& d : Robot::kDrive) {
    g_sink_data = d.viscous_Nms;
    g_sink_data = d.coulomb_Nm;
    g_sink_data = d.stribeck_Nm;
    g_sink_data = d.stribeck_velocity;
    g_sink_data = d.smoothing_velocity;
    g_sink_data = d.motor_inertia;
    g_sink_data = d.stiffness;
    g_sink_data = d.damping;
    g_sink_data = d.gear_ratio;
    g_sink_data = d.torque_limit_Nm;
  }
  for (const momenta::LinkPlacement& link : Robot::kLinks) {
    g_sink_name = link.name;
    g_sink_int = link.body;
    sink_data(link.offset);
  }
  for (const momenta::CollisionPrimitive& shape : Robot::kCollision) {
    g_sink_name = shape.link;
    g_sink_int = shape.body;
    g_sink_int = static_cast<int>(shape.type);
    sink_data(shape.pose);
    for (double v : shape.dims) g_sink_data = v;
  }
}

}  // namespace

int main() {
  const Inputs in = read_inputs();
  check_forward_kinematics(in);
  check_tip_pose(in);
  check_tip_jacobian(in);
  check_tip_pose_and_jacobian(in);
  check_tip_jacobian_dot_qd(in);
  check_point_jacobian(in);
  check_point_jacobian_dot_qd(in);
  check_mass_matrix(in);
  check_gravity_torque(in);
  check_gravity_jacobian(in);
  check_gravity_rate_terms(in);
  check_coriolis_torque(in);
  check_christoffel_matrix(in);
  check_christoffel_transpose_qd(in);
  check_momentum(in);
  check_kinetic_energy(in);
  check_potential_energy(in);
  check_inverse_dynamics(in);
  check_forward_dynamics(in);
  check_residual_terms(in);
  check_cycle_terms(in);
  check_tables();
  return 0;
}
