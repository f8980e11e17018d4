// Momenta — Cartesian task preservation on a redundant arm (seed: "Use of kinematic
// redundancy", "Dynamically consistent solution", "Cartesian task preservation": "preserve
// the whole Cartesian task reacting to collisions by using only self-motions in the joint
// space; if the residual (∝ contact force) grows too large, orientation is relaxed first
// and then, if necessary, the full task is abandoned"; idle ⇔ relax ⇔ abort, Magrini & De
// Luca 2017).
//
// Reaction torque:  τ = τ_task + N K_R r,   N = I − Jᵀ Λ J M⁻¹ (control/null_space.h),
// where τ_task is the nominal task controller's torque (it includes g(q), e.g.
// CartesianImpedance). J M⁻¹ N = 0, so the reflex adds NO task acceleration: the tip keeps
// its task while the arm yields in its self-motions.
//
// Supervisor (hysteresis on the residual norm ‖r‖ and the task position error ‖e_p‖):
//   kIdle   full 6D task kept: N from all six rows;
//   kRelax  orientation dropped: N from the three linear rows only (a larger null space,
//           so more of the reflex passes);
//   kAbort  task abandoned: plain reflex τ = K_R r + g(q) (priority to safety).
//   idle  → relax  when ‖r‖ >= relax_on_Nm
//   relax → abort  when ‖r‖ >= abort_on_Nm or ‖e_p‖ >= abort_task_error_m
//   abort → relax  when ‖r‖ <  abort_off_Nm and ‖e_p‖ < abort_task_error_off_m
//   relax → idle   when ‖r‖ <  relax_off_Nm
// One transition per cycle at most (idle → abort takes two cycles: the relax state is a
// real step). The thresholds must satisfy relax_off < relax_on <= abort_on, abort_off <
// abort_on, abort_task_error_off < abort_task_error.
// The caller should drop its own orientation stiffness in kRelax/kAbort (state()).
#pragma once

#include <momenta/control/joint_controllers.h>
#include <momenta/control/null_space.h>
#include <momenta/contract.h>
#include <momenta/faults.h>
#include <momenta/input_checks.h>
#include <momenta/reaction/strategies.h>
#include <momenta/robot_types.h>
#include <momenta/scalar.h>

#include <Eigen/Core>

#include <cstdint>

namespace momenta {

enum class TaskSupervisorState : std::uint8_t { kIdle = 0, kRelax = 1, kAbort = 2 };

inline const char* to_string(TaskSupervisorState s) {
  switch (s) {
    case TaskSupervisorState::kIdle: return "idle";
    case TaskSupervisorState::kRelax: return "relax";
    case TaskSupervisorState::kAbort: return "abort";
  }
  return "invalid";
}

template <class Robot, class S = double>
class TaskPreservingReflex {
 public:
  MOMENTA_ROBOT_TYPES(Robot, S);
  using Jacobian = typename Robot::template Jacobian<S>;

  struct Params {
    Vector reflex_gain = Vector::Zero();  // K_R > 0
    S relax_on_Nm = S(0), relax_off_Nm = S(0);
    S abort_on_Nm = S(0), abort_off_Nm = S(0);
    S abort_task_error_m = S(0), abort_task_error_off_m = S(0);
    S projection_damping = S(0);                 // λ >= 0
    S min_pivot = scalar::from_double<S>(1e-9);  // > 0
    Vector torque_limit_Nm = control_detail::model_torque_limit<Robot, S>();

    // kOk; kInvalidParameter with kBadGain (gains) and/or kBadThreshold (ordering).
    Status validate(FaultWord* faults = nullptr) const {
      std::uint32_t bits = 0;
      if (!control_detail::all_positive_finite(reflex_gain) || !checks::non_negative_finite(projection_damping) ||
          !checks::positive_finite(min_pivot) || !control_detail::all_positive_finite(torque_limit_Nm))
        bits |= fault::kBadGain;
      bool ok = checks::positive_finite(relax_on_Nm) && checks::positive_finite(relax_off_Nm) &&
                checks::positive_finite(abort_on_Nm) && checks::positive_finite(abort_off_Nm) &&
                checks::positive_finite(abort_task_error_m) && checks::positive_finite(abort_task_error_off_m);
      ok = ok && relax_off_Nm < relax_on_Nm && !(abort_on_Nm < relax_on_Nm) && abort_off_Nm < abort_on_Nm &&
           abort_task_error_off_m < abort_task_error_m;
      if (!ok) bits |= fault::kBadThreshold;
      return contract::report(bits, faults);
    }
  };

