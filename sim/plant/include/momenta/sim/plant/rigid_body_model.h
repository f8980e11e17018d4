// Momenta SIL — a run-time rigid-body model of a serial chain: the plant's "truth" dynamics.
//
// Why: the observer and the residuals in core use the generated model
// (robots/*/generated). A plant that integrated the same functions would be the model, so
// no model error could ever show. This class takes every inertial parameter as plain
// run-time data (a Monte-Carlo draw needs no rebuild) and evaluates the dynamics with its
// own recursions, written from
//   R. Featherstone, "Rigid Body Dynamics Algorithms", Springer 2008 (RBDA below),
// and shares no code with the code generator. With the nominal parameters
// (from_robot<Robot>()) it agrees with the generated model to rounding
// (tests/sil_plant/test_rigid_body_model.cpp).
//
// Conventions (the same as the generated headers, codegen/README.md):
//   T_body(i) = T_body(i-1) * origin_i * Motion(axis_i, q_i),   T_body(-1) = root frame,
//   revolute: Motion = rotation by q_i about axis_i; prismatic: translation q_i * axis_i.
// Spatial vectors are expressed in body coordinates at the body origin, angular part
// first: motion m = [w; v], force f = [n; f] (RBDA ch. 2). A rigid-body inertia about the
// body origin is kept as (m, h = m c, I_o = I_c - m [c]x[c]x) (RBDA ch. 2, rigid-body inertia):
//   I [w; v] = [I_o w + h x v ; m v - h x w].
// Coordinate transform body i -> parent, x_parent = R x_i + p (R, p from origin and q_i):
//   motion  parent -> i:  w_i = R^T w,  v_i = R^T (v + w x p)       (RBDA ch. 2, X = rot(E) xlt(r))
//   force   i -> parent:  f_p = R f_i,  n_p = R n_i + p x (R f_i)    (X^* = X^-T)
//
// Algorithms: inverse dynamics by the recursive Newton-Euler algorithm (RBDA Table 5.1,
// gravity by the fictitious base acceleration -g, §5.3), joint-space inertia by the
// composite-rigid-body algorithm (RBDA Table 6.2), forward dynamics by CRBA + Cholesky
// (RBDA ch. 6: H qdd = tau - C, C from RNEA at qdd = 0). Chosen over the articulated-body
// algorithm (RBDA Table 7.1) because for n <= 7 the dense 7x7 Cholesky is a few hundred
// flops and both passes are simple 3-vector code (an ABA has the same order of work at
// n = 7, RBDA §7.3's operation counts); the benchmarks (tests/sil_plant: momenta-sil-bench in
// `./momenta bench`, sil-plant-bench) report the cost per call next to the generated forward
// dynamics. Energies: T = 1/2 sum v_i . I_i v_i, U = -sum m_i g . c_i (root frame).
//
// Two classes: RigidBodyModel holds the parameters (data a Monte-Carlo draw changes) and
// offers each function as a convenience that builds an evaluator per call; RigidBodyDynamics
// is that evaluator — it prepares what does not depend on the state (inertia about the joint
// origin, per-joint rotation coefficients) once, and is what the plant keeps and calls.
//
// Kinematics only (no kinematic error is modelled): joint origins and axes are copied from
// the robot header; the plant may use the generated forward kinematics and point Jacobians
// for contacts.
//
// Fixed-size Eigen, no heap in any evaluation; validate() / apply_errors() may build strings.
#pragma once

#include <Eigen/Dense>

#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>

#include <momenta/model_types.h>

