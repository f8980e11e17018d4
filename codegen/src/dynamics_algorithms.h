// codegen: rigid-body algorithms for a serial chain, written once over a generic scalar T.
//
// T is `sym::Sym` when generating code (every operation becomes a node of the expression
// graph, constants fold away) and `double` when the generator checks itself numerically.
// The numbers of the robot (joint origins, axes, inertias) enter as double constants, so
// for a specific robot everything that does not depend on q, qd, qdd folds at generation.
//
// Conventions (codegen/src/chain.h): body i's frame is the frame of joint i's child link;
//   T_i = T_{i-1} * origin_i * Motion_i(q_i),  revolute: rotation about axis a_i by q_i,
//   prismatic: translation a_i q_i. Quantities with suffix _b are in the body frame.
// Spatial inertia of a body about its own origin: mass m, first moment h = m c,
// rotational inertia I_o = I_c - m [c]x[c]x (parallel-axis theorem).
#pragma once

#include <Eigen/Dense>

#include <array>
#include <cmath>
#include <utility>
#include <vector>

#include "chain.h"

namespace momenta::codegen {

template <class T>
struct Vec3 {
  T x[3];
  Vec3() : x{T(0.0), T(0.0), T(0.0)} {}
  Vec3(T a, T b, T c) : x{a, b, c} {}
  T& operator[](int i) { return x[i]; }
  const T& operator[](int i) const { return x[i]; }
};

template <class T>
struct Mat3 {
  T m[3][3];
  Mat3() {
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) m[i][j] = T(i == j ? 1.0 : 0.0);
  }
  T& operator()(int i, int j) { return m[i][j]; }
  const T& operator()(int i, int j) const { return m[i][j]; }
};

template <class T> Vec3<T> operator+(const Vec3<T>& a, const Vec3<T>& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
template <class T> Vec3<T> operator-(const Vec3<T>& a, const Vec3<T>& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
template <class T> Vec3<T> operator*(const T& s, const Vec3<T>& a) { return {s * a[0], s * a[1], s * a[2]}; }
template <class T> T dot(const Vec3<T>& a, const Vec3<T>& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
template <class T> Vec3<T> cross(const Vec3<T>& a, const Vec3<T>& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
template <class T> Vec3<T> operator*(const Mat3<T>& A, const Vec3<T>& v) {
  Vec3<T> r;
  for (int i = 0; i < 3; ++i) r[i] = A(i, 0) * v[0] + A(i, 1) * v[1] + A(i, 2) * v[2];
  return r;
}
template <class T> Vec3<T> transpose_times(const Mat3<T>& A, const Vec3<T>& v) {
  Vec3<T> r;
  for (int i = 0; i < 3; ++i) r[i] = A(0, i) * v[0] + A(1, i) * v[1] + A(2, i) * v[2];
  return r;
}
template <class T> Mat3<T> operator*(const Mat3<T>& A, const Mat3<T>& B) {
  Mat3<T> C;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) C(i, j) = A(i, 0) * B(0, j) + A(i, 1) * B(1, j) + A(i, 2) * B(2, j);
  return C;
}
template <class T> Mat3<T> transpose(const Mat3<T>& A) {
  Mat3<T> C;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) C(i, j) = A(j, i);
  return C;
}
template <class T> Mat3<T> constant_matrix(const Eigen::Matrix3d& M) {
  Mat3<T> C;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) C(i, j) = T(M(i, j));
  return C;
}
template <class T> Vec3<T> constant_vector(const Eigen::Vector3d& v) { return {T(v[0]), T(v[1]), T(v[2])}; }

// A body's spatial inertia about its own origin (see file comment).
template <class T>
struct SpatialInertia {
  T mass;
  Vec3<T> h;     // first moment m c
  Mat3<T> I_o;   // rotational inertia about the origin
};

// The same in numbers: a body's (or a part's) ten inertial parameters about its origin.
struct InertiaParameters {
  double mass = 0.0;
  Eigen::Vector3d h = Eigen::Vector3d::Zero();
  Eigen::Matrix3d I_o = Eigen::Matrix3d::Zero();
};

inline InertiaParameters physical_parameters(const BodyInertia& b) {
  const Eigen::Vector3d& c = b.com;
  // I_o = I_c - m [c]x [c]x = I_c + m (c.c E - c c^T)
  return {b.mass, b.mass * c, b.inertia_com + b.mass * (c.dot(c) * Eigen::Matrix3d::Identity() - c * c.transpose())};
}

template <class T>
SpatialInertia<T> constant_inertia(const InertiaParameters& p) {
  return {T(p.mass), constant_vector<T>(p.h), constant_matrix<T>(p.I_o)};
}

// Parameters given in a child frame (rotation R, origin d in the parent frame) as parameters
// about the parent's origin in parent coordinates (the step ChainAlgorithms::add_to_parent
// takes symbolically): h' = R h + m d, I' = R I R^T - ([Rh]x[d]x + [d]x[Rh]x) - m [d]x[d]x,
// [a]x[b]x = b a^T - (a.b) E.
inline InertiaParameters parameters_in_parent(const InertiaParameters& c, const Eigen::Matrix3d& R, const Eigen::Vector3d& d) {
  const Eigen::Matrix3d E = Eigen::Matrix3d::Identity();
  const Eigen::Vector3d Rh = R * c.h;
  const auto cross_cross = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) -> Eigen::Matrix3d {
    return b * a.transpose() - a.dot(b) * E;
  };
  InertiaParameters p;
  p.mass = c.mass;
  p.h = Rh + c.mass * d;
  p.I_o = R * c.I_o * R.transpose() - (cross_cross(Rh, d) + cross_cross(d, Rh)) - c.mass * cross_cross(d, d);
  return p;
}

