// momenta-sil — payload identification: expectation check and summary (payload_id.h).
#include <momenta/sim/runner/payload_id.h>
#include <momenta/sim/runner/text_format.h>

#include <nlohmann/json.hpp>

#include <cstdio>

namespace momenta::sil_runner {
namespace {

using text::fmt;  // text_format.h

}  // namespace

void evaluate_payload_expectations(const PayloadExpect& e, const PayloadResult& r, std::vector<std::string>& failed) {
  if (!r.identify) return;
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
    x["t_model_update_s"] = r.t_applied_s >= 0.0 ? json(r.t_applied_s) : json(nullptr);
  }
  summary["payload"] = x;
}

}  // namespace momenta::sil_runner