namespace momenta::sil {

// Per-link error of the truth w.r.t. the nominal body (applied by apply_inertial_errors).
//   mass' = mass (1 + mass_rel)
//   com'  = com + com_offset_m                       (body frame [m])
//   I_c'  = V diag(J_k (1 + inertia_rel_k)) V^T        (J_k, V: principal moments/axes of
//                                                       the nominal I_c, ascending J_k)
// The inertia error is independent of the mass error (a heavier link of unchanged
// inertia is a valid body); both are relative, dimensionless.
struct BodyError {
  double mass_rel = 0.0;
  std::array<double, 3> com_offset_m{{0.0, 0.0, 0.0}};
  std::array<double, 3> inertia_rel{{0.0, 0.0, 0.0}};
};

// Truth inertial errors: explicit per link plus seeded normal draws on top of them.
// Draws: std::mt19937_64(seed), std::normal_distribution; per link in root->tip order:
// mass_rel ~ N(0, sigma_mass_rel), com offset x,y,z ~ N(0, sigma_com_m),
// inertia_rel_1..3 ~ N(0, sigma_inertia_rel). A draw that gives an invalid body (mass <= 0,
// a principal moment < 0, triangle inequality broken) is rejected and that link drawn
// again (rejection sampling: still deterministic for a seed; the count is reported). An
// explicit error that gives an invalid body is an input error.
template <int N>
struct InertialErrors {
  std::array<BodyError, N> body{};
  double sigma_mass_rel = 0.0;
  double sigma_com_m = 0.0;
  double sigma_inertia_rel = 0.0;
  std::uint64_t seed = 0;
  bool any() const {
    if (sigma_mass_rel != 0.0 || sigma_com_m != 0.0 || sigma_inertia_rel != 0.0) return true;
    for (const BodyError& b : body) {
      if (b.mass_rel != 0.0) return true;
      for (int k = 0; k < 3; ++k) {
        if (b.com_offset_m[static_cast<std::size_t>(k)] != 0.0 ||
            b.inertia_rel[static_cast<std::size_t>(k)] != 0.0) {
          return true;
        }
      }
    }
    return false;
  }
};

template <int N>
class RigidBodyDynamics;

template <int N>
class RigidBodyModel {
 public:
  using Vec = Eigen::Matrix<double, N, 1>;
  using Mat = Eigen::Matrix<double, N, N>;
  using Vec3 = Eigen::Vector3d;
  using Mat3 = Eigen::Matrix3d;

  struct Body {  // in the body frame
    double mass = 0.0;                    // [kg]
    Vec3 com = Vec3::Zero();              // [m]
    Mat3 inertia_com = Mat3::Zero();      // [kg m^2] about the CoM, body axes
  };
  struct Joint {
    JointType type = JointType::kRevolute;
    Mat3 origin_R = Mat3::Identity();     // body i-1 (or root) -> joint frame at q = 0
    Vec3 origin_p = Vec3::Zero();         // [m]
    Vec3 axis = Vec3::UnitZ();            // unit, joint frame
  };

  std::array<Body, N> bodies{};
  std::array<Joint, N> joints{};
  Vec3 gravity = Vec3(0.0, 0.0, -9.81);   // [m/s^2] root frame

