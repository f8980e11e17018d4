// momenta-sil — reaction sequences, impedance reaction and motion checks: parsing of the
// scenario keys, the expectation check and the summary block (reaction_checks.h).
#include <momenta/sim/runner/reaction_checks.h>
#include <momenta/sim/runner/suite.h>
#include <momenta/sim/runner/text_format.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <initializer_list>
#include <optional>
#include <set>

namespace momenta::sil_runner {
namespace suite {
bool strategy_from_name(const std::string& name, Strategy& out);  // suite.cpp (suite_control.h)
}  // namespace suite
namespace {

using json = nlohmann::json;

using text::fmt;  // text_format.h

struct Out {
  const std::string& file;
  std::vector<std::string>& errors;
  void add(const std::string& path, const std::string& why) const { errors.push_back(file + ": " + path + ": " + why); }
};

// Unknown keys of an object are errors (with the known ones listed: a typo is then obvious).
void only_keys(const json& o, const std::string& path, const std::set<std::string>& known, const Out& out) {
  for (auto it = o.begin(); it != o.end(); ++it) {
    if (known.count(it.key()) != 0) continue;
    std::string list;
    for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
    out.add(path + "." + it.key(), "unknown key (known: " + list + ")");
  }
}

bool number(const json& o, const char* key, const std::string& path, double lo, double hi, bool lo_open, double& x,
            const Out& out) {
  const auto it = o.find(key);
  if (it == o.end()) return false;
  const std::string where = path + "." + key;
  if (!it->is_number() || !std::isfinite(it->get<double>())) {
    out.add(where, "expected a finite number");
    return false;
  }
  const double v = it->get<double>();
  if ((lo_open ? !(v > lo) : !(v >= lo)) || !(v <= hi)) {
    out.add(where, "must be in " + std::string(lo_open ? "(" : "[") + fmt(lo) + ", " + fmt(hi) + "], got " + fmt(v));
    return false;
  }
  x = v;
  return true;
}

bool strategy_of(const json& v, const std::string& where, bool elastic, Strategy& s, const Out& out) {
  if (v.is_number_integer()) {
    const long long n = v.get<long long>();
    if (n < 0 || n > 4 || !lecture_strategy(static_cast<int>(n), elastic, s)) {
      out.add(where, "the seed's strategies are 0..4 (4, admittance, needs an elastic-joint drive), got " + std::to_string(n));
      return false;
    }
    return true;
  }
  if (!v.is_string() || !suite::strategy_from_name(v.get<std::string>(), s)) {
    std::string names;
    for (const auto& n : suite::strategy_names()) names += (names.empty() ? "" : ", ") + n;
    out.add(where, "expected a strategy name (" + names + ") or the seed's number 0..4");
    return false;
  }
  return true;
}

// Per-joint vector: a number (every joint) or an array of dof numbers, each in range.
bool per_joint(const json& o, const char* key, const std::string& path, int dof, double lo, double hi, bool lo_open,
               bool required, std::vector<double>& v, const Out& out) {
  const auto it = o.find(key);
  const std::string where = path + "." + key;
  if (it == o.end()) {
    if (required) out.add(where, "required key missing");
    return false;
  }
  v.clear();
  auto ok = [&](double x) { return std::isfinite(x) && (lo_open ? x > lo : x >= lo) && x <= hi; };
  if (it->is_number()) {
    v.assign(static_cast<std::size_t>(dof), it->get<double>());
  } else if (it->is_array() && it->size() == static_cast<std::size_t>(dof)) {
    for (const auto& x : *it) v.push_back(x.is_number() ? x.get<double>() : std::nan(""));
  } else {
    out.add(where, "expected a number or an array of " + std::to_string(dof) + " numbers");
    return false;
  }
  for (double x : v) {
    if (!ok(x)) {
      out.add(where, "each value must be in " + std::string(lo_open ? "(" : "[") + fmt(lo) + ", " + fmt(hi) + "]");
      return false;
    }
  }
  return true;
}

}  // namespace

void read_reaction_sequence(const json& v, const std::string& file, const std::string& path, bool elastic,
                            std::vector<SequencePhaseSpec>& phases, std::vector<std::string>& errors) {
  const Out out{file, errors};
  if (!v.is_array() || v.empty() || v.size() > static_cast<std::size_t>(StrategySequence<double>::kMaxPhases)) {
    out.add(path, "expected an array of 1.." + std::to_string(StrategySequence<double>::kMaxPhases) + " phases");
    return;
  }
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::string at = path + "[" + std::to_string(i) + "]";
    const json& p = v[i];
    if (!p.is_object()) {
      out.add(at, "expected an object {strategy, until, duration_s | residual_below_Nm, quiet_time_s}");
      continue;
    }
    only_keys(p, at, {"strategy", "until", "duration_s", "residual_below_Nm", "quiet_time_s"}, out);
    SequencePhaseSpec ph;
    if (!p.contains("strategy")) {
      out.add(at + ".strategy", "required key missing");
    } else if (strategy_of(p["strategy"], at + ".strategy", elastic, ph.strategy, out)) {
      const bool is_elastic = needs_elastic_joints(ph.strategy);
      if (is_elastic != elastic && (is_elastic || ph.strategy == Strategy::kReflex || ph.strategy == Strategy::kZeroGravity))
        out.add(at + ".strategy", std::string("'") + to_string(ph.strategy) + "' does not fit this drive (elastic-joint "
                                  "strategies need plant.elastic and controller elastic_pd; reflex/zero_gravity a rigid arm)");
      if (ph.strategy == Strategy::kNone || ph.strategy == Strategy::kTimeScaling || ph.strategy == Strategy::kCollaboration)
        out.add(at + ".strategy", "none, time_scaling and collaboration cannot be phases (they have release rules of their own)");
    }
    const bool last = i + 1 == v.size();
    if (last) {
      if (p.contains("until") || p.contains("duration_s") || p.contains("residual_below_Nm"))
        out.add(at, "the last phase holds until the operator acknowledges: no until/duration_s/residual_below_Nm");
    } else {
      const std::string until = p.contains("until") && p["until"].is_string() ? p["until"].get<std::string>() : "";
      if (until == "after_time") {
        ph.until = SequenceTransition::kAfterTime;
        if (!number(p, "duration_s", at, 0.0, 1e6, true, ph.duration_s, out))
          out.add(at + ".duration_s", "required (> 0) with until = after_time");
      } else if (until == "residual_below") {
        ph.until = SequenceTransition::kResidualBelow;
        if (!number(p, "residual_below_Nm", at, 0.0, 1e6, true, ph.residual_below_Nm, out))
          out.add(at + ".residual_below_Nm", "required (> 0) with until = residual_below");
        number(p, "quiet_time_s", at, 0.0, 1e6, false, ph.quiet_time_s, out);
      } else {
        out.add(at + ".until", "expected \"after_time\" or \"residual_below\" (how this phase ends)");
      }
    }
    phases.push_back(ph);
  }
}

