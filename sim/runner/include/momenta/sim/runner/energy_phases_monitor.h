// momenta-sil — per-cycle bookkeeping of the scenario's phases and of the energy residual σ
// (energy_phases.h says what is recorded). Used by run.cpp's loop, once per control cycle,
// after the momentum detector.
#pragma once

#include <momenta/residuals/energy_residual.h>
#include <momenta/sim/runner/energy_phases.h>
#include <momenta/sim/runner/scenario.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace momenta::sil_runner {

template <class Robot>
class PhaseMonitor {
 public:
  using V = typename Robot::template Vector<double>;

  // Configures σ (when the scenario enables it) and the phase windows. false + error when
  // the core EnergyResidual rejects its parameters.
  bool init(const Scenario& s, std::string& error) {
    energy_ = s.energy_residual;
    phases_ = s.phases;
    results_.assign(phases_.size(), PhaseResult{});
    for (std::size_t i = 0; i < phases_.size(); ++i) {
      results_[i].name = phases_[i].name;
      results_[i].t_start_s = phases_[i].t_start_s;
      results_[i].t_end_s = phases_[i].t_end_s;
    }
    if (!energy_.enabled) return true;
    const EnergyForm form = energy_.form == EnergyResidualForm::kKinetic ? EnergyForm::kKineticEnergy : EnergyForm::kTotalEnergy;
    auto p = EnergyResidual<Robot>::Params::uniform(energy_.gain_per_s, residual_detail::kDefaultMaxPositionStep, form);
    FaultWord faults;
    if (sigma_.set_params(p) != Status::kOk || p.validate(&faults) != Status::kOk) {
      error = "energy_residual: EnergyResidual rejected gain_per_s = " + std::to_string(energy_.gain_per_s) +
              " (fault word " + std::to_string(faults.raw) + ")";
      return false;
    }
    sigma_.reset();
    return true;
  }

  // σ update with the inputs of the momentum residual (the same known torque, e.g. an
  // identified payload). Returns the core status (the caller counts rejections).
  Status update_sigma(const V& q_m, const V& v, const V& tau_held, const V& known_tau, double dt_s,
                      FaultWord& faults) {
    if (!energy_.enabled) return Status::kOk;
    return sigma_.update(q_m, v, tau_held, known_tau, dt_s, faults);
  }
  double sigma() const { return energy_.enabled ? sigma_.residual() : 0.0; }
  bool sigma_over_threshold() const { return energy_.enabled && std::fabs(sigma()) >= energy_.threshold_W; }

  // Phase statistics of this sample (t: control-cycle time).
  void record(double t, double dt_s, bool r_detected, bool false_positive_onset, double residual_ratio,
              const V& qd_true) {
    for (std::size_t i = 0; i < phases_.size(); ++i) {
      if (t < phases_[i].t_start_s || t >= phases_[i].t_end_s) continue;
      PhaseResult& p = results_[i];
      ++p.samples;
      if (r_detected && !p.r_detected) {
        p.r_detected = true;
        p.t_r_detect_s = t;
      }
      if (sigma_over_threshold() && !p.sigma_detected) {
        p.sigma_detected = true;
        p.t_sigma_detect_s = t;
      }
      p.false_positives += false_positive_onset ? 1 : 0;
      p.detected_s += r_detected ? dt_s : 0.0;
      p.max_abs_sigma_W = std::max(p.max_abs_sigma_W, std::fabs(sigma()));
      p.max_residual_ratio = std::max(p.max_residual_ratio, residual_ratio);
      p.max_speed_rad_s = std::max(p.max_speed_rad_s, qd_true.cwiseAbs().maxCoeff());
    }
  }

  // Extra trace columns (appended after the runner's own).
  void trace_columns(std::vector<std::string>& c) const {
    if (energy_.enabled) c.insert(c.end(), {"sigma_W", "sigma_threshold_W"});
  }
  void trace_row(std::vector<double>& row) const {
    if (!energy_.enabled) return;
    row.push_back(sigma());
    row.push_back(energy_.threshold_W);
  }

  const std::vector<PhaseResult>& results() const { return results_; }

 private:
  EnergyResidualSpec energy_;
  std::vector<PhaseSpec> phases_;
  std::vector<PhaseResult> results_;
  EnergyResidual<Robot> sigma_;
};

}  // namespace momenta::sil_runner
