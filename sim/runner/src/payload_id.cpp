// momenta-sil — payload identification: expectation check and summary (payload_id.h).
#include <momenta/sim/runner/payload_id.h>
#include <momenta/sim/runner/text_format.h>

#include <nlohmann/json.hpp>

#include <cstdio>

namespace momenta::sil_runner {
namespace {

using text::fmt;  // text_format.h

}  // namespace

void evaluate_payload_dynamic_expectations(const PayloadExpect& e, const PayloadResult& r, std::vector<std::string>& failed);

void evaluate_payload_expectations(const PayloadExpect& e, const PayloadResult& r, std::vector<std::string>& failed) {
  if (!r.identify) return;
  evaluate_payload_dynamic_expectations(e, r, failed);
  if (e.accepted && *e.accepted != r.accepted) {
    failed.push_back(std::string("payload.accepted: expected ") + (*e.accepted ? "true" : "false") + ", got " +
                     (r.accepted ? "true" : "false") + " (" + r.status + ", " + std::to_string(r.samples) +
                     " samples, excitation " + fmt(r.excitation) + ")");
  }
  if (e.max_mass_error_kg) {
    if (!r.solved) {
      failed.push_back("payload.max_mass_error_kg: the estimate was never solved (apply_at_s after the end?)");
    } else if (r.mass_error_kg > *e.max_mass_error_kg) {
      failed.push_back("payload.max_mass_error_kg: expected <= " + fmt(*e.max_mass_error_kg) + " kg, got " +
                       fmt(r.mass_error_kg) + " kg (estimate " + fmt(r.mass_kg) + ", truth " + fmt(r.true_mass_kg) + ")");
    }
  }
  if (e.max_com_error_mm) {
    if (!r.solved) {
      failed.push_back("payload.max_com_error_mm: the estimate was never solved (apply_at_s after the end?)");
    } else if (r.com_error_mm > *e.max_com_error_mm) {
      failed.push_back("payload.max_com_error_mm: expected <= " + fmt(*e.max_com_error_mm) + " mm, got " +
                       fmt(r.com_error_mm) + " mm");
    }
  }
}

void evaluate_payload_dynamic_expectations(const PayloadExpect& e, const PayloadResult& r, std::vector<std::string>& failed) {
  if (e.max_inertia_error_kgm2) {
    if (!r.dynamic || !r.solved) {
      failed.push_back("payload.max_inertia_error_kgm2: needs the dynamic method's estimate (never solved)");
    } else if (r.inertia_error_kgm2 > *e.max_inertia_error_kgm2) {
      failed.push_back("payload.max_inertia_error_kgm2: expected <= " + fmt(*e.max_inertia_error_kgm2) + " kg m^2, got " +
                       fmt(r.inertia_error_kgm2));
    }
  }
  const double bare = r.velocity_error_rms_bare;
  auto ratio_check = [&](const std::optional<double>& bound, double value, bool max, const char* key) {
    if (!bound) return;
    if (!(bare > 0.0) || value < 0.0) {
      failed.push_back(std::string("payload.") + key + ": the velocity error windows were not covered (bare " + fmt(bare) +
                       ", this " + fmt(value) + " rad/s)");
      return;
    }
    const double ratio = value / bare;
    if (max ? ratio > *bound : ratio < *bound) {
      failed.push_back(std::string("payload.") + key + ": expected " + (max ? "<= " : ">= ") + fmt(*bound) + ", got " +
                       fmt(ratio) + " (" + fmt(value) + " / " + fmt(bare) + " rad/s)");
    }
  };
  ratio_check(e.max_velocity_error_ratio_identified, r.velocity_error_rms_identified, true,
              "max_velocity_error_ratio_identified");
  ratio_check(e.min_velocity_error_ratio_unknown, r.velocity_error_rms_unknown, false, "min_velocity_error_ratio_unknown");
}

void add_payload_summary(const PayloadResult& r, nlohmann::ordered_json& summary) {
  using json = nlohmann::ordered_json;
  if (!r.enabled) return;
  json x;
  x["true_mass_kg"] = r.true_mass_kg;
  x["true_com_m"] = r.true_com_m;
  if (r.identify) {
    x["samples"] = r.samples;
    x["rejected_samples"] = r.rejected_samples;
    x["status"] = r.status;
    x["accepted"] = r.accepted;
    x["estimated_mass_kg"] = r.mass_kg;
    x["estimated_com_m"] = r.com_m;
    x["mass_error_kg"] = r.solved ? json(r.mass_error_kg) : json(nullptr);
    x["com_error_mm"] = r.solved ? json(r.com_error_mm) : json(nullptr);
    x["excitation"] = r.excitation;
    x["fit_rms_Nm"] = r.fit_rms_Nm;
    x["t_model_update_s"] = text::or_null(r.t_applied_s);
    if (r.dynamic) {
      x["method"] = "dynamic";
      x["estimated_inertia_com_kgm2"] = r.inertia_com_kgm2;
      x["inertia_error_kgm2"] = r.solved ? json(r.inertia_error_kgm2) : json(nullptr);
      x["parameters"] = r.pi;
      x["true_parameters"] = r.pi_true;
      x["parameter_sigma"] = r.pi_sigma;
      x["velocity_error_rms_rad_s"] = {{"bare", text::or_null(r.velocity_error_rms_bare)},
                                       {"unknown", text::or_null(r.velocity_error_rms_unknown)},
                                       {"identified", text::or_null(r.velocity_error_rms_identified)}};
    }
  }
  summary["payload"] = x;
}

}  // namespace momenta::sil_runner