// One number of an expectation block (expect.floating, .impedance, .time_scaling): its key
// and range, and the field it fills: `given` (set only when the key is there) or `value`
// (its default kept when absent).
struct BlockNumber {
  const char* key;
  double lo, hi;
  bool lo_open;
  std::optional<double>* given;
  double* value;
};

// An expectation block of numbers: absent (v == nullptr) is fine; otherwise an object with
// only these keys, each a finite number in its range.
void read_bounds(const json* v, const std::string& path, std::initializer_list<BlockNumber> keys, const Out& out) {
  if (v == nullptr) return;
  std::string list;
  std::set<std::string> known;
  for (const BlockNumber& k : keys) {
    list += (list.empty() ? "" : ", ") + std::string(k.key);
    known.insert(k.key);
  }
  if (!v->is_object()) {
    out.add(path, "expected an object {" + list + "}");
    return;
  }
  only_keys(*v, path, known, out);
  for (const BlockNumber& k : keys) {
    double x = 0.0;
    if (!number(*v, k.key, path, k.lo, k.hi, k.lo_open, x, out)) continue;
    if (k.value != nullptr) *k.value = x;
    if (k.given != nullptr) *k.given = x;
  }
}

void read_reaction_impedance(const json& v, const std::string& file, const std::string& path, int dof,
                             ImpedanceSpec& imp, std::vector<std::string>& errors) {
  const Out out{file, errors};
  if (!v.is_object()) {
    out.add(path, "expected an object {stiffness_Nm_rad, damping_Nms_rad, inertia_kgm2, retract_rad_per_Nm}");
    return;
  }
  only_keys(v, path, {"stiffness_Nm_rad", "damping_Nms_rad", "inertia_kgm2", "retract_rad_per_Nm"}, out);
  imp.given = true;
  per_joint(v, "stiffness_Nm_rad", path, dof, 0.0, 1e7, true, true, imp.stiffness_Nm_rad, out);
  if (!per_joint(v, "damping_Nms_rad", path, dof, 0.0, 1e6, false, false, imp.damping_Nms_rad, out))
    imp.damping_Nms_rad.assign(static_cast<std::size_t>(dof), 0.0);
  if (!per_joint(v, "inertia_kgm2", path, dof, 0.0, 1e4, false, false, imp.inertia_kgm2, out))
    imp.inertia_kgm2.assign(static_cast<std::size_t>(dof), 0.0);
  if (!per_joint(v, "retract_rad_per_Nm", path, dof, 0.0, 10.0, false, false, imp.retract_rad_per_Nm, out))
    imp.retract_rad_per_Nm.assign(static_cast<std::size_t>(dof), 0.0);
  bool any_zero = false, any_positive = false;
  for (double m : imp.inertia_kgm2) (m > 0.0 ? any_positive : any_zero) = true;
  if (any_zero && any_positive)
    out.add(path + ".inertia_kgm2", "all 0 (no inertia shaping) or all > 0 (M_d): a mix is neither law");
}