  // The nominal model from a generated robot header's constants (kJointOrigin, kJointAxis,
  // kJointTypes, kBodyMass, kBodyCom, kBodyInertia, kGravity).
  template <class Robot>
  static RigidBodyModel from_robot() {
    static_assert(Robot::kDof == N, "RigidBodyModel<N>::from_robot: Robot::kDof != N");
    RigidBodyModel m;
    for (int i = 0; i < N; ++i) {
      const auto k = static_cast<std::size_t>(i);
      Joint& j = m.joints[k];
      j.type = Robot::kJointTypes[k];
      const ConstPose& o = Robot::kJointOrigin[k];
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) j.origin_R(r, c) = o.R[r][c];
        j.origin_p(r) = o.p[r];
        j.axis(r) = Robot::kJointAxis[k][static_cast<std::size_t>(r)];
      }
      Body& b = m.bodies[k];
      b.mass = Robot::kBodyMass[k];
      for (int r = 0; r < 3; ++r) b.com(r) = Robot::kBodyCom[k][static_cast<std::size_t>(r)];
      const auto& I = Robot::kBodyInertia[k];  // {ixx, iyy, izz, ixy, ixz, iyz}
      b.inertia_com << I[0], I[3], I[4], I[3], I[1], I[5], I[4], I[5], I[2];
    }
    for (int r = 0; r < 3; ++r) m.gravity(r) = Robot::kGravity[static_cast<std::size_t>(r)];
    return m;
  }

  // Physical validity: finite; mass > 0; I_c symmetric, principal moments >= 0 and the
  // triangle inequality J_a + J_b >= J_c (a rotational inertia about the CoM belongs to a
  // real mass distribution only if these hold: J_a + J_b - J_c = 2 int r_c^2 dm >= 0); unit axes; orthonormal origin
  // rotations. Tolerances: 1e-9 relative to the largest moment (round-off of header
  // literals), 1e-9 on unit length / orthonormality.
  bool validate(std::string* why) const {
    for (int i = 0; i < N; ++i) {
      const std::string where = "link " + std::to_string(i) + ": ";
      std::string w;
      if (!body_valid(bodies[static_cast<std::size_t>(i)], w)) return fail(why, where + w);
      const Joint& j = joints[static_cast<std::size_t>(i)];
      if (!(j.origin_R.allFinite() && j.origin_p.allFinite() && j.axis.allFinite())) {
        return fail(why, "joint " + std::to_string(i) + ": origin and axis must be finite");
      }
      if (std::abs(j.axis.norm() - 1.0) > 1e-9) {
        return fail(why, "joint " + std::to_string(i) + ": axis must be a unit vector");
      }
      if (!(j.origin_R.transpose() * j.origin_R - Mat3::Identity()).isZero(1e-9) ||
          j.origin_R.determinant() < 0.0) {
        return fail(why, "joint " + std::to_string(i) + ": origin rotation is not a rotation");
      }
      if (j.type != JointType::kRevolute && j.type != JointType::kPrismatic) {
        return fail(why, "joint " + std::to_string(i) + ": type is neither revolute nor prismatic");
      }
    }
    if (!gravity.allFinite()) return fail(why, "gravity must be finite");
    return true;
  }

  static bool body_valid(const Body& b, std::string& why) {
    if (!(std::isfinite(b.mass) && b.com.allFinite() && b.inertia_com.allFinite())) {
      why = "mass, com and inertia must be finite";
      return false;
    }
    if (!(b.mass > 0.0)) {
      why = "mass must be > 0 (got " + std::to_string(b.mass) + " kg)";
      return false;
    }
    const double scale = b.inertia_com.cwiseAbs().maxCoeff();
    const double tol = 1e-9 * scale + 1e-300;
    if (!(b.inertia_com - b.inertia_com.transpose()).isZero(tol)) {
      why = "inertia_com must be symmetric";
      return false;
    }
    const Eigen::SelfAdjointEigenSolver<Mat3> es(b.inertia_com, Eigen::EigenvaluesOnly);
    const Vec3 J = es.eigenvalues();  // ascending
    if (J(0) < -tol) {
      why = "inertia_com is not positive semidefinite (principal moment " + std::to_string(J(0)) + ")";
      return false;
    }
    if (J(0) + J(1) < J(2) - tol) {
      why = "inertia_com breaks the triangle inequality (J1 + J2 = " + std::to_string(J(0) + J(1)) +
            " < J3 = " + std::to_string(J(2)) + " kg m^2)";
      return false;
    }
    return true;
  }

  // All masses and inertias times s (the old Plant::Options::mass_scale): M, c, g, T, U
  // scale by s, kinematics unchanged.
  void scale_inertia(double s) {
    for (Body& b : bodies) {
      b.mass *= s;
      b.inertia_com *= s;
    }
  }

  // Merges a point mass m at point r (body frame) into body i (a rigidly carried payload).
  // Parallel-axis theorem on the sum of the two inertias about their common CoM.
  void add_point_mass(int i, double m, const Vec3& r) { add_rigid_body(i, m, r, Mat3::Zero()); }
  // The same for a rigid body of mass m, CoM r and inertia I_c about its CoM (body axes):
  // the two inertias about the common CoM add.
  void add_rigid_body(int i, double m, const Vec3& r, const Mat3& inertia_com) {
    if (i < 0 || i >= N || !(m > 0.0)) return;
    Body& b = bodies[static_cast<std::size_t>(i)];
    const double mt = b.mass + m;
    const Vec3 c = (b.mass * b.com + m * r) / mt;
    const Vec3 d1 = b.com - c, d2 = r - c;
    b.inertia_com += inertia_com + b.mass * (d1.squaredNorm() * Mat3::Identity() - d1 * d1.transpose()) +
                     m * (d2.squaredNorm() * Mat3::Identity() - d2 * d2.transpose());
    b.com = c;
    b.mass = mt;
  }

  // --- dynamics ------------------------------------------------------------------------------
  // Each call builds the evaluator (RigidBodyDynamics below: per-body inertia about the
  // joint origin, per-joint rotation coefficients) from the parameters as they are now; a
  // caller that evaluates many times on fixed parameters (the plant) keeps one evaluator.
  // tau = M(q) qdd + c(q, qd) + g(q)  (RNEA, RBDA Table 5.1)
  void inverse_dynamics(const Vec& q, const Vec& qd, const Vec& qdd, Vec& tau) const {
    RigidBodyDynamics<N>(*this).inverse_dynamics(q, qd, qdd, tau);
  }
  // c(q, qd) + g(q): RNEA at qdd = 0 (the C of RBDA ch. 6)
  void bias_torque(const Vec& q, const Vec& qd, Vec& b) const {
    RigidBodyDynamics<N>(*this).bias_torque(q, qd, b);
  }
  void gravity_torque(const Vec& q, Vec& g) const { RigidBodyDynamics<N>(*this).gravity_torque(q, g); }
  void coriolis_torque(const Vec& q, const Vec& qd, Vec& c) const {
    RigidBodyDynamics<N>(*this).coriolis_torque(q, qd, c);
  }
  void mass_matrix(const Vec& q, Mat& M) const { RigidBodyDynamics<N>(*this).mass_matrix(q, M); }
  // qdd = M^-1 (tau - c - g) by CRBA + Cholesky (RBDA §6.2). false if M is not positive
  // definite (cannot happen for a validated model; qdd is then left zero).
  bool forward_dynamics(const Vec& q, const Vec& qd, const Vec& tau, Vec& qdd) const {
    return RigidBodyDynamics<N>(*this).forward_dynamics(q, qd, tau, qdd);
  }
  // T = 1/2 sum_i v_i . I_i v_i (body spatial velocities) = 1/2 qd^T M qd
  double kinetic_energy(const Vec& q, const Vec& qd) const {
    return RigidBodyDynamics<N>(*this).kinetic_energy(q, qd);
  }
  // U = -sum_i m_i g . c_i, c_i the CoM in the root frame (zero at the root origin)
  double potential_energy(const Vec& q) const { return RigidBodyDynamics<N>(*this).potential_energy(q); }

 private:
  static bool fail(std::string* why, const std::string& m) {
    if (why != nullptr) *why = m;
    return false;
  }
};