// The coordinate axis a revolute joint turns about (axis = +-e_k exactly), or -1.
inline int coordinate_axis(const Eigen::Vector3d& a) {
  for (int k = 0; k < 3; ++k)
    if (std::fabs(a[k]) == 1.0 && a[(k + 1) % 3] == 0.0 && a[(k + 2) % 3] == 0.0) return k;
  return -1;
}

// Regrouped inertial parameters (the base-parameter grouping of Khalil & Kleinfinger 1987 /
// Gautier & Khalil 1990, for revolute joints about a coordinate axis of their frame), which
// give the same joint-space dynamics with fewer non-zero parameters.
// A part P of body i that is symmetric about joint i's axis s = e_k through the origin --
// mass m with its centre on the axis (first moment h_k e_k) and rotational inertia
// A (E - s s^T) about the origin -- satisfies P S_i = (I_P s, s x h_P) = (0, 0) and
// R P R^T = P for every rotation R about s. So its kinetic energy 1/2 v_i' P v_i, with
// v_i = X_i v_i-1 + S_i qd_i, is 1/2 (X_i v_i-1)' P (X_i v_i-1), that of P fixed to body i-1
// in its pose at q_i = 0, and its potential energy (centre on the axis) does not depend on
// q_i either: moved to body i-1 (to the root when i = 0, where it is a constant), T(q, qd)
// and U(q) + const are unchanged, hence M, c, g, p = M qd and S^T qd = dT/dq. Taking P with
// body i's mass, its h_k and A = I_o(l, l) (l = k + 2 mod 3) leaves body i with m = 0,
// h_k = 0 and I_o(l, l) = 0; from the tip to the root, each body first receives its child's
// P. Every product by those zeros folds away in the generated code (and m = 0 makes the
// composite masses zero: m^c d terms vanish). The identity suites check the outputs against
// the physical parameters' KDL and closed forms; potential_energy keeps the physical ones.
inline std::vector<InertiaParameters> regrouped_parameters(const Chain& chain) {
  const int n = static_cast<int>(chain.joints.size());
  std::vector<InertiaParameters> p;
  for (const ChainJoint& j : chain.joints) p.push_back(physical_parameters(j.body));
  for (int i = n - 1; i >= 0; --i) {
    const ChainJoint& j = chain.joints[static_cast<std::size_t>(i)];
    const int k = coordinate_axis(j.axis);
    if (j.type != ChainJointType::kRevolute || k < 0) continue;
    InertiaParameters& b = p[static_cast<std::size_t>(i)];
    const int l = (k + 2) % 3, l2 = (k + 1) % 3;
    InertiaParameters moved;
    moved.mass = b.mass;
    moved.h[k] = b.h[k];
    moved.I_o(l, l) = b.I_o(l, l);
    moved.I_o(l2, l2) = b.I_o(l, l);
    b.mass = 0.0;
    b.h[k] = 0.0;
    b.I_o(l2, l2) -= b.I_o(l, l);
    b.I_o(l, l) = 0.0;
    if (i > 0) {
      const InertiaParameters up = parameters_in_parent(moved, j.origin.R, j.origin.p);
      InertiaParameters& parent = p[static_cast<std::size_t>(i - 1)];
      parent.mass += up.mass;
      parent.h += up.h;
      parent.I_o += up.I_o;
    }
  }
  return p;
}

// Which inertial parameters ChainAlgorithms computes with: the regrouped ones (the default:
// the same dynamics, fewer operations) or the bodies' own (for tests, and potential_energy).
enum class InertialParameters { kRegrouped, kPhysical };

// Rotation about a constant unit axis a by an angle with cosine c and sine s, built entry by
// entry as k0 + k1 c + k2 s with numeric k (Rodrigues: R = a a^T + (E - a a^T) c + [a]x s),
// so axis-aligned joints produce exact zeros and ones.
template <class T>
Mat3<T> axis_rotation(const Eigen::Vector3d& a, const T& c, const T& s) {
  Mat3<T> R;
  const double skew[3][3] = {{0, -a[2], a[1]}, {a[2], 0, -a[0]}, {-a[1], a[0], 0}};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const double k0 = a[i] * a[j];
      const double k1 = (i == j ? 1.0 : 0.0) - a[i] * a[j];
      const double k2 = skew[i][j];
      R(i, j) = T(k0) + T(k1) * c + T(k2) * s;
    }
  return R;
}

// The motion of one joint at a given q: child -> parent rotation R = R0 RJ and child
// origin d in parent coordinates. Transformations are applied in two steps (constant R0,
// structured RJ) because both are sparse for typical robots.
template <class T>
struct JointMotion {
  Mat3<T> R0, RJ;
  Vec3<T> d;
  // A revolute joint about a coordinate axis of its frame (axis = sigma e_k): k, sigma and
  // cos q, sin q (rotate_symmetric_about_axis); k = -1 otherwise.
  int k = -1;
  double sigma = 1.0;
  T c = T(1.0), s = T(0.0);
  Vec3<T> to_child(const Vec3<T>& v_parent) const { return transpose_times(RJ, transpose_times(R0, v_parent)); }
  Vec3<T> to_parent(const Vec3<T>& v_child) const { return R0 * (RJ * v_child); }
  Mat3<T> rotation() const { return R0 * RJ; }
};

