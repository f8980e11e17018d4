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
// flops and both passes are simple 3-vector code; the benchmark
// (tests/sil_plant/sil_plant_bench.cpp) reports the cost per call next to the generated
// forward dynamics. Energies: T = 1/2 sum v_i . I_i v_i,
// U = -sum m_i g . c_i (root frame).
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
  void add_point_mass(int i, double m, const Vec3& r) {
    if (i < 0 || i >= N || !(m > 0.0)) return;
    Body& b = bodies[static_cast<std::size_t>(i)];
    const double mt = b.mass + m;
    const Vec3 c = (b.mass * b.com + m * r) / mt;
    const Vec3 d1 = b.com - c, d2 = r - c;
    b.inertia_com += b.mass * (d1.squaredNorm() * Mat3::Identity() - d1 * d1.transpose()) +
                     m * (d2.squaredNorm() * Mat3::Identity() - d2 * d2.transpose());
    b.com = c;
    b.mass = mt;
  }

  // --- dynamics ------------------------------------------------------------------------------
  // tau = M(q) qdd + c(q, qd) + g(q)  (RNEA, RBDA Table 5.1)
  void inverse_dynamics(const Vec& q, const Vec& qd, const Vec& qdd, Vec& tau) const {
    Kin k;
    kinematics(q, k);
    rnea(k, qd, &qdd, true, tau);
  }
  // c(q, qd) + g(q): RNEA at qdd = 0 (the C of RBDA ch. 6)
  void bias_torque(const Vec& q, const Vec& qd, Vec& b) const {
    Kin k;
    kinematics(q, k);
    rnea(k, qd, nullptr, true, b);
  }
  void gravity_torque(const Vec& q, Vec& g) const {
    Kin k;
    kinematics(q, k);
    rnea(k, Vec::Zero(), nullptr, true, g);
  }
  void coriolis_torque(const Vec& q, const Vec& qd, Vec& c) const {
    Kin k;
    kinematics(q, k);
    rnea(k, qd, nullptr, false, c);
  }
  void mass_matrix(const Vec& q, Mat& M) const {
    Kin k;
    kinematics(q, k);
    crba(k, M);
  }
  // qdd = M^-1 (tau - c - g) by CRBA + Cholesky (RBDA §6.2). false if M is not positive
  // definite (cannot happen for a validated model; qdd is then left zero).
  bool forward_dynamics(const Vec& q, const Vec& qd, const Vec& tau, Vec& qdd) const {
    Kin k;
    kinematics(q, k);
    Vec b;
    rnea(k, qd, nullptr, true, b);
    Mat M;
    crba(k, M);
    const Eigen::LLT<Mat> llt(M);
    if (llt.info() != Eigen::Success) {
      qdd.setZero();
      return false;
    }
    qdd = llt.solve(tau - b);
    return true;
  }
  // T = 1/2 sum_i v_i . I_i v_i (body spatial velocities) = 1/2 qd^T M qd
  double kinetic_energy(const Vec& q, const Vec& qd) const {
    Kin k;
    kinematics(q, k);
    double e = 0.0;
    Vec3 w = Vec3::Zero(), v = Vec3::Zero();
    for (int i = 0; i < N; ++i) {
      const auto s = static_cast<std::size_t>(i);
      const Joint& j = joints[s];
      const Body& b = bodies[s];
      const Vec3 vp = v + w.cross(k.p[s]);
      w = k.R[s].transpose() * w;
      v = k.R[s].transpose() * vp;
      if (j.type == JointType::kRevolute) {
        w += j.axis * qd(i);
      } else {
        v += j.axis * qd(i);
      }
      const Vec3 h = b.mass * b.com;
      const Mat3 Io = inertia_about_origin(b);
      e += 0.5 * (w.dot(Io * w + h.cross(v)) + v.dot(b.mass * v - h.cross(w)));
    }
    return e;
  }
  // U = -sum_i m_i g . c_i, c_i the CoM in the root frame (zero at the root origin)
  double potential_energy(const Vec& q) const {
    Kin k;
    kinematics(q, k);
    Mat3 R = Mat3::Identity();
    Vec3 p = Vec3::Zero();
    double e = 0.0;
    for (int i = 0; i < N; ++i) {
      const auto s = static_cast<std::size_t>(i);
      p += R * k.p[s];
      R = R * k.R[s];
      const Body& b = bodies[s];
      e -= b.mass * gravity.dot(p + R * b.com);
    }
    return e;
  }

 private:
  // Body i in its parent: x_parent = R[i] x_i + p[i].
  struct Kin {
    std::array<Mat3, N> R;
    std::array<Vec3, N> p;
  };

  static bool fail(std::string* why, const std::string& m) {
    if (why != nullptr) *why = m;
    return false;
  }
  static Mat3 skew(const Vec3& a) {
    Mat3 S;
    S << 0.0, -a(2), a(1), a(2), 0.0, -a(0), -a(1), a(0), 0.0;
    return S;
  }
  // I_o = I_c - m [c]x [c]x = I_c + m (|c|^2 1 - c c^T)   (parallel axes)
  static Mat3 inertia_about_origin(const Body& b) {
    return b.inertia_com + b.mass * (b.com.squaredNorm() * Mat3::Identity() - b.com * b.com.transpose());
  }

  void kinematics(const Vec& q, Kin& k) const {
    for (int i = 0; i < N; ++i) {
      const auto s = static_cast<std::size_t>(i);
      const Joint& j = joints[s];
      if (j.type == JointType::kRevolute) {
        // Rodrigues: Rot(a, q) = 1 + sin q [a]x + (1 - cos q) [a]x^2  (x_parent = Rot x_child)
        const double sn = std::sin(q(i)), cs = std::cos(q(i));
        const Mat3 A = skew(j.axis);
        k.R[s] = j.origin_R * (Mat3::Identity() + sn * A + (1.0 - cs) * (A * A));
        k.p[s] = j.origin_p;
      } else {
        k.R[s] = j.origin_R;
        k.p[s] = j.origin_p + j.origin_R * (j.axis * q(i));
      }
    }
  }

  // RNEA (RBDA Table 5.1) in body coordinates; qdd == nullptr means qdd = 0; with_gravity:
  // base acceleration a_0 = [0; -g] (RBDA §5.3).
  void rnea(const Kin& k, const Vec& qd, const Vec* qdd, bool with_gravity, Vec& tau) const {
    std::array<Vec3, N> fn, ff;  // spatial force on body i (angular n, linear f)
    Vec3 w = Vec3::Zero(), v = Vec3::Zero(), dw = Vec3::Zero();
    Vec3 a = with_gravity ? Vec3(-gravity) : Vec3(Vec3::Zero());
    for (int i = 0; i < N; ++i) {
      const auto s = static_cast<std::size_t>(i);
      const Joint& j = joints[s];
      const Body& b = bodies[s];
      const Mat3 Rt = k.R[s].transpose();
      // X_i v_parent, X_i a_parent (motion transform)
      const Vec3 vp = v + w.cross(k.p[s]);
      const Vec3 ap = a + dw.cross(k.p[s]);
      w = Rt * w;
      v = Rt * vp;
      dw = Rt * dw;
      a = Rt * ap;
      const Vec3 sq = j.axis * qd(i);
      const double qddi = qdd != nullptr ? (*qdd)(i) : 0.0;
      // a_i = X a_parent + S qdd_i + v_i x S qd_i  (RBDA Table 5.1; v_i x S qd_i = (X v_p) x S qd_i
      // since S qd_i x S qd_i = 0): crm([w; v]) [s_w; s_v] = [w x s_w; v x s_w + w x s_v]
      if (j.type == JointType::kRevolute) {
        dw += w.cross(sq) + j.axis * qddi;
        a += v.cross(sq);
        w += sq;
      } else {
        a += w.cross(sq) + j.axis * qddi;
        v += sq;
      }
      // f_i = I_i a_i + v_i x* I_i v_i  (RBDA Table 5.1); crf([w; v]) [L; P] = [w x L + v x P; w x P]
      const Vec3 h = b.mass * b.com;
      const Mat3 Io = inertia_about_origin(b);
      const Vec3 L = Io * w + h.cross(v);
      const Vec3 P = b.mass * v - h.cross(w);
      fn[s] = Io * dw + h.cross(a) + w.cross(L) + v.cross(P);
      ff[s] = b.mass * a - h.cross(dw) + w.cross(P);
    }
    // tau_i = S_i^T f_i; f_parent += X_i^* f_i  (RBDA Table 5.1 backward pass)
    for (int i = N - 1; i >= 0; --i) {
      const auto s = static_cast<std::size_t>(i);
      const Joint& j = joints[s];
      tau(i) = j.type == JointType::kRevolute ? j.axis.dot(fn[s]) : j.axis.dot(ff[s]);
      if (i > 0) {
        const Vec3 f = k.R[s] * ff[s];
        ff[s - 1] += f;
        fn[s - 1] += k.R[s] * fn[s] + k.p[s].cross(f);
      }
    }
  }

  // CRBA (RBDA Table 6.2). Composite inertia (m, h, I_o) of bodies i..N-1 in body i
  // coordinates; moved to the parent by the congruence X^T I X written out for a rigid-body
  // inertia (parallel axes in the parent frame): m' = m, h1 = R h, h' = h1 + m p,
  //   I_o' = R I_o R^T - [p]x [h']x - [h1]x [p]x.
  void crba(const Kin& k, Mat& M) const {
    std::array<double, N> mc;
    std::array<Vec3, N> hc;
    std::array<Mat3, N> Ic;
    for (int i = 0; i < N; ++i) {
      const auto s = static_cast<std::size_t>(i);
      mc[s] = bodies[s].mass;
      hc[s] = bodies[s].mass * bodies[s].com;
      Ic[s] = inertia_about_origin(bodies[s]);
    }
    for (int i = N - 1; i > 0; --i) {
      const auto s = static_cast<std::size_t>(i);
      const Mat3& R = k.R[s];
      const Vec3& p = k.p[s];
      const Vec3 h1 = R * hc[s];
      const Vec3 h2 = h1 + mc[s] * p;
      const Mat3 P = skew(p);
      Ic[s - 1] += R * Ic[s] * R.transpose() - P * skew(h2) - skew(h1) * P;
      hc[s - 1] += h2;
      mc[s - 1] += mc[s];
    }
    for (int i = 0; i < N; ++i) {
      const auto s = static_cast<std::size_t>(i);
      const Joint& ji = joints[s];
      // F = I^c_i S_i: revolute [I_o a; a x h], prismatic [h x a; m a]
      Vec3 Fn, Ff;
      if (ji.type == JointType::kRevolute) {
        Fn = Ic[s] * ji.axis;
        Ff = ji.axis.cross(hc[s]);
      } else {
        Fn = hc[s].cross(ji.axis);
        Ff = mc[s] * ji.axis;
      }
      M(i, i) = ji.type == JointType::kRevolute ? ji.axis.dot(Fn) : ji.axis.dot(Ff);
      for (int jj = i; jj > 0; --jj) {
        const auto t = static_cast<std::size_t>(jj);
        const Vec3 f = k.R[t] * Ff;
        Fn = k.R[t] * Fn + k.p[t].cross(f);
        Ff = f;
        const Joint& jp = joints[t - 1];
        const double mij = jp.type == JointType::kRevolute ? jp.axis.dot(Fn) : jp.axis.dot(Ff);
        M(i, jj - 1) = mij;
        M(jj - 1, i) = mij;
      }
    }
  }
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
