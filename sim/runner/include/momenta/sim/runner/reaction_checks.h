// momenta-sil — strategy sequences, the impedance reaction, and what a scenario can check
// about the reaction's motion (issue 15 items 5 and 7; core reaction/strategy_sequence.h,
// reaction/impedance_reaction.h, reaction/time_scaling.h):
//
//   reaction.sequence   [{"strategy": NAME or the seed's number 0..4, "until": "after_time" |
//                         "residual_below", "duration_s", "residual_below_Nm", "quiet_time_s"}, ...]
//                       (the first phase must be a strategy the portfolio latches)
//   reaction.impedance  {"stiffness_Nm_rad", "damping_Nms_rad", "inertia_kgm2" (0: no inertia
//                         shaping), "retract_rad_per_Nm"}: numbers (every joint) or per-joint arrays
//   expect.sequence     [{"strategy", "min_duration_s", "max_duration_s"}, ...]: the phases the
//                       run went through, in order, with their durations (the last one lasts
//                       until the end of the run)
//   expect.floating     {"window_s", "max_speed_rad_s", "max_drift_rad"}: in zero gravity /
//                       floating, over the last window_s of the run: max |q̇_j| and max |q_j − q_j(start
//                       of the window)|
//   expect.impedance    {"max_deflection_error_rad", "min_deflection_rad"}: at the end of the
//                       run, max_j |q_j − q_r,j − τ_ext,j / K_d,j| (τ_ext the plant's true external torque)
//                       and the deflection max_j |q_j − q_r,j| that error is compared with
//   expect.time_scaling {"min_rate", "max_rate" (bounds on the lowest ṡ reached), "max_path_error_rad",
//                        "min_end_delay_s", "max_end_delay_s"}: the path error is the distance of the
//                       measured q from the joint path's curve {q0 + (q_goal − q0) σ, σ ∈ [0, 1]}
//                       (joint_quintic: a straight segment in joint space, whatever the timing), the
//                       end delay is when s reached the path's end minus when the nominal timing did
//
// Parsing takes the JSON value (nlohmann) and appends "FILE: key.path: reason" lines; scenario
// keys are enums from the start (Strategy, SequenceTransition). Host tool code.
#pragma once

#include <momenta/reaction/strategies.h>
#include <momenta/reaction/strategy_sequence.h>

#include <nlohmann/json_fwd.hpp>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

namespace momenta::sil_runner {

struct SequencePhaseSpec {
  Strategy strategy = Strategy::kNone;
  SequenceTransition until = SequenceTransition::kAfterTime;
  double duration_s = 0.0, residual_below_Nm = 0.0, quiet_time_s = 0.0;
};

struct ImpedanceSpec {
  bool given = false;
  std::vector<double> stiffness_Nm_rad, damping_Nms_rad, inertia_kgm2, retract_rad_per_Nm;  // per joint
};

struct ReactionChecksExpect {
  struct Phase {
    Strategy strategy = Strategy::kNone;
    std::optional<double> min_duration_s, max_duration_s;
  };
  std::vector<Phase> sequence;  // empty: not checked
  double floating_window_s = 0.5;
  std::optional<double> floating_max_speed_rad_s, floating_max_drift_rad;
  std::optional<double> impedance_max_deflection_error_rad, impedance_min_deflection_rad;
  std::optional<double> ts_min_rate, ts_max_rate, ts_max_path_error_rad, ts_min_end_delay_s, ts_max_end_delay_s;
};

struct ReactionChecksResult {
  struct Phase {
    Strategy strategy = Strategy::kNone;
    double t_enter_s = 0.0, duration_s = 0.0;
  };
  std::vector<Phase> phases;  // strategies the reaction went through (latched), in order
  bool floating_seen = false;
  double floating_max_speed_rad_s = -1.0, floating_max_drift_rad = -1.0;  // over the last window
  bool impedance_seen = false;
  double impedance_deflection_error_rad = -1.0, impedance_deflection_rad = -1.0;
  bool time_scaling_seen = false;
  double ts_min_rate = 1.0, ts_max_path_error_rad = 0.0;
  bool ts_end_reached = false;
  double ts_end_delay_s = 0.0;  // when ts_end_reached
};

// reaction.sequence / reaction.impedance (`path` = "reaction.sequence" ...). elastic: the
// drive can run the elastic strategies (plant.elastic + controller elastic_pd) — a phase
// must fit the drive like the portfolio's strategies.
void read_reaction_sequence(const nlohmann::json& v, const std::string& file, const std::string& path, bool elastic,
                            std::vector<SequencePhaseSpec>& out, std::vector<std::string>& errors);
void read_reaction_impedance(const nlohmann::json& v, const std::string& file, const std::string& path, int dof,
                             ImpedanceSpec& out, std::vector<std::string>& errors);
// expect.sequence / floating / impedance / time_scaling, each may be null (absent).
void read_reaction_checks_expect(const nlohmann::json* sequence, const nlohmann::json* floating,
                                 const nlohmann::json* impedance, const nlohmann::json* time_scaling,
                                 const std::string& file, ReactionChecksExpect& out, std::vector<std::string>& errors);

void evaluate_reaction_checks(const ReactionChecksExpect& e, const ReactionChecksResult& r,
                              std::vector<std::string>& failed);
void add_reaction_checks_summary(const ReactionChecksResult& r, nlohmann::ordered_json& summary);

// Per-cycle observer (run.cpp): strategy entries and the motion figures above.
template <int N>
class ReactionChecksMonitor {
 public:
  // path_q0/path_q1: the joint_quintic's ends (empty: no path error), nominal_end_s: the time
  // the nominal timing reaches the path's end (t_start + duration), window_s: expect.floating.
  void init(const std::vector<double>& path_q0, const std::vector<double>& path_q1, double nominal_end_s,
            double window_s, double duration_s) {
    path_ = path_q0.size() == static_cast<std::size_t>(N) && path_q1.size() == static_cast<std::size_t>(N);
    for (int j = 0; path_ && j < N; ++j) {
      q0_[j] = path_q0[static_cast<std::size_t>(j)];
      dq_[j] = path_q1[static_cast<std::size_t>(j)] - q0_[j];
    }
    nominal_end_s_ = nominal_end_s;
    window_start_s_ = duration_s - window_s;
  }