template <class T>
class ChainAlgorithms {
 public:
  // q: joint positions as T (symbols or numbers); trig: sin/cos applied to q (by ADL).
  ChainAlgorithms(const Chain& chain, const std::vector<T>& q, InertialParameters parameters = InertialParameters::kRegrouped)
      : chain_(chain), n_(static_cast<int>(chain.joints.size())) {
    using std::cos;
    using std::sin;
    const std::vector<InertiaParameters> grouped = regrouped_parameters(chain);
    for (int i = 0; i < n_; ++i) {
      const ChainJoint& j = chain.joints[static_cast<std::size_t>(i)];
      JointMotion<T> m;
      m.R0 = constant_matrix<T>(j.origin.R);
      const Vec3<T> p0 = constant_vector<T>(j.origin.p);
      if (j.type == ChainJointType::kRevolute) {
        m.c = cos(q[static_cast<std::size_t>(i)]);
        m.s = sin(q[static_cast<std::size_t>(i)]);
        m.RJ = axis_rotation<T>(j.axis, m.c, m.s);
        m.d = p0;
        m.k = coordinate_axis(j.axis);
        if (m.k >= 0) m.sigma = j.axis[m.k];
      } else {
        m.RJ = Mat3<T>();
        m.d = p0 + m.R0 * (q[static_cast<std::size_t>(i)] * axis(i));
      }
      motion_.push_back(m);
      const InertiaParameters physical = physical_parameters(j.body);
      physical_.push_back(constant_inertia<T>(physical));
      inertia_.push_back(constant_inertia<T>(parameters == InertialParameters::kRegrouped ? grouped[static_cast<std::size_t>(i)] : physical));
    }
  }

  int dof() const { return n_; }
  bool revolute(int i) const { return chain_.joints[static_cast<std::size_t>(i)].type == ChainJointType::kRevolute; }
  Vec3<T> axis(int i) const { return constant_vector<T>(chain_.joints[static_cast<std::size_t>(i)].axis); }

  // World (root-frame) pose of every body.
  void forward_kinematics(std::vector<Mat3<T>>& R_world, std::vector<Vec3<T>>& o_world) const {
    R_world.assign(static_cast<std::size_t>(n_), Mat3<T>());
    o_world.assign(static_cast<std::size_t>(n_), Vec3<T>());
    Mat3<T> R_parent;  // root
    Vec3<T> o_parent;
    for (int i = 0; i < n_; ++i) {
      const JointMotion<T>& m = motion_[static_cast<std::size_t>(i)];
      o_world[static_cast<std::size_t>(i)] = o_parent + R_parent * m.d;
      R_world[static_cast<std::size_t>(i)] = (R_parent * m.R0) * m.RJ;
      R_parent = R_world[static_cast<std::size_t>(i)];
      o_parent = o_world[static_cast<std::size_t>(i)];
    }
  }

  // Geometric Jacobian (root frame, linear rows first) of the point r_b on body k.
  // Column j <= k: revolute [z_j x (p - o_j); z_j], prismatic [z_j; 0]; columns j > k: 0.
  std::vector<std::array<T, 6>> point_jacobian(int k, const Vec3<T>& r_b) const {
    std::vector<Mat3<T>> R;
    std::vector<Vec3<T>> o;
    forward_kinematics(R, o);
    std::vector<std::array<T, 6>> J(static_cast<std::size_t>(n_));
    for (auto& col : J) col.fill(T(0.0));
    if (k < 0) return J;
    const Vec3<T> p = o[static_cast<std::size_t>(k)] + R[static_cast<std::size_t>(k)] * r_b;
    for (int j = 0; j <= k; ++j) {
      const Vec3<T> z = R[static_cast<std::size_t>(j)] * axis(j);  // RJ leaves the axis fixed
      const Vec3<T> lin = revolute(j) ? cross(z, p - o[static_cast<std::size_t>(j)]) : z;
      for (int r = 0; r < 3; ++r) {
        J[static_cast<std::size_t>(j)][static_cast<std::size_t>(r)] = lin[r];
        J[static_cast<std::size_t>(j)][static_cast<std::size_t>(r + 3)] = revolute(j) ? z[r] : T(0.0);
      }
    }
    return J;
  }

  // Recursive Newton-Euler (Luh-Walker-Paul, body frames): tau = M qdd + c + g.
  // Gravity enters as an upward acceleration of the root (a_0 = -gravity).
  std::vector<T> inverse_dynamics(const std::vector<T>& qd, const std::vector<T>& qdd,
                                  const Eigen::Vector3d& gravity) const {
    std::vector<Vec3<T>> w(static_cast<std::size_t>(n_)), wd(static_cast<std::size_t>(n_)),
        a(static_cast<std::size_t>(n_));
    forward_pass(qd, qdd, -gravity, w, wd, a);
    return subtree_projection([&](std::size_t u) {
      const SpatialInertia<T>& I = inertia_[u];
      // Body wrench about its origin: f = m a + wd x h + w x (w x h),
      //                                n = I_o wd + w x (I_o w) + h x a
      const Vec3<T> f = I.mass * a[u] + cross(wd[u], I.h) + cross(w[u], cross(w[u], I.h));
      const Vec3<T> n = I.I_o * wd[u] + cross(w[u], I.I_o * w[u]) + cross(I.h, a[u]);
      return std::make_pair(f, n);
    });
  }

