// momenta-sil — phase-dependent thresholds (seed "Collision detection experiment": model
// errors enter the residual with the acceleration; core detection/collision_detector.h keeps
// a `cruising` and an `accelerating` threshold set and derives the phase from the desired
// acceleration: accelerating while ‖q̈_d‖₂ >= accelerating_qdd_norm, held phase_hold_samples).
//
//   detector.accelerating  {"contact_scale", "collision_scale" (>= 1: the accelerating set =
//                           scale x the cruising thresholds), "qdd_norm_rad_s2" (> 0),
//                           "hold_s" (>= 0)}
//   expect.phase_thresholds {"min_cruising_only_false_positives", "max_cruising_only_false_positives",
//                            "min_accelerating_s"}
// With the block the run's detection is a CollisionDetector on the momentum residual updated
// with the reference's q̈_d (update_with_desired_acceleration) instead of the pipeline's
// always-cruising one; beside it a shadow detector with the cruising thresholds in every
// phase counts the false positives the phase switch avoided (rising edges outside every
// contact episode, after detector.ignore_before_s). Rigid, torque-controlled arms only.
#pragma once

#include <momenta/detection/collision_detector.h>
#include <momenta/detection/isolation.h>
#include <momenta/faults.h>

#include <nlohmann/json_fwd.hpp>

#include <cmath>
#include <optional>
#include <string>
#include <vector>

namespace momenta::sil_runner {

struct PhaseThresholdSpec {
  bool enabled = false;
  double contact_scale = 1.0, collision_scale = 1.0, qdd_norm_rad_s2 = 1.0, hold_s = 0.0;
};

struct PhaseThresholdExpect {
  std::optional<int> min_cruising_only_false_positives, max_cruising_only_false_positives;
  std::optional<double> min_accelerating_s;
};

struct PhaseThresholdResult {
  bool enabled = false;
  int cruising_only_false_positives = 0;
  double accelerating_s = 0.0;
};

void read_phase_threshold_spec(const nlohmann::json& v, const std::string& file, const std::string& path,
                               PhaseThresholdSpec& out, std::vector<std::string>& errors);
void read_phase_threshold_expect(const nlohmann::json& v, const std::string& file, PhaseThresholdExpect& out,
                                 std::vector<std::string>& errors);
void evaluate_phase_thresholds(const PhaseThresholdExpect& e, const PhaseThresholdResult& r, bool enabled,
                               std::vector<std::string>& failed);
void add_phase_threshold_summary(const PhaseThresholdResult& r, nlohmann::ordered_json& summary);

template <class Robot>
class PhaseThresholds {
 public:
  using V = typename Robot::template Vector<double>;
  using Detector = CollisionDetector<Robot>;

  // dp: the run's (cruising = accelerating) parameters; false with `error` when rejected.
  bool init(const PhaseThresholdSpec& spec, const typename Detector::Params& dp, double T, std::string& error) {
    enabled_ = spec.enabled;
    if (!enabled_) return true;
    typename Detector::Params p = dp;
    p.accelerating.contact = spec.contact_scale * dp.cruising.contact;
    p.accelerating.collision = spec.collision_scale * dp.cruising.collision;
    p.accelerating_qdd_norm = spec.qdd_norm_rad_s2;
    p.phase_hold_samples = static_cast<int>(std::lround(spec.hold_s / T));
    typename Detector::Params shadow = dp;
    shadow.accelerating = shadow.cruising;
    if (phased_.set_params(p) != Status::kOk || cruising_only_.set_params(shadow) != Status::kOk) {
      error = "detector.accelerating: CollisionDetector rejected the accelerating thresholds";
      return false;
    }
    T_ = T;
    return true;
  }
  bool enabled() const { return enabled_; }

  // One cycle on the momentum residual r and the reference's q̈_d: replaces d by the
  // phase-aware verdict (counted updates via `count`).
  template <class Count>
  void update(const V& r, const V& qdd_desired, typename Detector::Output& d, FaultWord& faults, Count&& count,
              PhaseThresholdResult& res) {
    if (!enabled_) return;
    res.enabled = true;
    count(phased_.update_with_desired_acceleration(r, 0.0, qdd_desired, faults));
    count(cruising_only_.update(r, MotionPhase::kCruising, faults));
    d = phased_.output();
    if (d.phase == MotionPhase::kAccelerating) res.accelerating_s += T_;
  }
  // After the episode bookkeeping: a shadow onset outside every episode is a false positive
  // the cruising-only thresholds would have raised.
  void count_shadow(bool counted_outside_episodes, PhaseThresholdResult& res) {
    if (!enabled_) return;
    const bool now = cruising_only_.output().detected;
    if (now && !shadow_was_ && counted_outside_episodes) ++res.cruising_only_false_positives;
    shadow_was_ = now;
  }

 private:
  bool enabled_ = false, shadow_was_ = false;
  double T_ = 1e-3;
  Detector phased_, cruising_only_;
};

}  // namespace momenta::sil_runner
