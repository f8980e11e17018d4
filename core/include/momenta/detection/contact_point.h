// Momenta — contact point estimation on the isolated link from the momentum residual and
// the link's collision geometry (seed: "contacts at any location"; the residual-based
// approach with a known link surface, cf. Zurlo et al., ICRA 2023).
//
// Model: one pure point force F (root frame) at an unknown point p on body k, so
//     r ≈ τ_K = J_p,linᵀ(q) F,            J_p,lin: linear rows of p's point Jacobian.
// Because J_p,lin = J_o,lin − [p − o]_× J_o,ang (o: body k's frame origin, J_o its 6 x n
// geometric Jacobian, linear rows first), the same torque is
//     r = J_oᵀ w,    w = [F; m],    m = (p − o) × F          (the wrench about o)    (1)
// which is linear in the 6 unknowns (F, m) and needs no guess of p. Solve (1) by the
// least squares of ContactWrenchEstimator<kWrench> at the point o (point_in_body = 0).
// Only joints 0..k move body k (the generated chains are serial), so J_o has rank ≤ k + 1:
// fewer than 6 joints up to the link leave w undetermined -> refused (kChainTooShort).
//
// Line of action. With F_b = R_kᵀ F, m_b = R_kᵀ m (body frame, R_k from forward kinematics),
// every point x with (x × F_b) = m_b lies on the line
//     x(λ) = x0 + λ d,   d = F_b / |F_b|,   x0 = (F_b × m_b) / |F_b|²                  (2)
// (x0 × F_b = ((F_b × m_b) × F_b)/|F_b|² = m_b − F_b (F_b·m_b)/|F_b|²; the last term is 0
// for a pure force). The pitch F_b·m_b / |F_b|² [m] is what a pure force cannot produce:
// it is reported (a moment, a second contact or noise), not used.
//
// Surface point. Intersect (2) with the body's collision primitives (generated kCollision,
// from the URDF <collision>; shape frame: x_body = R_s x_shape + p_s). In each shape's frame
// the line meets the solid in an interval [λ_in, λ_out] (slabs for the box and the
// cylinder's caps, the quadratic (a_x + λ d_x)² + (a_y + λ d_y)² = ρ² for the cylinder's
// side, |a + λ d|² = ρ² for spheres; a capsule is its cylinder ∪ its two end spheres).
// A force pushes into the surface where it enters the solid along +d: there the outward
// normal n has n·d < 0. So the contact is at the entry λ_in, and for a union of shapes
// (several per link) at the smallest entry: the first surface the line meets.
//
// Refusals (Result::outcome; the point is held, the wrench of (1) still reported):
//   kChainTooShort   k + 1 < 6                         Status::kIllConditioned + kIllConditioned
//   kIllConditioned  J_o's s_min below the floor       Status::kIllConditioned + kIllConditioned
//   kNoForce         |F| < min_force (line undefined)  Status::kIllConditioned + kEstimateRejected
//   kNoGeometry      body k has no primitive           Status::kIllConditioned + kEstimateRejected
//   kMissesGeometry  the line meets none of them       Status::kIllConditioned + kEstimateRejected
// Bad input as in ContactWrenchEstimator (kInvalidInput / kInvalidParameter, result held).
//
// Cost: one point Jacobian, one 6x6 Jacobi eigen-decomposition, one forward kinematics,
// a few flops per primitive; fixed size, no heap.
#pragma once

#include <momenta/detection/contact_wrench.h>
#include <momenta/contract.h>
#include <momenta/faults.h>
#include <momenta/model_types.h>
#include <momenta/robot_types.h>
#include <momenta/scalar.h>

#include <Eigen/Core>

#include <cstdint>