void read_reaction_checks_expect(const json* sequence, const json* floating, const json* impedance,
                                 const json* time_scaling, const std::string& file, ReactionChecksExpect& e,
                                 std::vector<std::string>& errors) {
  const Out out{file, errors};
  double x = 0.0;
  if (sequence != nullptr) {
    const std::string path = "expect.sequence";
    if (!sequence->is_array() || sequence->empty()) {
      out.add(path, "expected an array of {strategy, min_duration_s, max_duration_s}");
    } else {
      for (std::size_t i = 0; i < sequence->size(); ++i) {
        const std::string at = path + "[" + std::to_string(i) + "]";
        const json& p = (*sequence)[i];
        if (!p.is_object() || !p.contains("strategy")) {
          out.add(at, "expected an object with a strategy");
          continue;
        }
        only_keys(p, at, {"strategy", "min_duration_s", "max_duration_s"}, out);
        ReactionChecksExpect::Phase ph;
        if (!p["strategy"].is_string() || !suite::strategy_from_name(p["strategy"].get<std::string>(), ph.strategy))
          out.add(at + ".strategy", "expected a strategy name");
        if (number(p, "min_duration_s", at, 0.0, 1e7, false, x, out)) ph.min_duration_s = x;
        if (number(p, "max_duration_s", at, 0.0, 1e7, false, x, out)) ph.max_duration_s = x;
        if (ph.min_duration_s && ph.max_duration_s && *ph.min_duration_s > *ph.max_duration_s)
          out.add(at, "min_duration_s is above max_duration_s: no run can pass");
        e.sequence.push_back(ph);
      }
    }
  }
  read_bounds(floating, "expect.floating",
              {{"window_s", 0.0, 1e6, true, nullptr, &e.floating_window_s},
               {"max_speed_rad_s", 0.0, 1e3, false, &e.floating_max_speed_rad_s, nullptr},
               {"max_drift_rad", 0.0, 10.0, false, &e.floating_max_drift_rad, nullptr}},
              out);
  read_bounds(impedance, "expect.impedance",
              {{"max_deflection_error_rad", 0.0, 10.0, false, &e.impedance_max_deflection_error_rad, nullptr},
               {"min_deflection_rad", 0.0, 10.0, false, &e.impedance_min_deflection_rad, nullptr}},
              out);
  read_bounds(time_scaling, "expect.time_scaling",
              {{"min_rate", -1.0, 1.0, false, &e.ts_min_rate, nullptr},
               {"max_rate", -1.0, 1.0, false, &e.ts_max_rate, nullptr},
               {"max_path_error_rad", 0.0, 10.0, false, &e.ts_max_path_error_rad, nullptr},
               {"min_end_delay_s", -1e6, 1e6, false, &e.ts_min_end_delay_s, nullptr},
               {"max_end_delay_s", -1e6, 1e6, false, &e.ts_max_end_delay_s, nullptr}},
              out);
}