namespace rbd_detail {
// Plain 3-vectors and row-major 3x3 matrices with every product written out: the
// recursions below are a few hundred of these per call, and at the SIL's -O2 GCC 12 left
// Eigen's fixed-size 3x3 products as out-of-line calls (perf: ~40 % of the scenario-10
// profile in the truth model, a quarter of that in Eigen call overhead).
struct V3 {
  double x = 0.0, y = 0.0, z = 0.0;
};
struct M3 {  // row-major: a[3 r + c]
  double a[9] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
};
inline V3 operator+(const V3& u, const V3& v) { return {u.x + v.x, u.y + v.y, u.z + v.z}; }
inline V3 operator-(const V3& u, const V3& v) { return {u.x - v.x, u.y - v.y, u.z - v.z}; }
inline V3 operator*(double s, const V3& v) { return {s * v.x, s * v.y, s * v.z}; }
inline V3& operator+=(V3& u, const V3& v) {
  u.x += v.x;
  u.y += v.y;
  u.z += v.z;
  return u;
}
inline double dot(const V3& u, const V3& v) { return u.x * v.x + u.y * v.y + u.z * v.z; }
inline V3 cross(const V3& u, const V3& v) {
  return {u.y * v.z - u.z * v.y, u.z * v.x - u.x * v.z, u.x * v.y - u.y * v.x};
}
// R v
inline V3 mul(const M3& R, const V3& v) {
  const double* a = R.a;
  return {a[0] * v.x + a[1] * v.y + a[2] * v.z, a[3] * v.x + a[4] * v.y + a[5] * v.z,
          a[6] * v.x + a[7] * v.y + a[8] * v.z};
}
// R^T v
inline V3 mul_t(const M3& R, const V3& v) {
  const double* a = R.a;
  return {a[0] * v.x + a[3] * v.y + a[6] * v.z, a[1] * v.x + a[4] * v.y + a[7] * v.z,
          a[2] * v.x + a[5] * v.y + a[8] * v.z};
}
// A B
inline M3 mul(const M3& A, const M3& B) {
  M3 C;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      C.a[3 * r + c] = A.a[3 * r] * B.a[c] + A.a[3 * r + 1] * B.a[3 + c] + A.a[3 * r + 2] * B.a[6 + c];
    }
  }
  return C;
}
inline V3 from(const Eigen::Vector3d& v) { return {v(0), v(1), v(2)}; }
inline M3 from(const Eigen::Matrix3d& m) {
  M3 r;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r.a[3 * i + j] = m(i, j);
  }
  return r;
}
}  // namespace rbd_detail