  // The backward pass RNEA and the generalised momentum share: a pair that moves like a wrench
  // (force or linear momentum F, moment or angular momentum N about the body origin, body
  // coordinates) summed over each body's subtree (add_child_subtree) and projected on the
  // joint: out_i = S_i' (F, N)^sub (revolute s . N, prismatic s . F). body_pair(u) gives
  // body u's own pair.
  template <class BodyPair>
  std::vector<T> subtree_projection(BodyPair body_pair) const {
    std::vector<T> out(static_cast<std::size_t>(n_), T(0.0));
    Vec3<T> F_child, N_child;  // the child subtree's pair, in child coordinates
    for (int i = n_ - 1; i >= 0; --i) {
      const std::size_t u = static_cast<std::size_t>(i);
      auto [F, N] = body_pair(u);
      if (i + 1 < n_) add_child_subtree(motion_[u + 1], F_child, N_child, F, N);
      out[u] = dot(axis(i), revolute(i) ? N : F);
      F_child = F;
      N_child = N;
    }
    return out;
  }

  // Composite-rigid-body algorithm: the joint-space inertia matrix (full, symmetric).
  std::vector<std::vector<T>> mass_matrix() const { return mass_matrix_from(composite_inertias()); }

  // Subtree (composite) inertia of every body about its origin, in its own frame:
  // comp_i = I_i + X_i+1^* comp_i+1 X_i+1 (add_to_parent).
  std::vector<SpatialInertia<T>> composite_inertias() const {
    std::vector<SpatialInertia<T>> comp = inertia_;
    for (int i = n_ - 1; i > 0; --i) add_to_parent(i, comp[static_cast<std::size_t>(i)], comp[static_cast<std::size_t>(i - 1)]);
    return comp;
  }

  // CRBA's columns from the composite inertias (composite_inertias()).
  std::vector<std::vector<T>> mass_matrix_from(const std::vector<SpatialInertia<T>>& comp) const {
    std::vector<std::vector<T>> M(static_cast<std::size_t>(n_), std::vector<T>(static_cast<std::size_t>(n_), T(0.0)));
    for (int i = 0; i < n_; ++i) {
      const SpatialInertia<T>& I = comp[static_cast<std::size_t>(i)];
      const Vec3<T> s = axis(i);
      // Wrench needed for a unit motion of joint i: revolute (f, n) = (s x h, I_o s),
      // prismatic (m s, h x s).
      Vec3<T> f = revolute(i) ? cross(s, I.h) : I.mass * s;
      Vec3<T> n = revolute(i) ? I.I_o * s : cross(I.h, s);
      M[static_cast<std::size_t>(i)][static_cast<std::size_t>(i)] = dot(s, revolute(i) ? n : f);
      for (int j = i - 1; j >= 0; --j) {
        const JointMotion<T>& m = motion_[static_cast<std::size_t>(j + 1)];
        f = m.to_parent(f);
        n = m.to_parent(n) + cross(m.d, f);
        const T mij = dot(axis(j), revolute(j) ? n : f);
        M[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] = mij;
        M[static_cast<std::size_t>(j)][static_cast<std::size_t>(i)] = mij;
      }
    }
    return M;
  }

  // Generalised momentum p = M qd = dT/dqd, from the subtree momenta (O(N)).
  std::vector<T> momentum(const std::vector<T>& qd) const {
    std::vector<Vec3<T>> w, v;
    velocities(qd, w, v);
    return subtree_projection([&](std::size_t u) {
      const SpatialInertia<T>& I = inertia_[u];
      // Linear momentum m v + w x h; angular momentum about the origin I_o w + h x v.
      const Vec3<T> L = I.mass * v[u] + cross(w[u], I.h);
      const Vec3<T> H = I.I_o * w[u] + cross(I.h, v[u]);
      return std::make_pair(L, H);
    });
  }

