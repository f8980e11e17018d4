// Momenta — QUASI-STATIC gravity handling for arms with elastic joints (seed: "Control of DLR
// LWR-III robot, elastic joint case": the DLR "zero-gravity" condition "realized in a
// (quasi-static) approximate way, using just motor position measures"). ḡ(θ) equals the
// link gravity g(q) only on the static equilibrium set Ω below, i.e. at rest; in motion it
// is NOT an exact gravity cancellation. The exact law (De Luca & Flacco, IEEE CDC 2010),
// with full state feedback, is elastic_gravity_cancellation.h; tests/sil_plant
// test_exact_gravity.cpp quantifies the difference.
//
// Model: M(q)q̈ + c + g(q) + K(q − θ) = τ_ext (link), B θ̈ + K(θ − q) = τ (motor), K diagonal.
// Static equilibrium set  Ω = {(θ, q) | K(θ − q) = g(q)}.
//
// ḡ(θ) — gravity as a function of the MOTOR position only: ḡ(θ) = g(q̄(θ)), where q̄(θ) is the
// link position of the equilibrium through θ, i.e. the fixed point of
//   q_{k+1} = T(q_k) := θ − K⁻¹ g(q_k),   q_0 = θ.
// T is a contraction when ρ := ‖K⁻¹ ∂g/∂q‖ < 1 for all q, i.e. (the seed's condition)
// the joint stiffness dominates the gravity gradient: K_i > Σ_j |∂g_i/∂q_j| for every row.
// Then ‖q_n − q̄‖ ≤ ρⁿ/(1 − ρ) ‖q_1 − q_0‖ (Banach): a FIXED iteration count gives a known
// accuracy. The strategies 2/3/4 use τ_J,d = ḡ(θ) with K_P = 0 (reaction/strategies.h).
//
// Gravity-gradient bound (set_params), revolute chains: the body frame k has its origin
// o_k on joint axis k (generated models: body frame = child link frame of joint k). With
// U = −Σ_k m_k gᵀ c_k, for i <= j <= k: ∂²c_k/∂q_i∂q_j = z_i × (z_j × (c_k − o_j)), whose
// norm is <= |c_k − o_j| <= d_jk := Σ_{l=j}^{k−1} |o_{l+1} − o_l| + |com_k| (each term a
// fixed length of body l, triangle inequality). Hence
//   |∂g_i/∂q_j| <= |g| Σ_{k >= max(i,j)} m_k d_{max(i,j),k} =: G_ij,
//   ρ <= max_i (Σ_j G_ij) / K_i   (induced ∞-norm of K⁻¹ ∂g/∂q).
// Prismatic joints change the segment lengths, so the bound does not hold: give
// Params::gravity_gradient_bound_Nm_per_rad (a row-sum bound, from the joint limits) then.
//
// θ_d = q_d + K⁻¹ g(q_d): the motor position that holds the link at q_d under gravity
// (the elastic-joint PD's reference, control/joint_controllers.h).
#pragma once

#include <momenta/contract.h>
#include <momenta/faults.h>
#include <momenta/input_checks.h>
#include <momenta/model_types.h>
#include <momenta/robot_types.h>
#include <momenta/scalar.h>

#include <Eigen/Core>

#include <array>
#include <cstdint>

namespace momenta {

template <class Robot, class S = double>
class ElasticGravity {
 public:
  MOMENTA_ROBOT_TYPES(Robot, S);
  static constexpr int kMaxIterations = 64;

  struct Params {
    Vector stiffness_Nm_per_rad = Vector::Zero();  // K_i > 0
    int iterations = 8;                             // 1..kMaxIterations, fixed per call
    // Row-sum bound on |∂g/∂q| [Nm/rad]; <= 0: computed from the model (revolute chains).
    S gravity_gradient_bound_Nm_per_rad = S(0);