void evaluate_reaction_checks(const ReactionChecksExpect& e, const ReactionChecksResult& r, std::vector<std::string>& f) {
  if (!e.sequence.empty()) {
    std::string got;
    for (const auto& p : r.phases) got += (got.empty() ? "" : ", ") + std::string(to_string(p.strategy)) + " " + fmt(p.duration_s) + " s";
    if (e.sequence.size() != r.phases.size()) {
      f.push_back("sequence: expected " + std::to_string(e.sequence.size()) + " phases, got [" + got + "]");
    } else {
      for (std::size_t i = 0; i < e.sequence.size(); ++i) {
        const auto& x = e.sequence[i];
        const auto& p = r.phases[i];
        const std::string at = "sequence[" + std::to_string(i) + "]: ";
        if (x.strategy != p.strategy)
          f.push_back(at + "expected " + to_string(x.strategy) + ", got " + to_string(p.strategy) + " (run: [" + got + "])");
        if (x.min_duration_s && p.duration_s < *x.min_duration_s)
          f.push_back(at + "duration expected >= " + fmt(*x.min_duration_s) + " s, got " + fmt(p.duration_s) + " s");
        if (x.max_duration_s && p.duration_s > *x.max_duration_s)
          f.push_back(at + "duration expected <= " + fmt(*x.max_duration_s) + " s, got " + fmt(p.duration_s) + " s");
      }
    }
  }
  if (e.floating_max_speed_rad_s || e.floating_max_drift_rad) {
    if (!r.floating_seen) {
      f.push_back("floating: the arm was not in zero gravity / floating during the last " + fmt(e.floating_window_s) + " s");
    } else {
      if (e.floating_max_speed_rad_s && r.floating_max_speed_rad_s > *e.floating_max_speed_rad_s)
        f.push_back("floating.max_speed_rad_s: expected <= " + fmt(*e.floating_max_speed_rad_s) + ", got " +
                    fmt(r.floating_max_speed_rad_s));
      if (e.floating_max_drift_rad && r.floating_max_drift_rad > *e.floating_max_drift_rad)
        f.push_back("floating.max_drift_rad: expected <= " + fmt(*e.floating_max_drift_rad) + ", got " +
                    fmt(r.floating_max_drift_rad));
    }
  }
  if (e.impedance_max_deflection_error_rad || e.impedance_min_deflection_rad) {
    if (!r.impedance_seen) {
      f.push_back("impedance: the reaction at the end of the run is not the impedance");
    } else {
      if (e.impedance_max_deflection_error_rad && r.impedance_deflection_error_rad > *e.impedance_max_deflection_error_rad)
        f.push_back("impedance.max_deflection_error_rad: expected <= " + fmt(*e.impedance_max_deflection_error_rad) +
                    ", got " + fmt(r.impedance_deflection_error_rad) + " (deflection " + fmt(r.impedance_deflection_rad) + " rad)");
      if (e.impedance_min_deflection_rad && r.impedance_deflection_rad < *e.impedance_min_deflection_rad)
        f.push_back("impedance.min_deflection_rad: expected >= " + fmt(*e.impedance_min_deflection_rad) + ", got " +
                    fmt(r.impedance_deflection_rad));
    }
  }
  const bool ts = e.ts_min_rate || e.ts_max_rate || e.ts_max_path_error_rad || e.ts_min_end_delay_s || e.ts_max_end_delay_s;
  if (ts && !r.time_scaling_seen) f.push_back("time_scaling: the reaction never engaged time scaling");
  if (ts && r.time_scaling_seen) {
    if (e.ts_min_rate && r.ts_min_rate < *e.ts_min_rate)
      f.push_back("time_scaling.min_rate: the lowest rate expected >= " + fmt(*e.ts_min_rate) + ", got " + fmt(r.ts_min_rate));
    if (e.ts_max_rate && r.ts_min_rate > *e.ts_max_rate)
      f.push_back("time_scaling.max_rate: the lowest rate expected <= " + fmt(*e.ts_max_rate) + ", got " + fmt(r.ts_min_rate));
    if (e.ts_max_path_error_rad && r.ts_max_path_error_rad > *e.ts_max_path_error_rad)
      f.push_back("time_scaling.max_path_error_rad: expected <= " + fmt(*e.ts_max_path_error_rad) + ", got " +
                  fmt(r.ts_max_path_error_rad));
    if ((e.ts_min_end_delay_s || e.ts_max_end_delay_s) && !r.ts_end_reached)
      f.push_back("time_scaling: the path's end was never reached (no end delay)");
    if (e.ts_min_end_delay_s && r.ts_end_reached && r.ts_end_delay_s < *e.ts_min_end_delay_s)
      f.push_back("time_scaling.min_end_delay_s: expected >= " + fmt(*e.ts_min_end_delay_s) + " s, got " + fmt(r.ts_end_delay_s) + " s");
    if (e.ts_max_end_delay_s && r.ts_end_reached && r.ts_end_delay_s > *e.ts_max_end_delay_s)
      f.push_back("time_scaling.max_end_delay_s: expected <= " + fmt(*e.ts_max_end_delay_s) + " s, got " + fmt(r.ts_end_delay_s) + " s");
  }
}

void add_reaction_checks_summary(const ReactionChecksResult& r, nlohmann::ordered_json& j) {
  nlohmann::ordered_json phases = nlohmann::ordered_json::array();
  for (const auto& p : r.phases)
    phases.push_back({{"strategy", to_string(p.strategy)}, {"t_enter_s", p.t_enter_s}, {"duration_s", p.duration_s}});
  j["reaction_phases"] = phases;
  if (r.floating_seen)
    j["floating"] = {{"max_speed_rad_s", r.floating_max_speed_rad_s}, {"max_drift_rad", r.floating_max_drift_rad}};
  if (r.impedance_seen)
    j["impedance"] = {{"deflection_rad", r.impedance_deflection_rad}, {"deflection_error_rad", r.impedance_deflection_error_rad}};
  if (r.time_scaling_seen)
    j["time_scaling"] = {{"min_rate", r.ts_min_rate}, {"max_path_error_rad", r.ts_max_path_error_rad},
                         {"end_delay_s", r.ts_end_reached ? nlohmann::ordered_json(r.ts_end_delay_s) : nlohmann::ordered_json()}};
}

}  // namespace momenta::sil_runner