  // p = M qd and S^T qd = dT/dq from one forward (velocities) and one backward (subtree
  // momenta) pass, O(N) (the symbolic gradient of T that christoffel_transpose_qd takes is
  // ~3.5x the ops on a 7R arm).
  //
  // Derivation (spatial vectors in the root frame; S_j the joint's twist, v_i the body's
  // twist, I_i its spatial inertia, h_i = I_i v_i its momentum):
  //   T = sum_i 1/2 v_i' I_i v_i,  v_i = sum_{k<=i} S_k qd_k.
  // A change of q_j moves every body i >= j rigidly about joint j with twist S_j, so
  //   dS_k/dq_j = S_j x S_k (k >= j, zero for k = j),
  //   dv_i/dq_j = S_j x (v_i - v_{j-1}) = S_j x (v_i - v_j)        (S_j x S_j = 0),
  //   dI_i/dq_j = S_j x* I_i - I_i S_j x                             (i >= j),
  // and with x* = -(x)', so that 1/2 v' (S x* I - I S x) v = -h' (S x v):
  //   dT/dq_j = sum_{i>=j} [ h_i' (S_j x (v_i - v_j)) - h_i' (S_j x v_i) ]
  //           = -sum_{i>=j} h_i' (S_j x v_j) = (v_j x S_j)' H_j,   H_j = sum_{i>=j} h_i.
  // (The same from momentum: p_j = S_j' H_j, dS_j/dt = v_j x S_j and S_j' dH_j/dt = tau_j - g_j
  // (the subtree's momentum changes by the wrench through joint j and gravity), so
  // dp_j/dt = tau_j - g_j + (v_j x S_j)' H_j, the seed's pdot = tau + S^T qd - g.)
  // In body j's own coordinates (v_j = (w, u): angular, origin velocity; H_j = (n, L):
  // angular momentum about the origin, linear momentum; S_j = (s, 0) revolute, (0, s)
  // prismatic; v x S = (w x s, u x s) resp. (0, w x s)):
  //   revolute  (S^T qd)_j = (w x s).n + (u x s).L,   prismatic  (S^T qd)_j = (w x s).L.
  // Checked against the symbolic gradient (christoffel_transpose_qd) in the identity suites.
  void momentum_and_christoffel_transpose_qd(const std::vector<T>& qd, std::vector<T>& p, std::vector<T>& STqd) const {
    std::vector<Vec3<T>> w, v;
    velocities(qd, w, v);
    p.assign(static_cast<std::size_t>(n_), T(0.0));
    STqd.assign(static_cast<std::size_t>(n_), T(0.0));
    Vec3<T> L_child, H_child;
    for (int i = n_ - 1; i >= 0; --i) {
      const std::size_t u = static_cast<std::size_t>(i);
      Vec3<T> L, H;
      body_momentum(i, w[u], v[u], L, H);
      if (i + 1 < n_) add_child_subtree(motion_[u + 1], L_child, H_child, L, H);
      momentum_rows(i, w[u], v[u], L, H, p[u], STqd[u]);
      L_child = L;
      H_child = H;
    }
  }

  // A child's subtree momentum (L linear, H angular about the child's origin, child
  // coordinates) added to its parent's, about the parent's origin: H gains d x L. The same
  // step moves the momenta's rates in momentum_terms (a wrench moves alike).
  static void add_child_subtree(const JointMotion<T>& m, const Vec3<T>& L_child, const Vec3<T>& H_child, Vec3<T>& L,
                                Vec3<T>& H) {
    const Vec3<T> L_c = m.to_parent(L_child);
    L = L + L_c;
    H = H + m.to_parent(H_child) + cross(m.d, L_c);
  }

  // Joint i's rows from its subtree momentum (L, H) and its body velocity (w, v):
  // p_i = S_i' H^sub (revolute s . H, prismatic s . L) and (S^T qd)_i = (v_i x S_i)' H^sub
  // (revolute (w x s) . H + (v x s) . L, prismatic (w x s) . L).
  void momentum_rows(int i, const Vec3<T>& w, const Vec3<T>& v, const Vec3<T>& L, const Vec3<T>& H, T& p,
                     T& STqd) const {
    const Vec3<T> s = axis(i);
    p = dot(s, revolute(i) ? H : L);
    const Vec3<T> ws = cross(w, s);
    STqd = revolute(i) ? dot(ws, H) + dot(cross(v, s), L) : dot(ws, L);
  }

  // g(q) from the subtree first moments of the composite inertias (composite_inertias()):
  // gravity acts on the subtree of joint j as the wrench of -m_j^c gamma_j at its centre of
  // mass, gamma_j = R_j^T (-gravity) the root's upward acceleration in body j coordinates
  // (the RNEA at rest's a_j), so the torque that holds it is
  //   revolute  g_j = s . (h_j^c x gamma_j),   prismatic  g_j = s . (m_j^c gamma_j),
  // h_j^c = sum_{i>=j} m_i (c_i - o_j) in body j coordinates (the RNEA at rest's backward pass
  // summed in closed form: its body forces are m_i gamma and h_i x gamma, linear in the
  // first moments). O(N) like the RNEA at rest, without its backward pass of body forces: the
  // composites are CRBA's, shared with M.
  std::vector<T> gravity_from(const std::vector<SpatialInertia<T>>& comp, const Eigen::Vector3d& gravity) const {
    std::vector<T> g(static_cast<std::size_t>(n_), T(0.0));
    Vec3<T> gamma = constant_vector<T>(-gravity);
    for (int i = 0; i < n_; ++i) {
      const std::size_t u = static_cast<std::size_t>(i);
      gamma = motion_[u].to_child(gamma);
      const Vec3<T> s = axis(i);
      g[u] = revolute(i) ? dot(s, cross(comp[u].h, gamma)) : comp[u].mass * dot(s, gamma);
    }
    return g;
  }