    static Params uniform(S stiffness, int iterations = 8) {
      Params p;
      p.stiffness_Nm_per_rad = Vector::Constant(stiffness);
      p.iterations = iterations;
      return p;
    }
    // The generated model's kDrive[j].stiffness (0 for the shipped rigid robots: invalid).
    static Params from_model(int iterations = 8) {
      Params p;
      if constexpr (std::is_floating_point<S>::value) {  // converted at compile time (scalar.h)
        static constexpr auto kStiffness = scalar::converted<S, static_cast<std::size_t>(kDof)>(
            Robot::kDrive, [](const JointDriveParameters& d) { return d.stiffness; });
        for (int j = 0; j < kDof; ++j) p.stiffness_Nm_per_rad(j) = kStiffness.v[static_cast<std::size_t>(j)];
      } else {
        for (int j = 0; j < kDof; ++j)
          p.stiffness_Nm_per_rad(j) = scalar::from_double<S>(Robot::kDrive[static_cast<std::size_t>(j)].stiffness);
      }
      p.iterations = iterations;
      return p;
    }
    // kOk, or kInvalidParameter + kBadGain (K <= 0 / not finite, iterations outside
    // 1..kMaxIterations). The contraction condition is set_params' (it needs the model).
    Status validate(FaultWord* faults = nullptr) const {
      const bool ok =
          iterations >= 1 && iterations <= kMaxIterations && checks::all_positive_finite(stiffness_Nm_per_rad);
      return contract::report(ok ? 0u : fault::kBadGain, faults);
    }
  };

  explicit ElasticGravity(const Params& params = Params{}) { set_params(params); }

  // kOk; kInvalidParameter + kBadGain (K <= 0 / not finite, iterations outside
  // 1..kMaxIterations); kIllConditioned + kIllConditioned when the contraction condition
  // ρ < 1 fails (or a prismatic joint without a given bound). Stored either way; compute
  // functions then fail with the same status.
  Status set_params(const Params& params, FaultWord* faults = nullptr) {
    std::uint32_t bits = 0;
    status_ = contract::store_params(params_, bits, params, nullptr);
    contraction_ = S(0);
    if (bits == 0u) {
      Vector row_bound;
      const bool bound_ok = gradient_row_bound(params, row_bound);
      for (int j = 0; j < kDof; ++j) {
        inv_stiffness_(j) = S(1) / params.stiffness_Nm_per_rad(j);
        contraction_ = scalar::max(contraction_, row_bound(j) * inv_stiffness_(j));
      }
      if (!bound_ok || !(contraction_ < S(1))) {
        bits |= fault::kIllConditioned;
        status_ = Status::kIllConditioned;
      }
    }
    param_bits_ = bits;
    if (faults != nullptr) faults->set(bits);
    return status_;
  }
  const Params& params() const { return params_; }
  // ρ (header): the guaranteed error ratio per iteration; < 1 when valid.
  S contraction_factor() const { return contraction_; }

  // q̄(θ) by params.iterations fixed-point steps, and ḡ(θ) = g(q̄) (same work every call).
  Status link_position_and_gravity(const Vector& theta, Vector& q_bar, Vector& g_bar, FaultWord& faults) const {
    if (contract::gate_params(param_bits_, faults) != Status::kOk) return status_;
    if (contract::gate_finite(checks::all_finite(theta), faults) != Status::kOk) return Status::kInvalidInput;
    q_bar = theta;
    Vector g;
    for (int k = 0; k < params_.iterations; ++k) {
      Robot::gravity_torque(q_bar, g);
      q_bar = theta - inv_stiffness_.cwiseProduct(g);
    }
    Robot::gravity_torque(q_bar, g_bar);
    return Status::kOk;
  }
  Status gravity_bar(const Vector& theta, Vector& g_bar, FaultWord& faults) const {
    Vector q_bar;
    return link_position_and_gravity(theta, q_bar, g_bar, faults);
  }