  // One cycle: t, the strategy in force (kNone when not latched), measured q and true q̇,
  // the time-scaling state (s, ṡ, at the path's end), whether the manager uses time scaling.
  void observe(double t, Strategy strategy, bool latched, const double* q, const double* qd, double s_dot,
               bool at_path_end, bool uses_time_scaling, ReactionChecksResult& r) {
    const Strategy now = latched ? strategy : Strategy::kNone;
    if (now != last_ && now != Strategy::kNone) r.phases.push_back({now, t, 0.0});
    if (!r.phases.empty() && now == r.phases.back().strategy) r.phases.back().duration_s = t - r.phases.back().t_enter_s;
    last_ = now;
    const bool floating = now == Strategy::kZeroGravity || now == Strategy::kFloating;
    if (floating && t >= window_start_s_) {
      if (!window_open_) {
        for (int j = 0; j < N; ++j) q_window_[j] = q[j];
        window_open_ = true;
        r.floating_max_speed_rad_s = 0.0;
        r.floating_max_drift_rad = 0.0;
      }
      r.floating_seen = true;
      for (int j = 0; j < N; ++j) {
        r.floating_max_speed_rad_s = std::max(r.floating_max_speed_rad_s, std::fabs(qd[j]));
        r.floating_max_drift_rad = std::max(r.floating_max_drift_rad, std::fabs(q[j] - q_window_[j]));
      }
    } else if (!floating) {
      window_open_ = false;
    }
    if (uses_time_scaling) {
      r.time_scaling_seen = r.time_scaling_seen || now == Strategy::kTimeScaling;
      r.ts_min_rate = std::min(r.ts_min_rate, s_dot);
      if (path_) r.ts_max_path_error_rad = std::max(r.ts_max_path_error_rad, distance_to_path(q));
      if (at_path_end && !r.ts_end_reached) {
        r.ts_end_reached = true;
        r.ts_end_delay_s = t - nominal_end_s_;
      }
    }
  }

  // At the end of the run: the impedance's static deflection against K_d⁻¹ τ_ext.
  void finish_impedance(const double* q, const double* q_rest, const double* tau_ext, const double* stiffness,
                        ReactionChecksResult& r) const {
    r.impedance_seen = last_ == Strategy::kImpedance;
    if (!r.impedance_seen) return;
    r.impedance_deflection_error_rad = 0.0;
    r.impedance_deflection_rad = 0.0;
    for (int j = 0; j < N; ++j) {
      const double deflection = q[j] - q_rest[j];
      r.impedance_deflection_rad = std::max(r.impedance_deflection_rad, std::fabs(deflection));
      r.impedance_deflection_error_rad =
          std::max(r.impedance_deflection_error_rad, std::fabs(deflection - tau_ext[j] / stiffness[j]));
    }
  }

 private:
  // Distance from q to the segment q0 + dq σ, σ ∈ [0, 1] (Euclidean, joint space).
  double distance_to_path(const double* q) const {
    double num = 0.0, den = 0.0;
    for (int j = 0; j < N; ++j) {
      num += (q[j] - q0_[j]) * dq_[j];
      den += dq_[j] * dq_[j];
    }
    const double sigma = den > 0.0 ? std::min(1.0, std::max(0.0, num / den)) : 0.0;
    double d2 = 0.0;
    for (int j = 0; j < N; ++j) {
      const double e = q[j] - (q0_[j] + sigma * dq_[j]);
      d2 += e * e;
    }
    return std::sqrt(d2);
  }

  bool path_ = false, window_open_ = false;
  double q0_[N] = {}, dq_[N] = {}, q_window_[N] = {};
  double nominal_end_s_ = 0.0, window_start_s_ = 0.0;
  Strategy last_ = Strategy::kNone;
};

}  // namespace momenta::sil_runner