// The evaluator of a RigidBodyModel: the same recursions (RBDA Tables 5.1, 6.2), with what
// does not depend on the state computed once at construction:
//   body:  m, h = m c, I_o = I_c + m (|c|^2 1 - c c^T)            (parallel axes)
//   joint: the origin rotation times the joint rotation,
//          O Rot(a, q) = O a a^T + cos q (O - O a a^T) + sin q O [a]x
//          (Rodrigues, Rot(a, q) = cos q 1 + sin q [a]x + (1 - cos q) a a^T), so a revolute
//          joint costs one sin/cos pair and 18 multiply-adds.
// Built from the parameters at construction; it does not see later changes of the model
// (the plant rebuilds it whenever its truth or payload changes). No heap.
template <int N>
class RigidBodyDynamics {
 public:
  using Vec = Eigen::Matrix<double, N, 1>;
  using Mat = Eigen::Matrix<double, N, N>;

  RigidBodyDynamics() : RigidBodyDynamics(RigidBodyModel<N>()) {}
  explicit RigidBodyDynamics(const RigidBodyModel<N>& m) {
    using rbd_detail::from;
    for (int i = 0; i < N; ++i) {
      const auto s = static_cast<std::size_t>(i);
      const auto& b = m.bodies[s];
      const auto& j = m.joints[s];
      Body& B = body_[s];
      B.m = b.mass;
      B.h = from(Eigen::Vector3d(b.mass * b.com));
      const Eigen::Matrix3d Io =
          b.inertia_com + b.mass * (b.com.squaredNorm() * Eigen::Matrix3d::Identity() - b.com * b.com.transpose());
      B.Io = from(Io);
      B.com = from(b.com);
      Joint& J = joint_[s];
      J.revolute = j.type == JointType::kRevolute;
      J.axis = from(j.axis);
      J.origin_p = from(j.origin_p);
      J.O = from(j.origin_R);
      const Eigen::Matrix3d aat = j.axis * j.axis.transpose();
      Eigen::Matrix3d A;
      A << 0.0, -j.axis(2), j.axis(1), j.axis(2), 0.0, -j.axis(0), -j.axis(1), j.axis(0), 0.0;
      J.c0 = from(Eigen::Matrix3d(j.origin_R * aat));
      J.c_cos = from(Eigen::Matrix3d(j.origin_R - j.origin_R * aat));
      J.c_sin = from(Eigen::Matrix3d(j.origin_R * A));
      J.Oa = from(Eigen::Vector3d(j.origin_R * j.axis));
    }
    gravity_ = rbd_detail::from(m.gravity);
  }

  // The RNEA terms are one recursion with parts switched off (rnea_at): tau = M qdd + C + g,
  // b = C + g (qdd = 0), g (qd = qdd = 0), C (gravity off, qdd = 0).
  void inverse_dynamics(const Vec& q, const Vec& qd, const Vec& qdd, Vec& tau) const {
    rnea_at(q, &qd, &qdd, true, tau);
  }
  void bias_torque(const Vec& q, const Vec& qd, Vec& b) const { rnea_at(q, &qd, nullptr, true, b); }
  void gravity_torque(const Vec& q, Vec& g) const { rnea_at(q, nullptr, nullptr, true, g); }
  void coriolis_torque(const Vec& q, const Vec& qd, Vec& c) const { rnea_at(q, &qd, nullptr, false, c); }
  void mass_matrix(const Vec& q, Mat& M) const {
    Kin k;
    kinematics(q, k);
    crba(k, M);
  }
  // H qdd = tau - C (RBDA §6.2): C by RNEA at qdd = 0, H by CRBA, H = L L^T by Cholesky.
  bool forward_dynamics(const Vec& q, const Vec& qd, const Vec& tau, Vec& qdd) const {
    Kin k;
    kinematics(q, k);
    Vec b;
    rnea(k, &qd, nullptr, true, b);
    Mat M;
    crba(k, M);
    // In-place Cholesky of the lower triangle (M = L L^T), then L y = tau - b, L^T qdd = y.
    for (int j = 0; j < N; ++j) {
      double d = M(j, j);
      for (int p = 0; p < j; ++p) d -= M(j, p) * M(j, p);
      if (!(d > 0.0)) {
        qdd.setZero();
        return false;
      }
      const double l = std::sqrt(d);
      M(j, j) = l;
      for (int r = j + 1; r < N; ++r) {
        double x = M(r, j);
        for (int p = 0; p < j; ++p) x -= M(r, p) * M(j, p);
        M(r, j) = x / l;
      }
    }
    Vec y = tau - b;
    for (int r = 0; r < N; ++r) {
      double x = y(r);
      for (int p = 0; p < r; ++p) x -= M(r, p) * y(p);
      y(r) = x / M(r, r);
    }
    for (int r = N - 1; r >= 0; --r) {
      double x = y(r);
      for (int p = r + 1; p < N; ++p) x -= M(p, r) * qdd(p);
      qdd(r) = x / M(r, r);
    }
    return true;
  }
  double kinetic_energy(const Vec& q, const Vec& qd) const {
    using namespace rbd_detail;
    Kin k;
    kinematics(q, k);
    double e = 0.0;
    V3 w, v;
    for (int i = 0; i < N; ++i) {
      const auto s = static_cast<std::size_t>(i);
      const Joint& j = joint_[s];
      const Body& b = body_[s];
      const V3 vp = v + cross(w, k.p[s]);
      w = mul_t(k.R[s], w);
      v = mul_t(k.R[s], vp);
      if (j.revolute) {
        w += qd(i) * j.axis;
      } else {
        v += qd(i) * j.axis;
      }
      e += 0.5 * (dot(w, mul(b.Io, w) + cross(b.h, v)) + dot(v, b.m * v - cross(b.h, w)));
    }
    return e;
  }
  double potential_energy(const Vec& q) const {
    using namespace rbd_detail;
    Kin k;
    kinematics(q, k);
    M3 R;
    R.a[0] = R.a[4] = R.a[8] = 1.0;
    V3 p;
    double e = 0.0;
    for (int i = 0; i < N; ++i) {
      const auto s = static_cast<std::size_t>(i);
      p += mul(R, k.p[s]);
      R = mul(R, k.R[s]);
      e -= body_[s].m * dot(gravity_, p + mul(R, body_[s].com));
    }
    return e;
  }