namespace momenta {

enum class ContactPointOutcome : std::uint8_t {
  kOk = 0,
  kChainTooShort = 1,
  kIllConditioned = 2,
  kNoForce = 3,
  kNoGeometry = 4,
  kMissesGeometry = 5,
  kInvalidInput = 6,
};

namespace contact_point_detail {

// Entry/exit parameters of the line a + λ d (|d| = 1) through a slab |a_i + λ d_i| <= h.
// Returns false when it misses. Parallel (|d_i| tiny): inside or out for every λ.
template <class S>
bool clip_slab(S a, S d, S h, S& lo, S& hi) {
  const S tiny = scalar::from_double<S>(1e-12);
  if (scalar::abs(d) < tiny) return !(h < scalar::abs(a));
  S t0 = (-h - a) / d, t1 = (h - a) / d;
  if (t1 < t0) {
    const S t = t0;
    t0 = t1;
    t1 = t;
  }
  lo = lo < t0 ? t0 : lo;
  hi = t1 < hi ? t1 : hi;
  return !(hi < lo);
}

// Roots of A λ² + 2 B λ + C = 0 (A >= 0) clipped into [lo, hi]: the interval where the
// quadratic is <= 0 (inside a round surface). A ~ 0 (line along a cylinder's axis): inside
// for every λ when C <= 0.
template <class S>
bool clip_quadratic(S A, S B, S C, S& lo, S& hi) {
  const S tiny = scalar::from_double<S>(1e-12);
  if (A < tiny) return !(S(0) < C);
  const S disc = B * B - A * C;
  if (disc < S(0)) return false;
  const S root = scalar::sqrt(disc);
  const S t0 = (-B - root) / A, t1 = (-B + root) / A;
  lo = lo < t0 ? t0 : lo;
  hi = t1 < hi ? t1 : hi;
  return !(hi < lo);
}

// Entry parameter λ_in of the line a + λ d (shape frame) into the solid shape.
template <class S>
bool entry(ShapeType type, const double* dims, const Eigen::Matrix<S, 3, 1>& a,
           const Eigen::Matrix<S, 3, 1>& d, S& lambda_in) {
  const S big = scalar::from_double<S>(1e6);
  S lo = -big, hi = big;
  bool hit = false;
  switch (type) {
    case ShapeType::kBox: {
      hit = true;
      for (int i = 0; i < 3 && hit; ++i)
        hit = clip_slab<S>(a(i), d(i), scalar::from_double<S>(0.5 * dims[i]), lo, hi);
      break;
    }
    case ShapeType::kSphere: {
      const S rho = scalar::from_double<S>(dims[0]);
      hit = clip_quadratic<S>(d.dot(d), a.dot(d), a.dot(a) - rho * rho, lo, hi);
      break;
    }
    case ShapeType::kCylinder:
    case ShapeType::kCapsule: {
      const S rho = scalar::from_double<S>(dims[0]);
      const S h = scalar::from_double<S>(0.5 * dims[1]);
      hit = clip_slab<S>(a(2), d(2), h, lo, hi) &&
            clip_quadratic<S>(d(0) * d(0) + d(1) * d(1), a(0) * d(0) + a(1) * d(1),
                              a(0) * a(0) + a(1) * a(1) - rho * rho, lo, hi);
      if (type == ShapeType::kCapsule) {
        // ∪ the end spheres at z = ±h: the union's entry is the smallest of the entries.
        for (int end = -1; end <= 1; end += 2) {
          Eigen::Matrix<S, 3, 1> c = a;
          c(2) -= S(end) * h;
          S slo = -big, shi = big;
          if (clip_quadratic<S>(d.dot(d), c.dot(d), c.dot(c) - rho * rho, slo, shi)) {
            lo = hit ? (slo < lo ? slo : lo) : slo;
            hit = true;
          }
        }
      }
      break;
    }
  }
  if (hit) lambda_in = lo;
  return hit;
}

}  // namespace contact_point_detail

template <class Robot, class S = double>
class ContactPointEstimator {
 public:
  MOMENTA_ROBOT_TYPES(Robot, S);
  static constexpr int kMinJoints = 6;  // unknowns of (1)
  using Vector3 = Eigen::Matrix<S, 3, 1>;
  using WrenchEstimator = ContactWrenchEstimator<Robot, S, ContactModel::kWrench>;

  struct Params {
    typename WrenchEstimator::Params wrench{};
    S min_force = scalar::from_double<S>(1.0);  // [N]: below, the line (2) is noise
    Status validate(FaultWord* faults = nullptr) const {
      Status s = wrench.validate(faults);
      if (!(scalar::isfinite(min_force) && S(0) < min_force)) {
        if (faults != nullptr) faults->set(fault::kBadGain);
        s = Status::kInvalidParameter;
      }
      return s;
    }
  };

  struct Result {
    ContactPointOutcome outcome = ContactPointOutcome::kInvalidInput;
    Vector3 point_in_body = Vector3::Zero();  // [m] contact point, body k frame
    Vector3 force_in_body = Vector3::Zero();  // [N] F, body k frame
    Vector3 force_root = Vector3::Zero();     // [N] F, root frame
    Vector3 moment_root = Vector3::Zero();    // [Nm] m about body k's origin, root frame
    S pitch = S(0);                           // [m] F·m/|F|²: 0 for a pure point force
    S singular_min = S(0);                    // of J_o (mixed units, see contact_wrench.h)
    int shape = -1;                           // index into Robot::kCollision
  };