  // θ_d = q_d + K⁻¹ g(q_d) (exact, no iteration).
  Status motor_reference(const Vector& q_d, Vector& theta_d, FaultWord& faults) const {
    // Needs K only: a failed contraction condition (kIllConditioned alone) does not stop it.
    if ((param_bits_ & fault::kBadGain) != 0u) return contract::fail(param_bits_, status_, faults);
    if (contract::gate_finite(checks::all_finite(q_d), faults) != Status::kOk) return Status::kInvalidInput;
    Vector g;
    Robot::gravity_torque(q_d, g);
    theta_d = q_d + inv_stiffness_.cwiseProduct(g);
    return Status::kOk;
  }

  // The model's constants converted to S at compile time: a runtime double -> float
  // conversion is software double arithmetic on single-precision FPUs (Cortex-M4F).
  template <std::size_t M>
  static constexpr std::array<S, M> to_scalar(const std::array<double, M>& a) {
    std::array<S, M> out{};
    for (std::size_t i = 0; i < M; ++i) out[i] = static_cast<S>(a[i]);
    return out;
  }
  template <std::size_t M>
  static constexpr std::array<std::array<S, 3>, M> to_scalar(const std::array<std::array<double, 3>, M>& a) {
    std::array<std::array<S, 3>, M> out{};
    for (std::size_t i = 0; i < M; ++i) out[i] = to_scalar(a[i]);
    return out;
  }

  // The model's row-sum bound G_i = Σ_j G_ij (header); false for a prismatic joint.
  static bool model_gradient_row_bound(Vector& row_bound) {
    static constexpr std::array<S, static_cast<std::size_t>(kDof)> kMass = to_scalar(Robot::kBodyMass);
    static constexpr std::array<std::array<S, 3>, static_cast<std::size_t>(kDof)> kCom = to_scalar(Robot::kBodyCom);
    static constexpr std::array<S, 3> kGravity = to_scalar(Robot::kGravity);
    row_bound.setZero();
    bool revolute = true;
    for (int j = 0; j < kDof; ++j) revolute = revolute && Robot::kJointTypes[static_cast<std::size_t>(j)] == JointType::kRevolute;
    // Segment lengths |o_{l+1} − o_l| are configuration independent (rigid body l).
    typename Robot::template BodyPoses<S> poses;
    Robot::forward_kinematics(typename Robot::template Vector<S>(Robot::template Vector<S>::Zero()), poses);
    std::array<S, static_cast<std::size_t>(kDof)> segment{};  // S throughout: no software double on single-precision targets
    for (int l = 0; l + 1 < kDof; ++l) segment[static_cast<std::size_t>(l)] = (poses[static_cast<std::size_t>(l + 1)].p - poses[static_cast<std::size_t>(l)].p).norm();
    const S g_norm = Eigen::Matrix<S, 3, 1>(kGravity[0], kGravity[1], kGravity[2]).norm();
    for (int i = 0; i < kDof; ++i) {
      S row = S(0);
      for (int j = 0; j < kDof; ++j) {
        const int a = i > j ? i : j;
        S entry = S(0);
        for (int k = a; k < kDof; ++k) {
          const auto& com = kCom[static_cast<std::size_t>(k)];
          S d = Eigen::Matrix<S, 3, 1>(com[0], com[1], com[2]).norm();
          for (int l = a; l < k; ++l) d += segment[static_cast<std::size_t>(l)];
          entry += kMass[static_cast<std::size_t>(k)] * d;
        }
        row += g_norm * entry;
      }
      row_bound(i) = row;
    }
    return revolute;
  }

 private:
  static bool gradient_row_bound(const Params& params, Vector& row_bound) {
    if (params.gravity_gradient_bound_Nm_per_rad > S(0) && scalar::isfinite(params.gravity_gradient_bound_Nm_per_rad)) {
      row_bound = Vector::Constant(params.gravity_gradient_bound_Nm_per_rad);
      return true;
    }
    return model_gradient_row_bound(row_bound);
  }

  Params params_;
  Vector inv_stiffness_ = Vector::Zero();
  S contraction_ = S(0);
  Status status_ = Status::kInvalidParameter;
  std::uint32_t param_bits_ = fault::kBadGain;
};

}  // namespace momenta