 private:
  using V3 = rbd_detail::V3;
  using M3 = rbd_detail::M3;
  struct Body {
    double m = 0.0;
    V3 h, com;
    M3 Io;
  };
  struct Joint {
    bool revolute = true;
    V3 axis, origin_p, Oa;
    M3 O, c0, c_cos, c_sin;
  };
  // Body i in its parent: x_parent = R[i] x_i + p[i].
  struct Kin {
    std::array<M3, N> R;
    std::array<V3, N> p;
  };

  void kinematics(const Vec& q, Kin& k) const {
    for (int i = 0; i < N; ++i) {
      const auto s = static_cast<std::size_t>(i);
      const Joint& j = joint_[s];
      if (j.revolute) {
        const double sn = std::sin(q(i)), cs = std::cos(q(i));
        for (int e = 0; e < 9; ++e) k.R[s].a[e] = j.c0.a[e] + cs * j.c_cos.a[e] + sn * j.c_sin.a[e];
        k.p[s] = j.origin_p;
      } else {
        k.R[s] = j.O;
        k.p[s] = j.origin_p + q(i) * j.Oa;
      }
    }
  }

  // The kinematics of q, then rnea on them.
  void rnea_at(const Vec& q, const Vec* qd, const Vec* qdd, bool with_gravity, Vec& tau) const {
    Kin k;
    kinematics(q, k);
    rnea(k, qd, qdd, with_gravity, tau);
  }

  // RNEA (RBDA Table 5.1) in body coordinates; qd / qdd == nullptr mean 0; with_gravity:
  // base acceleration a_0 = [0; -g] (RBDA §5.3).
  void rnea(const Kin& k, const Vec* qd, const Vec* qdd, bool with_gravity, Vec& tau) const {
    using namespace rbd_detail;
    std::array<V3, N> fn, ff;  // spatial force on body i (angular n, linear f)
    V3 w, v, dw;
    V3 a = with_gravity ? V3{-gravity_.x, -gravity_.y, -gravity_.z} : V3{};
    for (int i = 0; i < N; ++i) {
      const auto s = static_cast<std::size_t>(i);
      const Joint& j = joint_[s];
      const Body& b = body_[s];
      const M3& R = k.R[s];
      // X_i v_parent, X_i a_parent (motion transform)
      const V3 vp = v + cross(w, k.p[s]);
      const V3 ap = a + cross(dw, k.p[s]);
      w = mul_t(R, w);
      v = mul_t(R, vp);
      dw = mul_t(R, dw);
      a = mul_t(R, ap);
      const double qdi = qd != nullptr ? (*qd)(i) : 0.0;
      const double qddi = qdd != nullptr ? (*qdd)(i) : 0.0;
      const V3 sq = qdi * j.axis;
      // a_i = X a_parent + S qdd_i + v_i x S qd_i  (RBDA Table 5.1; v_i x S qd_i = (X v_p) x S qd_i
      // since S qd_i x S qd_i = 0): crm([w; v]) [s_w; s_v] = [w x s_w; v x s_w + w x s_v]
      if (j.revolute) {
        dw += cross(w, sq) + qddi * j.axis;
        a += cross(v, sq);
        w += sq;
      } else {
        a += cross(w, sq) + qddi * j.axis;
        v += sq;
      }
      // f_i = I_i a_i + v_i x* I_i v_i  (RBDA Table 5.1); crf([w; v]) [L; P] = [w x L + v x P; w x P]
      const V3 L = mul(b.Io, w) + cross(b.h, v);
      const V3 P = b.m * v - cross(b.h, w);
      fn[s] = mul(b.Io, dw) + cross(b.h, a) + cross(w, L) + cross(v, P);
      ff[s] = b.m * a - cross(b.h, dw) + cross(w, P);
    }
    // tau_i = S_i^T f_i; f_parent += X_i^* f_i  (RBDA Table 5.1 backward pass)
    for (int i = N - 1; i >= 0; --i) {
      const auto s = static_cast<std::size_t>(i);
      const Joint& j = joint_[s];
      tau(i) = j.revolute ? dot(j.axis, fn[s]) : dot(j.axis, ff[s]);
      if (i > 0) {
        const V3 f = mul(k.R[s], ff[s]);
        ff[s - 1] += f;
        fn[s - 1] += mul(k.R[s], fn[s]) + cross(k.p[s], f);
      }
    }
  }

