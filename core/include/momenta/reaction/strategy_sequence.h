// Momenta — sequences of reaction strategies (seed: "Reaction strategies specific for elastic
// joint robots", "further possible reaction strategies ... sequence of strategies (e.g., 4 + 2)").
//
// The seed numbers the strategies 0 none, 1 stop, 2 floating (τ_J,d = ḡ(θ), K_P = 0),
// 3 reflex torque (τ_J,d = K_R r_EJ + ḡ(θ)), 4 admittance (θ̇_d = K_R,θ r_EJ); "4 + 2" is
// first the admittance reaction (the motor retracts along the elastic residual) and then
// floating (the arm is left in zero gravity where the retraction brought it).
// lecture_strategy() maps those numbers onto `Strategy` (strategies.h), for a rigid arm
// (2 → kZeroGravity, 3 → kReflex: the rigid counterparts of τ = g, τ = K_R r + g) or an
// elastic one.
//
// When does a phase end? The seed names the sequence but does not say; two rules are offered:
//   kAfterTime      after duration_s in the phase (a fixed retraction time, as a reflex is
//                   a short motion)
//   kResidualBelow  once ‖r‖∞ < residual_below_Nm has held for quiet_time_s (the contact
//                   force has gone: the residual is a first-order filtered τ_K, seed
//                   "Momentum-based isolation", so it falls below a level 1/K_I·ln(r₀/level)
//                   after the contact ends)
// The last phase holds until the operator acknowledges (reaction_manager.h release rules).
// A sequence is a reaction: kNone, kTimeScaling and kCollaboration (which have release rules
// of their own) are refused as phases (kBadThreshold).
#pragma once

#include <momenta/faults.h>
#include <momenta/input_checks.h>
#include <momenta/reaction/strategies.h>
#include <momenta/scalar.h>

#include <array>
#include <cstdint>

namespace momenta {

enum class SequenceTransition : std::uint8_t { kAfterTime = 0, kResidualBelow = 1 };

inline const char* to_string(SequenceTransition t) {
  return t == SequenceTransition::kAfterTime ? "after_time" : t == SequenceTransition::kResidualBelow ? "residual_below"
                                                                                                     : "invalid";
}

// The seed's strategy number (0..4) as a Strategy; false for any other number.
inline bool lecture_strategy(int number, bool elastic_joints, Strategy& out) {
  switch (number) {
    case 0: out = Strategy::kNone; return true;
    case 1: out = Strategy::kStopHold; return true;
    case 2: out = elastic_joints ? Strategy::kFloating : Strategy::kZeroGravity; return true;
    case 3: out = elastic_joints ? Strategy::kReflexTorque : Strategy::kReflex; return true;
    case 4: out = Strategy::kAdmittance; return elastic_joints;  // no rigid counterpart
    default: return false;
  }
}

template <class S = double>
struct StrategySequence {
  static constexpr int kMaxPhases = 4;
  struct Phase {
    Strategy strategy = Strategy::kNone;
    SequenceTransition until = SequenceTransition::kAfterTime;  // how this phase ends (not the last)
    S duration_s = S(0);          // kAfterTime: > 0
    S residual_below_Nm = S(0);   // kResidualBelow: > 0
    S quiet_time_s = S(0);        // kResidualBelow: >= 0
  };
  std::array<Phase, kMaxPhases> phases{};
  int count = 0;  // 0: no sequence (the portfolio's single strategies)

  bool active() const { return count > 0; }
  bool uses(Strategy s) const {
    bool used = false;
    for (int i = 0; i < count && i < kMaxPhases; ++i) used = used || phases[static_cast<std::size_t>(i)].strategy == s;
    return used;
  }
  // count in [0, kMaxPhases]; no phase kNone/kTimeScaling/kCollaboration; each phase but the
  // last with its transition's parameter > 0 (quiet time >= 0). kBadThreshold otherwise.
  Status validate(FaultWord* faults = nullptr) const {
    bool ok = count >= 0 && count <= kMaxPhases;
    for (int i = 0; ok && i < count; ++i) {
      const Phase& p = phases[static_cast<std::size_t>(i)];
      ok = p.strategy != Strategy::kNone && p.strategy != Strategy::kTimeScaling &&
           p.strategy != Strategy::kCollaboration && static_cast<int>(p.strategy) < kStrategyCount;
      if (!ok || i == count - 1) continue;
      if (p.until == SequenceTransition::kAfterTime) {
        ok = checks::positive_finite(p.duration_s);
      } else if (p.until == SequenceTransition::kResidualBelow) {
        ok = checks::positive_finite(p.residual_below_Nm) && checks::non_negative_finite(p.quiet_time_s);
      } else {
        ok = false;
      }
    }
    if (!ok && faults != nullptr) faults->set(fault::kBadThreshold);
    return ok ? Status::kOk : Status::kInvalidParameter;
  }
};

// Where a running sequence is: which phase, and for how long its end condition has held.
template <class S = double>
class SequenceCursor {
 public:
  void start() {
    index_ = 0;
    time_in_phase_s_ = S(0);
    quiet_s_ = S(0);
  }
  int index() const { return index_; }
  S time_in_phase_s() const { return time_in_phase_s_; }

  // One cycle of dt_s with the residual's ‖r‖∞; true when the phase ended and index() moved
  // on to the next one (never past the last).
  bool step(const StrategySequence<S>& seq, S dt_s, S residual_inf_Nm) {
    if (index_ >= seq.count - 1) return false;
    const typename StrategySequence<S>::Phase& p = seq.phases[static_cast<std::size_t>(index_)];
    time_in_phase_s_ += dt_s;
    bool done = false;
    if (p.until == SequenceTransition::kAfterTime) {
      done = !(time_in_phase_s_ < p.duration_s);
    } else {
      quiet_s_ = residual_inf_Nm < p.residual_below_Nm ? quiet_s_ + dt_s : S(0);
      done = residual_inf_Nm < p.residual_below_Nm && !(quiet_s_ < p.quiet_time_s);
    }
    if (!done) return false;
    ++index_;
    time_in_phase_s_ = S(0);
    quiet_s_ = S(0);
    return true;
  }

 private:
  int index_ = 0;
  S time_in_phase_s_ = S(0), quiet_s_ = S(0);
};

}  // namespace momenta