  ContactPointEstimator() { set_params(Params{}); }
  explicit ContactPointEstimator(const Params& params) { set_params(params); }

  Status set_params(const Params& params, FaultWord* faults = nullptr) {
    const Status status = contract::store_params(params_, params_faults_, params, faults);
    wrench_.set_params(params.wrench);
    return status;
  }

  // r: momentum residual [Nm|N]; body: the isolated body (0..kDof-1); q [rad|m].
  Status estimate(const Vector& r, int body, const Vector& q, FaultWord& faults) {
    Result res = result_;
    if (contract::gate_params(params_faults_, faults) != Status::kOk) return Status::kInvalidParameter;
    const Status ws = wrench_.estimate(r, body, Vector3::Zero(), q, faults);
    if (ws == Status::kInvalidInput || ws == Status::kInvalidParameter) {
      result_.outcome = ContactPointOutcome::kInvalidInput;
      return ws;
    }
    const auto& w = wrench_.result();
    res.force_root = w.wrench.template head<3>();
    res.moment_root = w.wrench.template tail<3>();
    res.singular_min = w.singular_min;
    res.shape = -1;
    if (body + 1 < kMinJoints) return refuse(res, ContactPointOutcome::kChainTooShort, fault::kIllConditioned, faults);
    if (ws == Status::kIllConditioned)
      return refuse(res, ContactPointOutcome::kIllConditioned, fault::kIllConditioned, faults);
    if constexpr (kDof < kMinJoints) {
      return Status::kIllConditioned;  // unreachable: refused above (body + 1 <= kDof < 6)
    } else {
      return locate(res, body, q, faults);
    }
  }

  const Result& result() const { return result_; }

 private:
  // (2) and the entry into the body's primitives, after the wrench of (1) is accepted.
  Status locate(Result& res, int body, const Vector& q, FaultWord& faults) {
    typename Robot::template BodyPoses<S> poses;
    Robot::forward_kinematics(q, poses);
    const Eigen::Matrix<S, 3, 3>& Rk = poses[static_cast<std::size_t>(body)].R;
    const Vector3 Fb = Rk.transpose() * res.force_root;
    const Vector3 mb = Rk.transpose() * res.moment_root;
    res.force_in_body = Fb;
    const S f2 = Fb.squaredNorm();
    if (f2 < params_.min_force * params_.min_force)
      return refuse(res, ContactPointOutcome::kNoForce, fault::kEstimateRejected, faults);
    res.pitch = Fb.dot(mb) / f2;
    const Vector3 x0 = Fb.cross(mb) / f2;  // (2)
    const Vector3 d = Fb / scalar::sqrt(f2);

    bool any_shape = false, hit = false;
    S best = S(0);
    for (int s = 0; s < Robot::kNumShapes; ++s) {
      const CollisionPrimitive& prim = Robot::kCollision[static_cast<std::size_t>(s)];
      if (prim.body != body) continue;
      any_shape = true;
      Eigen::Matrix<S, 3, 3> Rs;
      Vector3 ps;
      for (int i = 0; i < 3; ++i) {
        ps(i) = scalar::from_double<S>(prim.pose.p[i]);
        for (int j = 0; j < 3; ++j) Rs(i, j) = scalar::from_double<S>(prim.pose.R[i][j]);
      }
      const Vector3 a = Rs.transpose() * (x0 - ps);
      const Vector3 ds = Rs.transpose() * d;
      S lambda_in = S(0);
      if (contact_point_detail::entry<S>(prim.type, prim.dims, a, ds, lambda_in) &&
          (!hit || lambda_in < best)) {
        best = lambda_in;
        res.shape = s;
        hit = true;
      }
    }
    if (!any_shape) return refuse(res, ContactPointOutcome::kNoGeometry, fault::kEstimateRejected, faults);
    if (!hit) return refuse(res, ContactPointOutcome::kMissesGeometry, fault::kEstimateRejected, faults);
    res.point_in_body = x0 + best * d;
    res.outcome = ContactPointOutcome::kOk;
    result_ = res;
    return Status::kOk;
  }

  Status refuse(Result& res, ContactPointOutcome why, std::uint32_t bit, FaultWord& faults) {
    res.outcome = why;
    res.point_in_body = result_.point_in_body;  // held
    result_ = res;
    faults.set(bit);
    return Status::kIllConditioned;
  }

  Params params_;
  std::uint32_t params_faults_ = 0;
  WrenchEstimator wrench_;
  Result result_;
};

}  // namespace momenta