  // CRBA (RBDA Table 6.2). Composite inertia (m, h, I_o) of bodies i..N-1 in body i
  // coordinates; moved to the parent by the congruence X^T I X written out for a rigid-body
  // inertia (parallel axes in the parent frame): m' = m, h1 = R h, h' = h1 + m p,
  //   I_o' = R I_o R^T - [p]x [h']x - [h1]x [p]x
  //        = R I_o R^T + (p.h' + p.h1) 1 - h' p^T - p h1^T     ([a]x [b]x = b a^T - (a.b) 1).
  void crba(const Kin& k, Mat& M) const {
    using namespace rbd_detail;
    std::array<double, N> mc;
    std::array<V3, N> hc;
    std::array<M3, N> Ic;
    for (int i = 0; i < N; ++i) {
      const auto s = static_cast<std::size_t>(i);
      mc[s] = body_[s].m;
      hc[s] = body_[s].h;
      Ic[s] = body_[s].Io;
    }
    for (int i = N - 1; i > 0; --i) {
      const auto s = static_cast<std::size_t>(i);
      const M3& R = k.R[s];
      const V3& p = k.p[s];
      const V3 h1 = mul(R, hc[s]);
      const V3 h2 = h1 + mc[s] * p;
      const M3 RI = mul(R, Ic[s]);
      const double d = dot(p, h2) + dot(p, h1);
      const double pv[3] = {p.x, p.y, p.z}, h1v[3] = {h1.x, h1.y, h1.z}, h2v[3] = {h2.x, h2.y, h2.z};
      M3& Ip = Ic[s - 1];
      for (int r = 0; r < 3; ++r) {
        for (int c = r; c < 3; ++c) {  // symmetric: upper triangle, mirrored
          double x = RI.a[3 * r] * R.a[3 * c] + RI.a[3 * r + 1] * R.a[3 * c + 1] + RI.a[3 * r + 2] * R.a[3 * c + 2];
          x += (r == c ? d : 0.0) - h2v[r] * pv[c] - pv[r] * h1v[c];
          Ip.a[3 * r + c] += x;
          if (c != r) Ip.a[3 * c + r] += x;
        }
      }
      hc[s - 1] += h2;
      mc[s - 1] += mc[s];
    }
    for (int i = 0; i < N; ++i) {
      const auto s = static_cast<std::size_t>(i);
      const Joint& ji = joint_[s];
      // F = I^c_i S_i: revolute [I_o a; a x h], prismatic [h x a; m a]
      V3 Fn, Ff;
      if (ji.revolute) {
        Fn = mul(Ic[s], ji.axis);
        Ff = cross(ji.axis, hc[s]);
      } else {
        Fn = cross(hc[s], ji.axis);
        Ff = mc[s] * ji.axis;
      }
      M(i, i) = ji.revolute ? dot(ji.axis, Fn) : dot(ji.axis, Ff);
      for (int jj = i; jj > 0; --jj) {
        const auto t = static_cast<std::size_t>(jj);
        const V3 f = mul(k.R[t], Ff);
        Fn = mul(k.R[t], Fn) + cross(k.p[t], f);
        Ff = f;
        const Joint& jp = joint_[t - 1];
        const double mij = jp.revolute ? dot(jp.axis, Fn) : dot(jp.axis, Ff);
        M(i, jj - 1) = mij;
        M(jj - 1, i) = mij;
      }
    }
  }