  // Everything one collision-pipeline cycle needs at (q, qd) from one set of shared passes:
  //   velocities and subtree momenta (momentum_terms) give p, S^T qd and c, c from the rate
  //   of the subtree momenta, so the RNEA's per-body v x* (I v) terms are not recomputed;
  //   the composite inertias (CRBA, composite_inertias) give M and g (gravity_from);
  //   h = c + g. (Measured on the Panda in generated operations: c by the RNEA costs 598 on
  //   top of p and S^T qd, by the momentum rate 486; g from the composites 58 on top of M,
  //   by the RNEA at rest 211 on top of p and S^T qd.)
  // Checked against inverse_dynamics, mass_matrix, gravity_torque and residual_terms in the
  // identity suites (tests/support/dynamics_identities.h check_cycle_terms).
  struct CycleQuantities {
    std::vector<T> p, g, STqd, h;
    std::vector<std::vector<T>> M;
  };
  CycleQuantities cycle_quantities(const std::vector<T>& qd, const Eigen::Vector3d& gravity) const {
    CycleQuantities out;
    std::vector<T> c;
    momentum_terms(qd, Eigen::Vector3d::Zero(), out.p, out.STqd, c);
    const std::vector<SpatialInertia<T>> comp = composite_inertias();
    out.g = gravity_from(comp, gravity);
    out.M = mass_matrix_from(comp);
    out.h.resize(static_cast<std::size_t>(n_));
    for (std::size_t i = 0; i < static_cast<std::size_t>(n_); ++i) out.h[i] = c[i] + out.g[i];
    return out;
  }

  // c(q, qd) from the rate of the subtree momenta (shares the velocities, the subtree
  // momenta and S^T qd of momentum_and_christoffel_transpose_qd; base_up: the root's
  // acceleration, -gravity for h = c + g, zero for c).
  // RNEA with qdd = 0: c_j = S_j' F_j, F_j = sum_{i>=j} f_i the wrench through joint j, and
  // F_j = d/dt H^sub_j (inertial derivative of the subtree momentum). In body j coordinates,
  // with G_j the rate of the coordinates of H^sub_j:
  //   F_j = G_j + v_j x* H^sub_j,   S_j' (v_j x* H^sub_j) = -(v_j x S_j)' H^sub_j = -(S^T qd)_j
  // (x* = -(x)', the S^T qd identity above), so c_j = S_j' G_j - (S^T qd)_j, and from
  // H^sub_j = I_j v_j + X*_j+1 H^sub_j+1 (I_j constant in body coordinates; dX*/dt =
  // X* (S_j+1 qd_j+1 x*), the child frame turning about its joint axis):
  //   G_j = I_j a_j + X*_j+1 (G_j+1 + qd_j+1 S_j+1 x* H^sub_j+1),
  //   a_j = X_j a_j-1 + v_j x S_j qd_j   (spatial acceleration at qdd = 0)
  // (spatial cross products and their derivatives: Featherstone 2008, ch. 2). Against the RNEA's f_i =
  // I_i a_i + v_i x* I_i v_i per body, v_i x* (I_i v_i) is replaced by S x* H^sub with S a
  // (sparse) joint axis, and a = (alpha, beta), beta = the origin's acceleration - w x u, needs
  // no w x (w x d) in the forward pass. Revolute S = (s, 0): S qd x* (n, f) = qd (s x n, s x f);
  // prismatic S = (0, s): qd (s x f, 0).
  void momentum_terms(const std::vector<T>& qd, const Eigen::Vector3d& base_up, std::vector<T>& p, std::vector<T>& STqd,
                      std::vector<T>& c) const {
    std::vector<Vec3<T>> w, v;
    velocities(qd, w, v);
    std::vector<Vec3<T>> alpha(static_cast<std::size_t>(n_)), beta(static_cast<std::size_t>(n_));
    Vec3<T> alpha_p, beta_p = constant_vector<T>(base_up);
    for (int i = 0; i < n_; ++i) {
      const std::size_t u = static_cast<std::size_t>(i);
      const JointMotion<T>& m = motion_[u];
      const Vec3<T> s = axis(i);
      alpha[u] = m.to_child(alpha_p);
      beta[u] = m.to_child(beta_p + cross(alpha_p, m.d));
      // v_i x S_i qd_i: revolute (w x s, u x s) qd, prismatic (0, w x s) qd.
      if (revolute(i)) {
        alpha[u] = alpha[u] + qd[u] * cross(w[u], s);
        beta[u] = beta[u] + qd[u] * cross(v[u], s);
      } else {
        beta[u] = beta[u] + qd[u] * cross(w[u], s);
      }
      alpha_p = alpha[u];
      beta_p = beta[u];
    }
    p.assign(static_cast<std::size_t>(n_), T(0.0));
    STqd.assign(static_cast<std::size_t>(n_), T(0.0));
    c.assign(static_cast<std::size_t>(n_), T(0.0));
    Vec3<T> L_child, H_child, GL_child, GH_child;  // H^sub and G of the child (child coordinates)
    for (int i = n_ - 1; i >= 0; --i) {
      const std::size_t u = static_cast<std::size_t>(i);
      const SpatialInertia<T>& I = inertia_[u];
      Vec3<T> L, H;
      body_momentum(i, w[u], v[u], L, H);
      // I a = (I_o alpha + h x beta, m beta + alpha x h)
      Vec3<T> GH = I.I_o * alpha[u] + cross(I.h, beta[u]);
      Vec3<T> GL = I.mass * beta[u] + cross(alpha[u], I.h);
      if (i + 1 < n_) {
        const JointMotion<T>& m = motion_[u + 1];
        add_child_subtree(m, L_child, H_child, L, H);
        const Vec3<T> sc = axis(i + 1);
        const T qc = qd[u + 1];
        Vec3<T> gh = GH_child, gl = GL_child;
        if (revolute(i + 1)) {
          gh = gh + qc * cross(sc, H_child);
          gl = gl + qc * cross(sc, L_child);
        } else {
          gh = gh + qc * cross(sc, L_child);
        }
        add_child_subtree(m, gl, gh, GL, GH);
      }
      momentum_rows(i, w[u], v[u], L, H, p[u], STqd[u]);
      const Vec3<T> s = axis(i);
      c[u] = dot(s, revolute(i) ? GH : GL) - STqd[u];
      L_child = L;
      H_child = H;
      GL_child = GL;
      GH_child = GH;
    }
  }