  explicit TaskPreservingReflex(const Params& params = Params{}) { set_params(params); }
  Status set_params(const Params& params, FaultWord* faults = nullptr) {
    return contract::store_params(params_, param_bits_, params, faults);
  }
  const Params& params() const { return params_; }
  void reset() { state_ = TaskSupervisorState::kIdle; }
  TaskSupervisorState state() const { return state_; }

  // Advances the supervisor on ‖r‖ and ‖e_p‖ (cannot fail for finite inputs; non-finite
  // inputs go to kAbort: the safe side).
  void update_supervisor(S residual_norm_Nm, S task_error_m) {
    const bool finite = scalar::isfinite(residual_norm_Nm) && scalar::isfinite(task_error_m);
    if (!finite) {
      state_ = TaskSupervisorState::kAbort;
      return;
    }
    switch (state_) {
      case TaskSupervisorState::kIdle:
        if (!(residual_norm_Nm < params_.relax_on_Nm)) state_ = TaskSupervisorState::kRelax;
        break;
      case TaskSupervisorState::kRelax:
        if (!(residual_norm_Nm < params_.abort_on_Nm) || !(task_error_m < params_.abort_task_error_m))
          state_ = TaskSupervisorState::kAbort;
        else if (residual_norm_Nm < params_.relax_off_Nm)
          state_ = TaskSupervisorState::kIdle;
        break;
      case TaskSupervisorState::kAbort:
        if (residual_norm_Nm < params_.abort_off_Nm && task_error_m < params_.abort_task_error_off_m)
          state_ = TaskSupervisorState::kRelax;
        break;
    }
  }

  // One cycle: supervisor on (‖r‖, task_error_m), then the torque for its state. tau_task:
  // the nominal task torque (with g). kIllConditioned from the projection (near a
  // singularity): falls back to the plain reflex (abort) for this cycle, fault bit set.
  Status compute(const Vector& q, const Vector& residual_Nm, const Vector& tau_task_Nm, S task_error_m,
                 Command<Robot, S>& out, FaultWord& faults) {
    const Status gate =
        contract::gate_params_finite(param_bits_,
                                     checks::all_finite(q) && checks::all_finite(residual_Nm) &&
                                         checks::all_finite(tau_task_Nm) && scalar::isfinite(task_error_m),
                                     faults);
    if (gate != Status::kOk) return gate;
    update_supervisor(residual_Nm.norm(), task_error_m);
    const Vector reflex_torque = params_.reflex_gain.cwiseProduct(residual_Nm);
    Status status = Status::kOk;
    out.kind = Command<Robot, S>::kTorque;
    if (state_ != TaskSupervisorState::kAbort) {
      Jacobian J;
      Robot::tip_jacobian(q, J);
      const std::uint8_t rows = state_ == TaskSupervisorState::kIdle ? task_rows::kFull : task_rows::kLinear;
      status = projection_.compute(q, J, rows, params_.projection_damping, params_.min_pivot, faults);
      if (status == Status::kOk) {
        out.value = tau_task_Nm + projection_.projector * reflex_torque;
        control_detail::clamp_symmetric(out.value, params_.torque_limit_Nm);
        return Status::kOk;
      }
    }
    Vector g;
    Robot::gravity_torque(q, g);
    out.value = reflex_torque + g;
    control_detail::clamp_symmetric(out.value, params_.torque_limit_Nm);
    return status;
  }
  // The last projection (N, Λ, masked J, M) for logging and tests.
  const DynamicallyConsistentProjection<Robot, S>& projection() const { return projection_; }

 private:
  Params params_;
  DynamicallyConsistentProjection<Robot, S> projection_;
  TaskSupervisorState state_ = TaskSupervisorState::kIdle;
  std::uint32_t param_bits_ = 0;
};

}  // namespace momenta