  std::array<Body, N> body_{};
  std::array<Joint, N> joint_{};
  V3 gravity_;
};

// Applies the errors to `model` (the nominal), in place. Returns false (model untouched)
// with the link and the reason on an invalid explicit error, a bad sigma, or a seed whose
// draws keep failing (more than kMaxRedraws rejections on one link: the sigma is far too
// large for that body). *redraws (may be null) receives the number of rejected draws.
template <int N>
bool apply_inertial_errors(const InertialErrors<N>& e, RigidBodyModel<N>& model, std::string* why,
                           int* redraws = nullptr) {
  using Model = RigidBodyModel<N>;
  using Mat3 = Eigen::Matrix3d;
  using Vec3 = Eigen::Vector3d;
  constexpr int kMaxRedraws = 1000;
  auto fail = [why](const std::string& m) {
    if (why != nullptr) *why = m;
    return false;
  };
  for (const double s : {e.sigma_mass_rel, e.sigma_com_m, e.sigma_inertia_rel}) {
    if (!(std::isfinite(s) && s >= 0.0)) return fail("truth sigmas must be finite and >= 0");
  }
  if (redraws != nullptr) *redraws = 0;
  if (!e.any()) return true;  // no error: the model stays bit-identical
  const bool draw = e.sigma_mass_rel > 0.0 || e.sigma_com_m > 0.0 || e.sigma_inertia_rel > 0.0;
  std::mt19937_64 rng(e.seed);
  std::normal_distribution<double> unit(0.0, 1.0);
  Model out = model;
  int rejected = 0;
  for (int i = 0; i < N; ++i) {
    const auto s = static_cast<std::size_t>(i);
    const BodyError& x = e.body[s];
    const typename Model::Body& nominal = model.bodies[s];
    const std::string where = "truth link " + std::to_string(i) + ": ";
    if (!std::isfinite(x.mass_rel)) return fail(where + "mass_rel must be finite");
    for (int k = 0; k < 3; ++k) {
      if (!std::isfinite(x.com_offset_m[static_cast<std::size_t>(k)]) ||
          !std::isfinite(x.inertia_rel[static_cast<std::size_t>(k)])) {
        return fail(where + "com_offset_m and inertia_rel must be finite");
      }
    }
    const Eigen::SelfAdjointEigenSolver<Mat3> es(nominal.inertia_com);
    for (int attempt = 0;; ++attempt) {
      double dm = x.mass_rel;
      Vec3 dc(x.com_offset_m[0], x.com_offset_m[1], x.com_offset_m[2]);
      Vec3 dI(x.inertia_rel[0], x.inertia_rel[1], x.inertia_rel[2]);
      if (draw) {  // the draw order is part of the contract (same seed -> same truth)
        dm += e.sigma_mass_rel * unit(rng);
        for (int k = 0; k < 3; ++k) dc(k) += e.sigma_com_m * unit(rng);
        for (int k = 0; k < 3; ++k) dI(k) += e.sigma_inertia_rel * unit(rng);
      }
      typename Model::Body b;
      b.mass = nominal.mass * (1.0 + dm);
      b.com = nominal.com + dc;
      if (dI.isZero(0.0)) {
        b.inertia_com = nominal.inertia_com;  // bit-exact: no eigen round trip
      } else {
        const Vec3 J = es.eigenvalues().cwiseProduct(Vec3::Ones() + dI);
        b.inertia_com = es.eigenvectors() * J.asDiagonal() * es.eigenvectors().transpose();
        b.inertia_com = 0.5 * (b.inertia_com + b.inertia_com.transpose());
      }
      std::string w;
      if (Model::body_valid(b, w)) {
        out.bodies[s] = b;
        break;
      }
      if (!draw) return fail(where + "the explicit error gives an invalid body: " + w);
      ++rejected;
      if (attempt >= kMaxRedraws) {
        return fail(where + "no valid body in " + std::to_string(kMaxRedraws) +
                    " draws (sigma too large for this link): " + w);
      }
    }
  }
  model = out;
  if (redraws != nullptr) *redraws = rejected;
  return true;
}

}  // namespace momenta::sil