  // T = sum_i 1/2 (m v.v + 2 v.(w x h) + w.I_o w).
  T kinetic_energy(const std::vector<T>& qd) const {
    std::vector<Vec3<T>> w, v;
    velocities(qd, w, v);
    T e = T(0.0);
    for (int i = 0; i < n_; ++i) {
      const std::size_t u = static_cast<std::size_t>(i);
      const SpatialInertia<T>& I = inertia_[u];
      e = e + T(0.5) * (I.mass * dot(v[u], v[u]) + dot(w[u], I.I_o * w[u])) + dot(v[u], cross(w[u], I.h));
    }
    return e;
  }

  // U = -sum_i gravity . (m_i o_i + R_i h_i): zero with every body's centre of mass at the root origin.
  T potential_energy(const Eigen::Vector3d& gravity) const {
    std::vector<Mat3<T>> R;
    std::vector<Vec3<T>> o;
    forward_kinematics(R, o);
    const Vec3<T> g = constant_vector<T>(gravity);
    T u = T(0.0);
    for (int i = 0; i < n_; ++i) {
      const std::size_t k = static_cast<std::size_t>(i);
      u = u - dot(g, physical_[k].mass * o[k] + R[k] * physical_[k].h);  // the absolute U: the bodies' own parameters
    }
    return u;
  }

  // Jdot qd of the point r_b on body k: its acceleration with qdd = 0 and no gravity,
  // root frame, linear rows first: [a_o + wd x r + w x (w x r); wd].
  std::array<T, 6> point_jacobian_dot_qd(int k, const Vec3<T>& r_b, const std::vector<T>& qd) const {
    std::array<T, 6> out;
    out.fill(T(0.0));
    if (k < 0) return out;
    std::vector<Vec3<T>> w(static_cast<std::size_t>(n_)), wd(static_cast<std::size_t>(n_)),
        a(static_cast<std::size_t>(n_));
    const std::vector<T> zero(static_cast<std::size_t>(n_), T(0.0));
    forward_pass(qd, zero, Eigen::Vector3d::Zero(), w, wd, a);
    std::vector<Mat3<T>> R;
    std::vector<Vec3<T>> o;
    forward_kinematics(R, o);
    const std::size_t u = static_cast<std::size_t>(k);
    const Vec3<T> acc_b = a[u] + cross(wd[u], r_b) + cross(w[u], cross(w[u], r_b));
    const Vec3<T> lin = R[u] * acc_b;
    const Vec3<T> ang = R[u] * wd[u];
    for (int r = 0; r < 3; ++r) {
      out[static_cast<std::size_t>(r)] = lin[r];
      out[static_cast<std::size_t>(r + 3)] = ang[r];
    }
    return out;
  }

 private:
  // Body i's spatial momentum about its origin, body frame (w, u: its angular and origin
  // velocity): linear L = m u + w x h, angular H = I_o w + h x u.
  void body_momentum(int i, const Vec3<T>& w, const Vec3<T>& u, Vec3<T>& L, Vec3<T>& H) const {
    const SpatialInertia<T>& I = inertia_[static_cast<std::size_t>(i)];
    L = I.mass * u + cross(w, I.h);
    H = I.I_o * w + cross(I.h, u);
  }

  // Body-frame angular velocity w and origin velocity v.
  void velocities(const std::vector<T>& qd, std::vector<Vec3<T>>& w, std::vector<Vec3<T>>& v) const {
    w.assign(static_cast<std::size_t>(n_), Vec3<T>());
    v.assign(static_cast<std::size_t>(n_), Vec3<T>());
    Vec3<T> w_parent, v_parent;
    for (int i = 0; i < n_; ++i) {
      const std::size_t u = static_cast<std::size_t>(i);
      const JointMotion<T>& m = motion_[u];
      const Vec3<T> motion = qd[u] * axis(i);
      w[u] = m.to_child(w_parent);
      v[u] = m.to_child(v_parent + cross(w_parent, m.d));
      if (revolute(i)) w[u] = w[u] + motion; else v[u] = v[u] + motion;
      w_parent = w[u];
      v_parent = v[u];
    }
  }

  // Body-frame w, wd and origin acceleration a, with root acceleration a_root.
  void forward_pass(const std::vector<T>& qd, const std::vector<T>& qdd, const Eigen::Vector3d& a_root,
                    std::vector<Vec3<T>>& w, std::vector<Vec3<T>>& wd, std::vector<Vec3<T>>& a) const {
    Vec3<T> w_p, wd_p, a_p = constant_vector<T>(a_root);
    for (int i = 0; i < n_; ++i) {
      const std::size_t u = static_cast<std::size_t>(i);
      const JointMotion<T>& m = motion_[u];
      const Vec3<T> s = axis(i);
      const Vec3<T> w_in = m.to_child(w_p);
      // Acceleration of the child origin due to the parent's motion.
      a[u] = m.to_child(a_p + cross(wd_p, m.d) + cross(w_p, cross(w_p, m.d)));
      if (revolute(i)) {
        w[u] = w_in + qd[u] * s;
        wd[u] = m.to_child(wd_p) + qdd[u] * s + cross(w_in, qd[u] * s);
      } else {
        w[u] = w_in;
        wd[u] = m.to_child(wd_p);
        a[u] = a[u] + T(2.0) * cross(w_in, qd[u] * s) + qdd[u] * s;
      }
      w_p = w[u];
      wd_p = wd[u];
      a_p = a[u];
    }
  }

  // R A R^T for a symmetric A, only the upper triangle evaluated (and mirrored), as
  // (R (A R^T)): the entries of A R^T that no upper entry needs are never built (for a joint
  // rotation about a coordinate axis 27 operations instead of 36 for the full product).
  static Mat3<T> rotate_symmetric(const Mat3<T>& R, const Mat3<T>& A) {
    Mat3<T> B;
    for (int r = 0; r < 3; ++r)
      for (int c = r; c < 3; ++c) {
        T sum = T(0.0);
        for (int k = 0; k < 3; ++k) {
          const T ark = A(k, 0) * R(c, 0) + A(k, 1) * R(c, 1) + A(k, 2) * R(c, 2);  // (A R^T)(k, c)
          sum = sum + R(r, k) * ark;
        }
        B(r, c) = sum;
        B(c, r) = sum;
      }
    return B;
  }

  // RJ A RJ^T for a symmetric A and RJ the rotation by q about sigma e_k (m.k >= 0), from
  // the double-angle form: in the plane (i, j) = (k + 1, k + 2) mod 3 RJ = [c, -S; S, c] with
  // S = sigma s, and with D = A_ii - A_jj, t = s^2, u = c s, C2 = 1 - 2 t (= cos 2q):
  //   A'_ii = A_ii - E,  A'_jj = A_jj + E,  E = t D + 2 sigma u A_ij,
  //   A'_ij = sigma u D + C2 A_ij,
  //   A'_ik = c A_ik - S A_jk,  A'_jk = S A_ik + c A_jk,  A'_kk = A_kk
  // (expand c^2 = 1 - t: A'_ii = c^2 A_ii - 2 c S A_ij + t A_jj). 20 operations against the
  // 27 of the general product; the same value up to rounding.
  static Mat3<T> rotate_symmetric_about_axis(const JointMotion<T>& m, const Mat3<T>& A) {
    const int k = m.k, i = (k + 1) % 3, j = (k + 2) % 3;
    const T sg = T(m.sigma);
    const T S = sg * m.s;
    const T D = A(i, i) - A(j, j);
    const T t = m.s * m.s;
    const T u = m.c * m.s;
    const T C2 = T(1.0) - T(2.0) * t;
    const T E = t * D + T(2.0 * m.sigma) * (u * A(i, j));
    Mat3<T> B;
    B(i, i) = A(i, i) - E;
    B(j, j) = A(j, j) + E;
    B(i, j) = B(j, i) = sg * (u * D) + C2 * A(i, j);
    B(i, k) = B(k, i) = m.c * A(i, k) - S * A(j, k);
    B(j, k) = B(k, j) = S * A(i, k) + m.c * A(j, k);
    B(k, k) = A(k, k);
    return B;
  }

  // Adds the composite inertia of body i (its frame) to its parent's (parent frame).
  void add_to_parent(int i, const SpatialInertia<T>& child, SpatialInertia<T>& parent) const {
    const JointMotion<T>& m = motion_[static_cast<std::size_t>(i)];
    const Vec3<T> Rh = m.to_parent(child.h);
    // R I_o R^T in two steps (R = R0 RJ: RJ the structured joint rotation, R0 constant), each
    // symmetric: the result is symmetric by construction, one node per pair (r, c), (c, r).
    const Mat3<T> RIRt =
        rotate_symmetric(m.R0, m.k >= 0 ? rotate_symmetric_about_axis(m, child.I_o) : rotate_symmetric(m.RJ, child.I_o));
    // I_o' = R I_o R^T - ([Rh]x[d]x + [d]x[Rh]x) - m [d]x[d]x ;  h' = R h + m d.
    // With [a]x[b]x = b a^T - (a.b) E. The parent's own I_o and the m [d]x[d]x term are
    // constants (the composite mass is), summed first so that they fold into one.
    const Vec3<T>& d = m.d;
    const T hd = dot(Rh, d);
    const T dd = dot(d, d);
    for (int r = 0; r < 3; ++r)
      for (int c = r; c < 3; ++c) {
        const T sym_term = d[r] * Rh[c] + Rh[r] * d[c] - (r == c ? T(2.0) * hd : T(0.0));
        const T dd_term = child.mass * (d[r] * d[c] - (r == c ? dd : T(0.0)));
        const T e = (parent.I_o(r, c) - dd_term) + RIRt(r, c) - sym_term;
        parent.I_o(r, c) = e;
        parent.I_o(c, r) = e;
      }
    parent.h = parent.h + Rh + child.mass * d;
    parent.mass = parent.mass + child.mass;
  }

  const Chain& chain_;
  int n_;
  std::vector<JointMotion<T>> motion_;
  std::vector<SpatialInertia<T>> inertia_;    // the dynamics' parameters (regrouped_parameters by default)
  std::vector<SpatialInertia<T>> physical_;   // the bodies' own
};

}  // namespace momenta::codegen
