// momenta-sil — scenario loader: JSON (comments allowed) -> Scenario, validated key by key
// (tests/sil/SCENARIO_FORMAT.md). Every problem is reported as "FILE: key.path: reason";
// all problems of a file are collected (not only the first) so a user fixes them in one go.
#include <momenta/symmetric_eigen.h>
#include <momenta/sim/runner/calibrate.h>
#include <momenta/sim/runner/scenario.h>
#include <momenta/sim/runner/suite.h>
#include <momenta/sim/runner/text_format.h>
#include <momenta/sim/plant/body_regions.h>

#include <momenta/strict_json.h>
#include <nlohmann/json.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>

namespace momenta::sil_runner {
namespace {

using json = nlohmann::json;

const char* type_name(const json& j) {
  switch (j.type()) {
    case json::value_t::null: return "null";
    case json::value_t::boolean: return "a boolean";
    case json::value_t::string: return "a string";
    case json::value_t::array: return "an array";
    case json::value_t::object: return "an object";
    case json::value_t::number_integer:
    case json::value_t::number_unsigned: return "an integer";
    case json::value_t::number_float: return "a number";
    default: return "an unsupported value";
  }
}

// an ostream's default double output is printf's %.6g: the same text as before
using text::fmt;  // text_format.h

struct Errors {
  std::string file;
  std::vector<std::string>* lines;
  void add(const std::string& path, const std::string& reason) const {
    lines->push_back(file + ": " + (path.empty() ? std::string("(top level)") : path) + ": " + reason);
  }
};

// Reads one JSON object: every key read is remembered, finish() reports the others as
// unknown (with the list of known keys: a typo is then obvious).
class ObjectReader {
 public:
  ObjectReader(const json& j, std::string path, const Errors& errors)
      : j_(j), path_(std::move(path)), errors_(errors) {}

  std::string key_path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  const std::string& path() const { return path_; }
  const Errors& errors() const { return errors_; }

  // The value of `key` or nullptr when absent (reported when `required`).
  const json* get(const std::string& key, bool required) {
    known_.insert(key);
    const auto it = j_.find(key);
    if (it == j_.end()) {
      if (required) errors_.add(key_path(key), "required key missing");
      return nullptr;
    }
    return &*it;
  }
  bool has(const std::string& key) const { return j_.contains(key); }

  // A finite number in [lo, hi] (open at lo when lo_open).
  bool number(const std::string& key, double& out, bool required, double lo, double hi, bool lo_open = false) {
    const json* v = get(key, required);
    if (v == nullptr) return false;
    return check_number(*v, key_path(key), out, lo, hi, lo_open);
  }
  bool integer(const std::string& key, int& out, bool required, int lo, int hi) {
    const json* v = get(key, required);
    if (v == nullptr) return false;
    if (!v->is_number_integer()) {
      errors_.add(key_path(key), std::string("expected an integer, got ") + type_name(*v));
      return false;
    }
    const long long x = v->get<long long>();
    if (x < lo || x > hi) {
      errors_.add(key_path(key), "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + std::to_string(x));
      return false;
    }
    out = static_cast<int>(x);
    return true;
  }
  bool boolean(const std::string& key, bool& out, bool required) {
    const json* v = get(key, required);
    if (v == nullptr) return false;
    if (!v->is_boolean()) {
      errors_.add(key_path(key), std::string("expected true or false, got ") + type_name(*v));
      return false;
    }
    out = v->get<bool>();
    return true;
  }
  bool string(const std::string& key, std::string& out, bool required) {
    const json* v = get(key, required);
    if (v == nullptr) return false;
    if (!v->is_string()) {
      errors_.add(key_path(key), std::string("expected a string, got ") + type_name(*v));
      return false;
    }
    out = v->get<std::string>();
    return true;
  }
  bool choice(const std::string& key, std::string& out, bool required, const std::vector<std::string>& options) {
    std::string s;
    if (!string(key, s, required)) return false;
    for (const auto& o : options) {
      if (o == s) {
        out = s;
        return true;
      }
    }
    errors_.add(key_path(key), "'" + s + "' is not one of: " + join(options));
    return false;
  }
  // The same for an enum choice (scenario_enums.h): the allowed values are its name table.
  template <class E>
  bool choice(const std::string& key, E& out, bool required) {
    std::string s;
    if (!string(key, s, required)) return false;
    if (parse_name(s, out)) return true;
    errors_.add(key_path(key), "'" + s + "' is not one of: " + join(names_of<E>()));
    return false;
  }
  // An array of exactly `size` finite numbers (size < 0: any non-empty length) in [lo, hi].
  bool vector(const std::string& key, std::vector<double>& out, bool required, int size, double lo = -1e300,
              double hi = 1e300, bool lo_open = false) {
    const json* v = get(key, required);
    if (v == nullptr) return false;
    return check_vector(*v, key_path(key), out, size, lo, hi, lo_open);
  }
  bool vec3(const std::string& key, Vec3& out, bool required, double limit = 1e300) {
    std::vector<double> v;
    if (!vector(key, v, required, 3, -limit, limit)) return false;
    out = {{v[0], v[1], v[2]}};
    return true;
  }
  // A sub-object; nullopt when absent (reported when required) or not an object.
  std::optional<ObjectReader> object(const std::string& key, bool required) {
    const json* v = get(key, required);
    if (v == nullptr) return std::nullopt;
    if (!v->is_object()) {
      errors_.add(key_path(key), std::string("expected an object, got ") + type_name(*v));
      return std::nullopt;
    }
    return ObjectReader(*v, key_path(key), errors_);
  }
  const json* array(const std::string& key, bool required) {
    const json* v = get(key, required);
    if (v == nullptr) return nullptr;
    if (!v->is_array()) {
      errors_.add(key_path(key), std::string("expected an array, got ") + type_name(*v));
      return nullptr;
    }
    return v;
  }

  // Keys that were never read are unknown (typos, or keys of another type's variant).
  void finish() const {
    for (auto it = j_.begin(); it != j_.end(); ++it) {
      if (known_.count(it.key()) == 0) {
        std::vector<std::string> k(known_.begin(), known_.end());
        errors_.add(key_path(it.key()), "unknown key (known here: " + join(k) + ")");
      }
    }
  }

  bool check_number(const json& v, const std::string& where, double& out, double lo, double hi, bool lo_open) const {
    if (!v.is_number()) {
      errors_.add(where, std::string("expected a number, got ") + type_name(v));
      return false;
    }
    const double x = v.get<double>();
    const bool below = lo_open ? !(x > lo) : !(x >= lo);
    if (!std::isfinite(x) || below || !(x <= hi)) {
      std::string range = std::string(lo_open ? "(" : "[") + (lo <= -1e300 ? "-inf" : fmt(lo)) + ", " +
                          (hi >= 1e300 ? "inf" : fmt(hi)) + "]";
      errors_.add(where, "must be in " + range + ", got " + fmt(x));
      return false;
    }
    out = x;
    return true;
  }
  bool check_vector(const json& v, const std::string& where, std::vector<double>& out, int size, double lo, double hi,
                    bool lo_open) const {
    if (!v.is_array()) {
      errors_.add(where, std::string("expected an array of numbers, got ") + type_name(v));
      return false;
    }
    if ((size >= 0 && static_cast<int>(v.size()) != size) || (size < 0 && v.empty())) {
      errors_.add(where, "expected " + (size >= 0 ? std::to_string(size) : std::string("at least 1")) +
                             " numbers, got " + std::to_string(v.size()));
      return false;
    }
    std::vector<double> r;
    bool ok = true;
    for (std::size_t i = 0; i < v.size(); ++i) {
      double x = 0.0;
      ok = check_number(v[i], where + "[" + std::to_string(i) + "]", x, lo, hi, lo_open) && ok;
      r.push_back(x);
    }
    if (ok) out = r;
    return ok;
  }

  static std::string join(const std::vector<std::string>& v) {
    std::string s;
    for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
    return s;
  }

 private:
  const json& j_;
  std::string path_;
  const Errors& errors_;
  std::set<std::string> known_;
};

// An array of objects (waypoints, phases, events, VSA joints, contacts): fn reads each
// element that is an object, as an ObjectReader at "<where>[i]"; any other element is
// reported there ("expected an object<shape>, got <type>") and skipped.
template <class F>
void for_each_object(const json& a, const std::string& where, const Errors& err, const char* shape, F&& fn) {
  for (std::size_t i = 0; i < a.size(); ++i) {
    const std::string at = where + "[" + std::to_string(i) + "]";
    if (!a[i].is_object()) {
      err.add(at, std::string("expected an object") + shape + ", got " + type_name(a[i]));
      continue;
    }
    ObjectReader reader(a[i], at, err);
    fn(reader);
  }
}

// A per-joint vector given either as N numbers or as one number for every joint.
bool per_joint(ObjectReader& o, const std::string& key, std::vector<double>& out, bool required, int dof, double lo,
               double hi, bool lo_open = false) {
  const json* v = o.get(key, required);
  if (v == nullptr) return false;
  if (v->is_number()) {
    double x = 0.0;
    if (!o.check_number(*v, o.key_path(key), x, lo, hi, lo_open)) return false;
    out.assign(static_cast<std::size_t>(dof), x);
    return true;
  }
  return o.check_vector(*v, o.key_path(key), out, dof, lo, hi, lo_open);
}

// Joint positions must lie within the robot's limits (an impossible start or goal).
void check_within_limits(const RobotInfo& robot, const std::vector<double>& q, const std::string& where,
                         const Errors& errors) {
  for (int j = 0; j < robot.dof && j < static_cast<int>(q.size()); ++j) {
    const auto u = static_cast<std::size_t>(j);
    if (!robot.has_position_limits[u]) continue;
    if (q[u] < robot.position_lower[u] || q[u] > robot.position_upper[u]) {
      errors.add(where + "[" + std::to_string(j) + "]", fmt(q[u]) + " is outside the limits of " + robot.joint_names[u] +
                                                           " [" + fmt(robot.position_lower[u]) + ", " +
                                                           fmt(robot.position_upper[u]) + "]");
    }
  }
}

// ---- suite: core controllers and reactions (suite_control.h) ----------------------------

void read_cartesian_impedance(ObjectReader& o, ControllerSpec& c) {
  o.number("stiffness_lin_N_m", c.stiffness_lin_N_m, true, 0.0, 1e6, true);
  o.number("stiffness_rot_Nm_rad", c.stiffness_rot_Nm_rad, true, 0.0, 1e5, true);
  o.number("damping_lin_Ns_m", c.damping_lin_Ns_m, true, 0.0, 1e5);
  o.number("damping_rot_Nms_rad", c.damping_rot_Nms_rad, true, 0.0, 1e4);
  o.number("null_stiffness_Nm_rad", c.null_stiffness_Nm_rad, false, 0.0, 1e5);
  o.number("null_damping_Nms_rad", c.null_damping_Nms_rad, false, 0.0, 1e4);
}

void read_intent(ObjectReader o, IntentSpec& in) {
  if (o.choice("method", in.method, true) && in.method == IntentMethod::kWristFt) {
    o.number("force_threshold_N", in.force_threshold_N, false, 0.0, 1e4, true);
    o.number("moment_threshold_Nm", in.moment_threshold_Nm, false, 0.0, 1e4, true);
    o.number("max_force_N", in.max_force_N, false, 0.0, 1e5, true);
    o.number("max_moment_Nm", in.max_moment_Nm, false, 0.0, 1e5, true);
    if (!(in.force_threshold_N < in.max_force_N))
      o.errors().add(o.key_path("force_threshold_N"), "must be below max_force_N (the sensor range)");
    if (!(in.moment_threshold_Nm < in.max_moment_Nm))
      o.errors().add(o.key_path("moment_threshold_Nm"), "must be below max_moment_Nm (the sensor range)");
  }
  o.finish();
}

// "strategy": one name for every severity, or "portfolio" with a "portfolio" object
// {severity_1..severity_4, intentional}; then the parameters of the strategies used.
void read_reaction_elastic(ObjectReader& o, bool floating, bool reflex_torque, bool admittance, ReactionSpec& r);

// A strategy name (reaction/strategies.h to_string) as the core enum.
bool strategy_choice(ObjectReader& o, const std::string& key, Strategy& out, bool required) {
  std::string name;
  return o.choice(key, name, required, suite::strategy_names()) && suite::strategy_from_name(name, out);
}

void read_reaction_portfolio(ObjectReader& o, const Scenario& s, ReactionSpec& r) {
  const std::vector<std::string>& names = suite::strategy_names();
  std::vector<std::string> strategy_choices = names;
  strategy_choices.push_back("portfolio");
  bool used[32] = {};
  auto mark = [&](Strategy x) { used[static_cast<std::size_t>(x)] = true; };
  auto uses = [&](Strategy x) { return used[static_cast<std::size_t>(x)]; };
  std::string top;
  if (o.choice("strategy", top, true, strategy_choices)) {
    r.portfolio = top == "portfolio";
    if (r.portfolio) {
      if (auto p = o.object("portfolio", true)) {
        for (int k = 1; k <= 4; ++k) {
          const std::string key = "severity_" + std::to_string(k);
          strategy_choice(*p, key, r.by_severity[static_cast<std::size_t>(k)], true);
        }
        r.intentional = r.by_severity[1];
        strategy_choice(*p, "intentional", r.intentional, false);
        p->finish();
      }
    } else {
      suite::strategy_from_name(top, r.strategy);
      for (int k = 1; k <= 4; ++k) r.by_severity[static_cast<std::size_t>(k)] = r.strategy;
      r.intentional = r.strategy;
    }
  }
  for (int k = 1; k <= 4; ++k) mark(r.by_severity[static_cast<std::size_t>(k)]);
  mark(r.intentional);
  if (uses(Strategy::kCollaboration)) {
    strategy_choice(o, "after_collaboration", r.after_collaboration, false);
    if (r.after_collaboration == Strategy::kCollaboration || r.after_collaboration == Strategy::kTimeScaling)
      o.errors().add(o.key_path("after_collaboration"), "must be a strategy that holds (not collaboration or time_scaling)");
    mark(r.after_collaboration);
    o.number("collaboration_damping_Nms_rad", r.collaboration_damping_Nms_rad, false, 0.0, 1e4);
    o.number("collaboration_quiet_residual_Nm", r.collaboration_quiet_residual_Nm, false, 0.0, 1e4, true);
    o.number("collaboration_quiet_time_s", r.collaboration_quiet_time_s, false, 0.0, s.duration_s, true);
    if (s.intent.method == IntentMethod::kNone)
      o.errors().add(o.key_path("strategy"), "collaboration needs an intent classifier (top-level \"intent\": {\"method\": \"wrist_ft\"})");
  }
  // floating / reflex_torque / admittance need an elastic-joint drive: ReactionManager
  // rejects them otherwise (run error naming the strategy), see ReactionPath::init.
  if (uses(Strategy::kReflex) || uses(Strategy::kTaskPreserving) || uses(Strategy::kReflexTorque))
    o.number("reflex_gain", r.reflex_gain, false, 0.0, 100.0, true);
  read_reaction_elastic(o, uses(Strategy::kFloating), uses(Strategy::kReflexTorque), uses(Strategy::kAdmittance), r);  // elastic joints
  if (uses(Strategy::kStopHold) || uses(Strategy::kStopBrake)) {
    o.number("hold_kp", r.hold_kp, false, 0.0, 1e7);
    o.number("hold_kd", r.hold_kd, false, 0.0, 1e6);
  }
  if (uses(Strategy::kTimeScaling)) {
    o.choice("time_scaling_action", r.time_scaling_action, false);
    o.number("time_scaling_quiet_time_s", r.time_scaling_quiet_time_s, false, 0.0, 1e6, true);
    o.number("time_scaling_max_acceleration_per_s", r.time_scaling_max_acceleration_per_s, false, 0.0, 1e6, true);
    if (s.trajectory.type == TrajectoryType::kCartesianLine || s.controller.type == ControllerType::kCartesianImpedance)
      o.errors().add(o.key_path("strategy"), "time_scaling needs a joint path (hold, joint_sinusoid, joint_quintic, joint_waypoints) and a joint controller");
  }
  if (uses(Strategy::kTaskPreserving)) {
    o.number("task_relax_on_Nm", r.task_relax_on_Nm, false, 0.0, 1e5, true);
    o.number("task_relax_off_Nm", r.task_relax_off_Nm, false, 0.0, 1e5, true);
    o.number("task_abort_on_Nm", r.task_abort_on_Nm, false, 0.0, 1e5, true);
    o.number("task_abort_off_Nm", r.task_abort_off_Nm, false, 0.0, 1e5, true);
    o.number("task_abort_error_m", r.task_abort_error_m, false, 0.0, 10.0, true);
    o.number("task_abort_error_off_m", r.task_abort_error_off_m, false, 0.0, 10.0, true);
    if (!(r.task_relax_off_Nm < r.task_relax_on_Nm && r.task_relax_on_Nm <= r.task_abort_on_Nm &&
          r.task_abort_off_Nm < r.task_abort_on_Nm && r.task_abort_error_off_m < r.task_abort_error_m))
      o.errors().add(o.path(), "task thresholds must satisfy relax_off < relax_on <= abort_on, abort_off < abort_on, abort_error_off < abort_error");
    if (s.controller.type != ControllerType::kCartesianImpedance)
      o.errors().add(o.key_path("strategy"), "task_preserving needs controller.type cartesian_impedance (the task it preserves)");
  }
  o.finish();
}

// A list of names, each one of `allowed`.
bool name_list(ObjectReader& o, const std::string& key, std::vector<std::string>& out,
               const std::vector<std::string>& allowed) {
  const json* v = o.array(key, false);
  if (v == nullptr) return false;
  bool ok = true;
  for (std::size_t i = 0; i < v->size(); ++i) {
    const std::string where = o.key_path(key) + "[" + std::to_string(i) + "]";
    const json& x = (*v)[i];
    if (!x.is_string()) {
      o.errors().add(where, std::string("expected a string, got ") + type_name(x));
      ok = false;
      continue;
    }
    const std::string n = x.get<std::string>();
    bool known = false;
    for (const auto& a : allowed) known = known || a == n;
    if (!known) {
      o.errors().add(where, "'" + n + "' is not one of: " + ObjectReader::join(allowed));
      ok = false;
    }
    out.push_back(n);
  }
  return ok;
}

void read_suite_expectations(ObjectReader& o, ExpectSpec& e) {
  const std::vector<std::string>& names = suite::strategy_names();
  name_list(o, "event_classifications", e.event_classifications, {"intentional", "collision", "none"});
  name_list(o, "event_reactions", e.event_reactions, names);
  std::vector<std::string> seq;
  if (name_list(o, "strategy_sequence", seq, names)) e.strategy_sequence = seq;
  seq.clear();
  if (name_list(o, "supervisor_sequence", seq, {"idle", "relax", "abort"})) e.supervisor_sequence = seq;
  double x = 0.0;
  if (o.number("max_task_error_m", x, false, 0.0, 10.0)) e.max_task_error_m = x;
  if (o.number("min_task_error_m", x, false, 0.0, 10.0)) e.min_task_error_m = x;
  if (o.number("min_guided_displacement_m", x, false, 0.0, 10.0)) e.min_guided_displacement_m = x;
  if (e.min_task_error_m && e.max_task_error_m && *e.min_task_error_m > *e.max_task_error_m)
    o.errors().add(o.key_path("min_task_error_m"), "is above max_task_error_m: no run can pass");
}

void read_plant_elastic(ObjectReader& o, const RobotInfo& robot, const Scenario& s, PlantSpec& p);

// Cost limits (tests/sil/SCENARIO_FORMAT.md "Limits"): a run must stay a simulation, not a hang.
constexpr double kMinIntegrationDt = 1e-6;       // [s]
constexpr double kMaxSubstepsPerCycle = 1000.0;  // RK4 steps per control cycle
constexpr double kMaxTraceValues = 2e8;          // rows x columns of trace.csv (~2 GB of text)

// plant.truth (TruthSpec): seeded draws and explicit per-link / per-joint errors.
void read_truth(ObjectReader o, const RobotInfo& robot, TruthSpec& t) {
  const int n = robot.dof;
  int seed = 1;
  if (o.integer("seed", seed, false, 0, 2147483647)) t.seed = static_cast<unsigned long long>(seed);
  o.number("sigma_mass_rel", t.sigma_mass_rel, false, 0.0, 0.3);
  o.number("sigma_com_m", t.sigma_com_m, false, 0.0, 0.05);
  o.number("sigma_inertia_rel", t.sigma_inertia_rel, false, 0.0, 0.5);
  per_joint(o, "mass_rel", t.mass_rel, false, n, -0.5, 1.0);
  for (const char* key : {"com_offset_m", "inertia_rel"}) {
    const json* a = o.array(key, false);
    if (a == nullptr) continue;
    std::vector<std::array<double, 3>>& out = std::string(key) == "com_offset_m" ? t.com_offset_m : t.inertia_rel;
    const double lim = std::string(key) == "com_offset_m" ? 0.1 : 0.9;
    if (static_cast<int>(a->size()) != n) {
      o.errors().add(o.key_path(key), "needs one [x, y, z] per link (" + std::to_string(n) + "), got " +
                                          std::to_string(a->size()));
      continue;
    }
    for (std::size_t i = 0; i < a->size(); ++i) {
      const json& v = (*a)[i];
      const std::string at = o.key_path(key) + "[" + std::to_string(i) + "]";
      if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number()) {
        o.errors().add(at, "expected 3 numbers");
        continue;
      }
      std::array<double, 3> x{{v[0].get<double>(), v[1].get<double>(), v[2].get<double>()}};
      for (double c : x) {
        if (!(std::isfinite(c) && c >= -lim && c <= lim)) {
          o.errors().add(at, "each component must be within [" + fmt(-lim) + ", " + fmt(lim) + "]");
          break;
        }
      }
      out.push_back(x);
    }
  }
  o.number("sigma_torque_constant_rel", t.sigma_torque_constant_rel, false, 0.0, 0.2);
  per_joint(o, "torque_constant_scale", t.torque_constant_scale, false, n, 0.5, 1.5, true);
  o.number("ripple_amplitude", t.ripple_amplitude, false, 0.0, 0.2);
  o.number("ripple_periods_per_rev", t.ripple_periods_per_rev, false, 0.0, 1000.0);
  o.finish();
}

void read_plant(ObjectReader o, const RobotInfo& robot, const Scenario& s, PlantSpec& p) {
  // Lower bound: the plant's substep count is a long computed from control_dt/integration_dt
  // (1e-200 overflowed it, UB) and each substep costs one RK4 step (1e-12 meant 1e9 per cycle).
  o.number("integration_dt_s", p.integration_dt_s, false, kMinIntegrationDt, s.control_dt_s);
  read_plant_elastic(o, robot, s, p);
  o.boolean("ideal", p.ideal, false);
  if (p.ideal) {
    p.friction = false;
    for (const char* key : {"truth", "friction"}) {
      if (o.has(key)) o.errors().add(o.key_path(key), "an ideal plant has no truth errors and no friction");
    }
  } else if (auto t = o.object("truth", false)) {
    read_truth(*t, robot, p.truth);
  }
  o.number("mass_scale", p.mass_scale, false, 0.5, 2.0);
  o.boolean("friction", p.friction, false);
  o.number("friction_scale", p.friction_scale, false, 0.0, 100.0);
  o.boolean("torque_limits", p.torque_limits, false);
  o.finish();
  if (p.integration_dt_s > 0.0) {
    const double n = s.control_dt_s / p.integration_dt_s;
    if (n > kMaxSubstepsPerCycle) {
      o.errors().add(o.key_path("integration_dt_s"), "gives " + fmt(n) + " RK4 substeps per control cycle (at most " +
                                                         fmt(kMaxSubstepsPerCycle) + ")");
    } else if (std::fabs(n - std::round(n)) > 1e-9 * n) {
      o.errors().add(o.key_path("integration_dt_s"), "must divide control_dt_s (" + fmt(s.control_dt_s) +
                                                         ") into a whole number of steps");
    }
  }
}

void read_sensors(ObjectReader o, SensorSpec& p) {
  o.number("encoder_resolution_rad", p.encoder_resolution_rad, false, 0.0, 0.1);
  o.number("encoder_noise_counts", p.encoder_noise_counts, false, 0.0, 100.0);
  o.integer("delay_samples", p.delay_samples, false, 0, 100);
  o.number("joint_torque_noise_Nm", p.joint_torque_noise_Nm, false, 0.0, 100.0);
  int seed = 1;
  if (o.integer("seed", seed, false, 0, 2147483647)) p.seed = static_cast<unsigned>(seed);
  // through_can: "classic" | "fd" | false (the default; true is not a mode)
  if (o.has("through_can")) {
    const json* v = o.get("through_can", true);
    if (v != nullptr && v->is_boolean() && !v->get<bool>()) {
      p.through_can = CanBus::kOff;
    } else if (v != nullptr && v->is_string()) {
      std::string mode;  // "off" is no spelling of the file (false is)
      if (o.choice("through_can", mode, true, {"classic", "fd"})) parse_name(mode, p.through_can);
    } else if (v != nullptr) {
      o.errors().add(o.key_path("through_can"), std::string("expected \"classic\", \"fd\" or false, got ") +
                                                    (v->is_boolean() ? "true" : type_name(*v)));
    }
  }
  o.finish();
}

void read_trajectory(ObjectReader o, const RobotInfo& robot, const Scenario& s, TrajectorySpec& t) {
  const int n = robot.dof;
  if (!o.choice("type", t.type, true)) {
    return;  // the other keys depend on the type
  }
  if (t.type == TrajectoryType::kHold) {
    if (o.vector("q", t.q0, true, n)) check_within_limits(robot, t.q0, o.key_path("q"), o.errors());
  } else if (t.type == TrajectoryType::kJointSinusoid) {
    if (o.vector("q0", t.q0, true, n)) check_within_limits(robot, t.q0, o.key_path("q0"), o.errors());
    per_joint(o, "amplitude_rad", t.amplitude_rad, true, n, 0.0, 3.2);
    per_joint(o, "period_s", t.period_s, true, n, 0.0, 1e6, true);
    t.phase_rad.assign(static_cast<std::size_t>(n), 0.0);
    per_joint(o, "phase_rad", t.phase_rad, false, n, -100.0, 100.0);
    if (t.q0.size() == static_cast<std::size_t>(n) && t.amplitude_rad.size() == static_cast<std::size_t>(n)) {
      std::vector<double> lo(t.q0), hi(t.q0);
      for (int j = 0; j < n; ++j) {
        lo[static_cast<std::size_t>(j)] -= t.amplitude_rad[static_cast<std::size_t>(j)];
        hi[static_cast<std::size_t>(j)] += t.amplitude_rad[static_cast<std::size_t>(j)];
      }
      check_within_limits(robot, lo, o.key_path("amplitude_rad") + " (q0 - amplitude)", o.errors());
      check_within_limits(robot, hi, o.key_path("amplitude_rad") + " (q0 + amplitude)", o.errors());
    }
  } else if (t.type == TrajectoryType::kJointQuintic) {
    if (o.vector("q_start", t.q0, true, n)) check_within_limits(robot, t.q0, o.key_path("q_start"), o.errors());
    if (o.vector("q_goal", t.q_goal, true, n)) check_within_limits(robot, t.q_goal, o.key_path("q_goal"), o.errors());
    o.number("t_start_s", t.t_start_s, false, 0.0, s.duration_s);
    o.number("duration_s", t.duration_s, true, 0.0, 1e6, true);
  } else if (t.type == TrajectoryType::kJointWaypoints) {
    const json* w = o.array("waypoints", true);
    if (w != nullptr) {
      if (w->size() < 2) o.errors().add(o.key_path("waypoints"), "needs at least 2 waypoints, got " + std::to_string(w->size()));
      // the runner's JointWaypoints holds 32 segments (capacity lives in the type)
      if (w->size() > 33) o.errors().add(o.key_path("waypoints"), "at most 33 waypoints (32 segments), got " + std::to_string(w->size()));
      double previous = -1.0;
      for_each_object(*w, o.key_path("waypoints"), o.errors(), " {t_s, q}", [&](ObjectReader& wp) {
        WaypointSpec spec;
        if (wp.number("t_s", spec.t_s, true, 0.0, 1e6)) {
          if (!(spec.t_s > previous)) wp.errors().add(wp.key_path("t_s"), "waypoint times must increase strictly (previous " + fmt(previous) + ")");
          previous = spec.t_s;
        }
        if (wp.vector("q", spec.q, true, n)) check_within_limits(robot, spec.q, wp.key_path("q"), o.errors());
        wp.finish();
        t.waypoints.push_back(spec);
      });
      if (!t.waypoints.empty()) t.q0 = t.waypoints.front().q;
    }
  } else {  // cartesian_line
    if (o.vector("q_start", t.q0, true, n)) check_within_limits(robot, t.q0, o.key_path("q_start"), o.errors());
    std::vector<double> d;
    if (o.vector("displacement_m", d, true, 3, -2.0, 2.0)) t.displacement_m = {{d[0], d[1], d[2]}};
    o.number("t_start_s", t.t_start_s, false, 0.0, s.duration_s);
    o.number("duration_s", t.duration_s, true, 0.0, 1e6, true);
    o.number("ik_gain_per_s", t.ik_gain_per_s, false, 0.0, 1000.0);
  }
  o.finish();
}

void read_controller(ObjectReader o, const RobotInfo& robot, ControllerSpec& c) {
  const int n = robot.dof;
  if (!o.choice("type", c.type, true)) return;
  if (c.type == ControllerType::kDecentralised) {
    o.number("bandwidth_rad_s", c.bandwidth_rad_s, true, 0.0, 1000.0, true);
    o.number("damping_ratio", c.damping_ratio, false, 0.0, 10.0, true);
  } else if (c.type == ControllerType::kCartesianImpedance) {
    read_cartesian_impedance(o, c);
  } else {
    per_joint(o, "kp", c.kp, true, n, 0.0, 1e7, true);
    // K_D > 0: core's JointPdGravity/ComputedTorque reject a zero damping gain
    per_joint(o, "kd", c.kd, true, n, 0.0, 1e6, true);
  }
  o.number("velocity_filter_rad_s", c.velocity_filter_rad_s, false, 0.0, 1e5, true);
  if (o.choice("elastic_gravity", c.elastic_gravity, false) && c.type != ControllerType::kElasticPd &&
      c.elastic_gravity != ElasticGravityLaw::kModel) {
    o.errors().add(o.key_path("elastic_gravity"), std::string("only with type = elastic_pd (got '") + name_of(c.type) + "')");
  }
  o.number("friction_compensation_gain_per_s", c.friction_compensation_gain_per_s, false, 0.0, 1e4, false);
  o.finish();
}

void read_profile(ObjectReader o, const Scenario& s, ProfileSpec& p) {
  if (!o.choice("shape", p.shape, true)) return;
  if (p.shape == ProfileShape::kTable) {
    const json* t = o.array("points", true);
    if (t != nullptr) {
      if (t->size() < 2) o.errors().add(o.key_path("points"), "needs at least 2 [t_s, force_N] points");
      double previous = -1.0;
      for (std::size_t i = 0; i < t->size(); ++i) {
        std::vector<double> pt;
        const std::string where = o.key_path("points") + "[" + std::to_string(i) + "]";
        if (!o.check_vector((*t)[i], where, pt, 2, 0.0, 1e5, false)) continue;
        if (!(pt[0] > previous)) o.errors().add(where, "times must increase strictly");
        previous = pt[0];
        p.table.push_back({{pt[0], pt[1]}});
      }
      if (!p.table.empty() && p.table.front()[1] != 0.0) {
        o.errors().add(o.key_path("points") + "[0]", "the first value is held before the table: it must be 0 N");
      }
    }
  } else {
    o.number("t0_s", p.t0_s, true, 0.0, s.duration_s);
    o.number("peak_N", p.peak_N, true, 0.0, 1e5, true);
    const bool pulse = p.shape == ProfileShape::kPulse;
    o.number("duration_s", p.duration_s, pulse, 0.0, 1e6, pulse);
    if (p.shape == ProfileShape::kRamp) o.number("rise_s", p.rise_s, true, 0.0, 1e6, true);
  }
  o.finish();
}

const RobotInfo::Link* find_moving_link(const RobotInfo& robot, const std::string& name, std::string& names) {
  const RobotInfo::Link* found = nullptr;
  for (const auto& l : robot.links) {
    if (l.body < 0) continue;  // root-fixed links: a force there never reaches the joints
    names += (names.empty() ? "" : ", ") + l.name;
    if (l.name == name) found = &l;
  }
  return found;
}

bool unit_vector(ObjectReader& o, const std::string& key, Vec3& v) {
  if (!o.vec3(key, v, true)) return false;
  const double norm = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  if (!(norm > 1e-9)) {
    o.errors().add(o.key_path(key), "must not be the zero vector");
    return false;
  }
  for (double& x : v) x /= norm;
  return true;
}

void read_soft_contact(ObjectReader& o, ContactSpec& c);

// Contact geometry coordinates [m]: the robots here reach less than 2 m; a point at 1e300
// gave joint velocities of 1e297 and a PASSED run (issue 13).
constexpr double kMaxContactCoordinate = 100.0;

// A human body region (ISO/TS 15066 Annex A; sim/plant body_regions.h, contacts.h HumanBody).
void read_human(ObjectReader& o, const Scenario& s, ContactSpec& c) {
  std::vector<std::string> regions;
  for (const auto& r : sil::kBodyRegions) regions.emplace_back(r.name);
  if (o.choice("region", c.region, true, regions)) {
    c.region_index = static_cast<int>(std::find(regions.begin(), regions.end(), c.region) - regions.begin());
  }
  o.vec3("center", c.center, true, kMaxContactCoordinate);
  c.radius_m = 0.05;
  o.number("radius_m", c.radius_m, false, 0.0, 1.0, true);
  o.boolean("clamped", c.clamped, false);
  o.number("mount_stiffness_N_m", c.mount_stiffness_N_m, false, 0.0, 1e7);
  o.number("mount_damping_Ns_m", c.mount_damping_Ns_m, false, 0.0, 1e6);
  o.number("tissue_damping_Ns_m", c.tissue_damping_Ns_m, false, 0.0, 1e6);
  o.number("contact_area_cm2", c.contact_area_cm2, false, 0.0, 1e4, true);
  if (auto p = o.object("push", false)) {
    c.push = true;
    p->vec3("target", c.push_target, true, kMaxContactCoordinate);
    p->number("start_s", c.push_start_s, true, 0.0, s.duration_s);
    p->number("duration_s", c.push_duration_s, true, 0.0, 1e4, true);
    p->finish();
    if (c.clamped) o.errors().add(o.key_path("push"), "a clamped region cannot push (its backstop holds it)");
  }
}

void read_contact(ObjectReader o, const RobotInfo& robot, const Scenario& s, ContactSpec& c) {
  if (!o.choice("type", c.type, true)) return;
  if (c.type == ContactType::kDummyHead || c.type == ContactType::kBalloon) {
    read_soft_contact(o, c);  // elastic-joint experiments (below)
  } else if (c.type == ContactType::kHuman) {
    read_human(o, s, c);
  } else if (c.type == ContactType::kForce) {
    if (o.string("link", c.link, true)) {
      std::string names;
      const RobotInfo::Link* l = find_moving_link(robot, c.link, names);
      if (l == nullptr) {
        o.errors().add(o.key_path("link"), "'" + c.link + "' is not a moving link of " + robot.name + " (links: " + names + ")");
      } else {
        c.body = l->body;
      }
    }
    o.vec3("point", c.point_in_link, true, kMaxContactCoordinate);
    if (o.choice("direction_mode", c.direction_mode, true)) {
      if (c.direction_mode == DirectionMode::kFixed) {
        unit_vector(o, "direction", c.direction);
      } else if (o.number("sign", c.loading_sign, true, -1.0, 1.0) && c.loading_sign != 1.0 && c.loading_sign != -1.0) {
        o.errors().add(o.key_path("sign"), "must be +1 or -1, got " + fmt(c.loading_sign));
      }
    }
    if (auto p = o.object("profile", true)) read_profile(*p, s, c.profile);
  } else {
    if (o.choice("shape", c.shape, true)) {
      if (c.shape == ObstacleShape::kSphere) {
        o.vec3("center", c.center, true, kMaxContactCoordinate);
        o.number("radius_m", c.radius_m, true, 0.0, 10.0, true);
      } else if (c.shape == ObstacleShape::kBox) {
        o.vec3("center", c.center, true, kMaxContactCoordinate);
        std::vector<double> h;
        if (o.vector("half_extents_m", h, true, 3, 0.0, 10.0, true)) c.half_extents_m = {{h[0], h[1], h[2]}};
        std::vector<double> rpy;
        if (o.vector("rpy_rad", rpy, false, 3, -10.0, 10.0)) c.rpy_rad = {{rpy[0], rpy[1], rpy[2]}};
      } else {
        o.vec3("point_on_plane", c.center, true, kMaxContactCoordinate);
        unit_vector(o, "normal", c.normal);
      }
    }
    o.number("stiffness_N_m", c.stiffness_N_m, false, 0.0, 1e8, true);
    o.number("damping_Ns_m", c.damping_Ns_m, false, 0.0, 1e6);
  }
  o.finish();
}

void read_estimator(ObjectReader o, EstimatorSpec& e) {
  if (!o.choice("type", e.type, true)) return;
  if (e.type == VelocitySource::kObserver) {
    o.number("gain_per_s", e.gain_per_s, false, 0.0, 1e5, true);
  } else {
    o.boolean("low_pass", e.low_pass, false);
    o.number("cutoff_rad_s", e.cutoff_rad_s, false, 0.0, 1e5, true);
  }
  o.finish();
}

void read_detector(ObjectReader o, const RobotInfo& robot, const std::string& scenario_file, DetectorSpec& d) {
  const int n = robot.dof;
  o.number("residual_gain_per_s", d.residual_gain_per_s, false, 0.0, 1e5, true);
  o.choice("residual", d.residual, false);
  // Thresholds: absolute per joint, or a fraction of the rated (URDF effort) torque, or a
  // calibration file (calibrate.h; its path relative to the scenario file).
  const bool absolute = o.has("contact_Nm") || o.has("collision_Nm");
  const bool fraction = o.has("contact_fraction_of_rated") || o.has("collision_fraction_of_rated");
  const bool from_file = o.has("thresholds_file");
  if ((absolute ? 1 : 0) + (fraction ? 1 : 0) + (from_file ? 1 : 0) > 1) {
    o.errors().add(o.path(), "give thresholds either as contact_Nm/collision_Nm, as *_fraction_of_rated or as "
                             "thresholds_file, not several");
  }
  if (from_file) {
    std::string rel;
    if (o.string("thresholds_file", rel, true)) {
      d.thresholds_file = resolve_relative_to(scenario_file, rel);
      std::string why;
      if (!read_thresholds_file(d.thresholds_file, robot, d.contact_Nm, d.collision_Nm, why)) {
        o.errors().add(o.key_path("thresholds_file"), why);
        d.contact_Nm.clear();
        d.collision_Nm.clear();
      }
    }
  } else if (fraction) {
    double fc = 0.0, fk = 0.0;
    const bool a = o.number("contact_fraction_of_rated", fc, true, 0.0, 10.0, true);
    const bool b = o.number("collision_fraction_of_rated", fk, true, 0.0, 10.0, true);
    if (a && b) {
      for (int j = 0; j < n; ++j) {
        const double rated = robot.effort_limit[static_cast<std::size_t>(j)];
        if (!(rated > 0.0)) {
          o.errors().add(o.key_path("contact_fraction_of_rated"), robot.joint_names[static_cast<std::size_t>(j)] +
                                                                      " has no rated torque (URDF effort): give contact_Nm");
        }
        d.contact_Nm.push_back(fc * rated);
        d.collision_Nm.push_back(fk * rated);
      }
    }
  } else {
    per_joint(o, "contact_Nm", d.contact_Nm, true, n, 0.0, 1e6, true);
    per_joint(o, "collision_Nm", d.collision_Nm, true, n, 0.0, 1e6, true);
  }
  if (d.contact_Nm.size() == static_cast<std::size_t>(n) && d.collision_Nm.size() == static_cast<std::size_t>(n)) {
    for (int j = 0; j < n; ++j) {
      const auto u = static_cast<std::size_t>(j);
      if (!(d.collision_Nm[u] > d.contact_Nm[u])) {
        o.errors().add(o.key_path(fraction ? "collision_fraction_of_rated" : "collision_Nm"),
                       "collision threshold of " + robot.joint_names[u] + " (" + fmt(d.collision_Nm[u]) +
                           ") must be above its contact threshold (" + fmt(d.contact_Nm[u]) + ")");
      }
    }
  }
  o.number("hysteresis_ratio", d.hysteresis_ratio, false, 0.0, 1.0, true);
  o.integer("debounce_on_samples", d.debounce_on_samples, false, 1, 10000);
  o.integer("debounce_off_samples", d.debounce_off_samples, false, 1, 10000);
  o.number("ignore_before_s", d.ignore_before_s, false, 0.0, 1e6);
  if (const json* v = o.get("accelerating", false))  // phase_thresholds.h
    read_phase_threshold_spec(*v, o.errors().file, o.key_path("accelerating"), d.accelerating, *o.errors().lines);
  o.finish();
}

void read_reaction(ObjectReader o, const Scenario& s, ReactionSpec& r) {
  // sequence / impedance (reaction_checks.h, reaction_checks.cpp): read before the portfolio,
  // whose finish() reports unknown keys
  const bool elastic_drive = s.plant.elastic && s.controller.type == ControllerType::kElasticPd;
  const RobotInfo* robot = find_robot(s.robot) != nullptr ? find_robot(s.robot) : extra_robot();
  const int dof = robot != nullptr ? robot->dof : 0;
  if (const json* v = o.get("sequence", false))
    read_reaction_sequence(*v, o.errors().file, o.key_path("sequence"), elastic_drive, r.sequence, *o.errors().lines);
  if (const json* v = o.get("impedance", false))
    read_reaction_impedance(*v, o.errors().file, o.key_path("impedance"), dof, r.impedance, *o.errors().lines);
  read_reaction_portfolio(o, s, r);  // suite_loader.cpp
  bool impedance_used = r.intentional == Strategy::kImpedance;
  for (int k = 1; k <= 4; ++k) impedance_used = impedance_used || r.by_severity[static_cast<std::size_t>(k)] == Strategy::kImpedance;
  for (const auto& ph : r.sequence) impedance_used = impedance_used || ph.strategy == Strategy::kImpedance;
  if (impedance_used && !r.impedance.given)
    o.errors().add(o.key_path("impedance"), "required when the impedance strategy is used (stiffness_Nm_rad at least)");
  if (!r.sequence.empty()) {
    bool latched = false;
    for (int k = 1; k <= 4; ++k) latched = latched || r.by_severity[static_cast<std::size_t>(k)] == r.sequence[0].strategy;
    if (!latched)
      o.errors().add(o.key_path("sequence") + "[0].strategy", std::string("'") + to_string(r.sequence[0].strategy) +
                     "' is not a strategy of the portfolio: the sequence would never start");
  }
}

void read_output(ObjectReader o, OutputSpec& out) {
  o.integer("trace_decimation", out.trace_decimation, false, 1, 1000000);
  o.boolean("plots", out.plots, false);
  o.choice("plot_format", out.plot_format, false);
  o.finish();
}

void read_expect_elastic(ObjectReader o, const RobotInfo& robot, ElasticExpect& e);
void read_expect_missing_terms(ObjectReader o, const RobotInfo& robot, const Scenario& s, VsaExpect& e);
void read_variable_stiffness(ObjectReader o, const RobotInfo& robot, const Scenario& s, VsaSpec& v);

// --- phases, energy residual, closed architecture, payload (energy_phases.h, closed_arch.h,
// payload_id.h) ----------------------------------------------------------------------------

void read_energy_residual(ObjectReader o, EnergyResidualSpec& e) {
  e.enabled = true;
  o.number("gain_per_s", e.gain_per_s, false, 0.0, 1e5, true);
  o.number("threshold_W", e.threshold_W, true, 0.0, 1e6, true);
  o.choice("form", e.form, false);
  o.finish();
}

void read_phases(const json& a, const std::string& where, const Scenario& s, const Errors& err,
                 std::vector<PhaseSpec>& phases) {
  if (a.empty()) err.add(where, "needs at least one phase");
  for_each_object(a, where, err, " {name, t_start_s, t_end_s}", [&](ObjectReader& o) {
    PhaseSpec p;
    if (o.string("name", p.name, true)) {
      if (p.name.empty()) o.errors().add(o.key_path("name"), "must not be empty");
      for (const PhaseSpec& q : phases) {
        if (q.name == p.name) o.errors().add(o.key_path("name"), "'" + p.name + "' is used by another phase");
      }
    }
    o.string("description", p.description, false);
    const bool a_ok = o.number("t_start_s", p.t_start_s, true, 0.0, s.duration_s);
    const bool b_ok = o.number("t_end_s", p.t_end_s, true, 0.0, s.duration_s, true);
    if (a_ok && b_ok && !(p.t_end_s > p.t_start_s)) {
      o.errors().add(o.key_path("t_end_s"), "must be after t_start_s (" + fmt(p.t_start_s) + "), got " + fmt(p.t_end_s));
    }
    o.finish();
    phases.push_back(p);
  });
}

void read_closed_architecture(ObjectReader o, const RobotInfo& robot, ClosedArchSpec& c) {
  const int n = robot.dof;
  c.max_velocity_rad_s = robot.velocity_limit;
  per_joint(o, "max_velocity_rad_s", c.max_velocity_rad_s, false, n, 0.0, 100.0, true);
  for (int j = 0; j < n && j < static_cast<int>(c.max_velocity_rad_s.size()); ++j) {
    if (!(c.max_velocity_rad_s[static_cast<std::size_t>(j)] > 0.0)) {
      o.errors().add(o.key_path("max_velocity_rad_s"), robot.joint_names[static_cast<std::size_t>(j)] +
                                                           " has no URDF velocity limit: give max_velocity_rad_s");
    }
  }
  o.boolean("gravity_feedforward", c.gravity_feedforward, false);
  if (auto cur = o.object("current", true)) {
    per_joint(*cur, "torque_constant_Nm_per_A", c.torque_constant_Nm_per_A, true, n, 0.0, 1e3, true);
    cur->number("noise_std_A", c.current_noise_std_A, false, 0.0, 1e3);
    double sign = 1.0;
    if (cur->number("sign", sign, false, -1.0, 1.0)) {
      if (sign != 1.0 && sign != -1.0) cur->errors().add(cur->key_path("sign"), "must be +1 or -1, got " + fmt(sign));
      c.current_sign = sign < 0.0 ? -1 : 1;
    }
    cur->boolean("absolute_value", c.absolute_value, false);
    cur->finish();
  }
  o.choice("nominal_current", c.nominal_current, false);
  per_joint(o, "high_pass_cutoff_rad_s", c.high_pass_cutoff_rad_s, true, n, 0.0, 1e5, true);
  c.low_pass_cutoff_rad_s.assign(static_cast<std::size_t>(n), 2.0);
  per_joint(o, "low_pass_cutoff_rad_s", c.low_pass_cutoff_rad_s, false, n, 0.0, 1e5, true);
  per_joint(o, "collision_base_A", c.collision_base_A, true, n, 0.0, 1e4, true);
  c.collision_per_velocity_A_s_rad.assign(static_cast<std::size_t>(n), 0.0);
  c.collision_per_acceleration_A_s2_rad.assign(static_cast<std::size_t>(n), 0.0);
  per_joint(o, "collision_per_velocity_A_s_rad", c.collision_per_velocity_A_s_rad, false, n, 0.0, 1e4);
  per_joint(o, "collision_per_acceleration_A_s2_rad", c.collision_per_acceleration_A_s2_rad, false, n, 0.0, 1e4);
  per_joint(o, "contact_base_A", c.contact_base_A, true, n, 0.0, 1e4, true);
  c.contact_per_velocity_A_s_rad.assign(static_cast<std::size_t>(n), 0.0);
  c.contact_per_acceleration_A_s2_rad.assign(static_cast<std::size_t>(n), 0.0);
  per_joint(o, "contact_per_velocity_A_s_rad", c.contact_per_velocity_A_s_rad, false, n, 0.0, 1e4);
  per_joint(o, "contact_per_acceleration_A_s2_rad", c.contact_per_acceleration_A_s2_rad, false, n, 0.0, 1e4);
  o.number("collision_hold_s", c.collision_hold_s, false, 0.0, 1e3);
  o.choice("detect_on", c.detect_on, false);
  if (auto u = o.object("unknown_sign", false)) {
    c.unknown_sign = true;
    u->number("residual_gain_per_s", c.unknown_sign_gain_per_s, false, 0.0, 1e4, true);
    per_joint(*u, "threshold_Nm", c.unknown_sign_threshold_Nm, true, n, 0.0, 1e5, true);
    per_joint(*u, "sign_zero_level_Nm", c.sign_zero_level_Nm, true, n, 0.0, 1e5, true);
    per_joint(*u, "sign_start_level_Nm", c.sign_start_level_Nm, true, n, 0.0, 1e5, true);
    for (int j = 0; j < n && j < static_cast<int>(c.sign_zero_level_Nm.size()) &&
                    j < static_cast<int>(c.sign_start_level_Nm.size());
         ++j) {
      const auto k = static_cast<std::size_t>(j);
      if (c.sign_start_level_Nm[k] < c.sign_zero_level_Nm[k]) {
        u->errors().add(u->key_path("sign_start_level_Nm") + "[" + std::to_string(j) + "]",
                        "must be >= sign_zero_level_Nm (" + fmt(c.sign_zero_level_Nm[k]) + "), got " +
                            fmt(c.sign_start_level_Nm[k]));
      }
    }
    u->finish();
  }
  o.finish();
}

// payload.inertia_com_kgm2 {ixx, iyy, izz, ixy, ixz, iyz}: a real mass distribution has
// principal moments >= 0 and J_a + J_b >= J_c (platform/sil rigid_body_model.h body_valid).
void read_payload_inertia(ObjectReader& o, PayloadSpec& p) {
  std::vector<double> v;
  if (!o.vector("inertia_com_kgm2", v, false, 6, -100.0, 100.0)) return;
  Eigen::Matrix3d I;
  I << v[0], v[3], v[4], v[3], v[1], v[5], v[4], v[5], v[2];
  const auto e = identification::symmetric_eigen<double, 3>(I);
  std::array<double, 3> J{{e.values(0), e.values(1), e.values(2)}};
  std::sort(J.begin(), J.end());
  const double tol = 1e-9 * std::max(1e-300, std::fabs(J[2]));
  if (J[0] < -tol || J[0] + J[1] < J[2] - tol) {
    o.errors().add(o.key_path("inertia_com_kgm2"), "is not the inertia of a body: principal moments " + fmt(J[0]) +
                                                       ", " + fmt(J[1]) + ", " + fmt(J[2]) +
                                                       " kg m^2 (each >= 0, the two smaller summing to >= the largest)");
    return;
  }
  for (std::size_t i = 0; i < 6; ++i) p.inertia_com_kgm2[i] = v[i];
}

// payload.identification with "method": "dynamic" (payload_dynamic_id.h).
void read_payload_dynamic(ObjectReader& id, const Scenario& s, PayloadSpec& p) {
  id.number("anchor_s", p.anchor_s, true, 0.0, s.duration_s);
  std::vector<double> w;
  if (id.vector("excitation_s", w, true, 2, 0.0, s.duration_s)) {
    p.excitation_start_s = w[0];
    p.excitation_end_s = w[1];
    if (!(w[1] > w[0]) || w[0] < p.anchor_s) {
      id.errors().add(id.key_path("excitation_s"), "needs anchor_s <= start < end, got [" + fmt(w[0]) + ", " + fmt(w[1]) + "]");
    }
  }
  if (p.anchor_s < p.attach_s) {
    id.errors().add(id.key_path("anchor_s"), "must not be before attach_s (" + fmt(p.attach_s) +
                                                 "): the estimator anchors on the resting arm with the payload");
  }
  if (id.number("apply_at_s", p.apply_at_s, true, 0.0, s.duration_s) && !(p.apply_at_s >= p.excitation_end_s)) {
    id.errors().add(id.key_path("apply_at_s"), "must not be before the end of excitation_s (" + fmt(p.excitation_end_s) +
                                                   "), got " + fmt(p.apply_at_s));
  }
  id.number("filter_rad_s", p.filter_rad_s, false, 0.0, 0.5 / s.control_dt_s, true);
  if (auto v = id.object("velocity_error_windows_s", false)) {
    const char* names[3] = {"bare", "unknown", "identified"};
    std::array<double, 2>* spans[3] = {&p.bare_window_s, &p.unknown_window_s, &p.identified_window_s};
    for (int i = 0; i < 3; ++i) {
      std::vector<double> x;
      if (v->vector(names[i], x, true, 2, 0.0, s.duration_s)) {
        if (!(x[1] > x[0])) v->errors().add(v->key_path(names[i]), "needs start < end");
        *spans[i] = {{x[0], x[1]}};
      }
    }
    v->finish();
  }
}

void read_payload(ObjectReader o, const Scenario& s, PayloadSpec& p) {
  p.enabled = true;
  o.number("mass_kg", p.mass_kg, true, 0.0, 100.0, true);
  o.vec3("com_in_tip_body_m", p.com_m, true);
  read_payload_inertia(o, p);
  o.number("attach_s", p.attach_s, false, 0.0, s.duration_s);
  if (auto id = o.object("identification", false)) {
    p.identify = true;
    id->choice("method", p.method, false, {"static", "dynamic"});
    if (p.method == "dynamic") {
      read_payload_dynamic(*id, s, p);
      id->finish();
      o.finish();
      return;
    }
    if (id->vector("sample_times_s", p.sample_times_s, true, -1, 0.0, s.duration_s)) {
      if (p.sample_times_s.size() < 4) {
        id->errors().add(id->key_path("sample_times_s"), "needs at least 4 static samples for 4 unknowns (m, m c), got " +
                                                             std::to_string(p.sample_times_s.size()));
      }
      for (std::size_t i = 1; i < p.sample_times_s.size(); ++i) {
        if (!(p.sample_times_s[i] > p.sample_times_s[i - 1])) {
          id->errors().add(id->key_path("sample_times_s") + "[" + std::to_string(i) + "]", "sample times must increase strictly");
        }
      }
    }
    if (id->has("tare_times_s") && id->vector("tare_times_s", p.tare_times_s, true, -1, 0.0, s.duration_s)) {
      if (p.tare_times_s.size() != p.sample_times_s.size()) {
        id->errors().add(id->key_path("tare_times_s"), "needs one time per sample_times_s entry (" +
                                                           std::to_string(p.sample_times_s.size()) + "), got " +
                                                           std::to_string(p.tare_times_s.size()));
      }
      for (std::size_t i = 0; i < p.tare_times_s.size(); ++i) {
        if (i > 0 && !(p.tare_times_s[i] > p.tare_times_s[i - 1])) {
          id->errors().add(id->key_path("tare_times_s") + "[" + std::to_string(i) + "]", "tare times must increase strictly");
        }
        if (!(p.tare_times_s[i] < p.attach_s)) {
          id->errors().add(id->key_path("tare_times_s") + "[" + std::to_string(i) + "]",
                           "must be before attach_s (" + fmt(p.attach_s) + "): the tare is the arm without the payload");
        }
      }
    }
    id->number("average_s", p.average_s, false, 0.0, 10.0);
    if (id->number("apply_at_s", p.apply_at_s, true, 0.0, s.duration_s) && !p.sample_times_s.empty() &&
        !(p.apply_at_s >= p.sample_times_s.back())) {
      id->errors().add(id->key_path("apply_at_s"), "must not be before the last sample time (" +
                                                       fmt(p.sample_times_s.back()) + "), got " + fmt(p.apply_at_s));
    }
    id->number("max_static_speed_rad_s", p.max_static_speed_rad_s, false, 0.0, 10.0, true);
    id->boolean("compensate_inertia", p.compensate_inertia, false);
    id->finish();
  }
  o.finish();
}

void read_expect_phases(ObjectReader o, const std::vector<PhaseSpec>& phases, bool sigma, std::vector<PhaseExpect>& out) {
  std::vector<std::string> names;
  for (const PhaseSpec& p : phases) names.push_back(p.name);
  for (const std::string& name : names) {
    if (auto x = o.object(name, false)) {
      PhaseExpect e;
      e.name = name;
      bool b = false;
      int i = 0;
      double v = 0.0;
      if (x->boolean("r_detected", b, false)) e.r_detected = b;
      if (x->boolean("sigma_detected", b, false)) {
        e.sigma_detected = b;
        if (!sigma) x->errors().add(x->key_path("sigma_detected"), "needs the top-level \"energy_residual\" block");
      }
      if (x->integer("min_false_positives", i, false, 0, 1000000)) e.min_false_positives = i;
      if (x->integer("max_false_positives", i, false, 0, 1000000)) e.max_false_positives = i;
      if (e.min_false_positives && e.max_false_positives && *e.min_false_positives > *e.max_false_positives) {
        x->errors().add(x->key_path("min_false_positives"), "is above max_false_positives: no run can pass");
      }
      if (x->number("max_speed_rad_s", v, false, 0.0, 1e3)) e.max_speed_rad_s = v;
      x->finish();
      out.push_back(e);
    }
  }
  // keys that are not phase names: finish() lists them with the known ones
  o.finish();
}

void read_expect_closed_arch(ObjectReader o, ClosedArchExpect& e) {
  double v = 0.0;
  if (o.number("max_speed_after_stop_rad_s", v, false, 0.0, 1e3)) e.max_speed_after_stop_rad_s = v;
  if (o.number("max_reference_travel_after_stop_rad", v, false, 0.0, 1e3)) e.max_reference_travel_after_stop_rad = v;
  o.number("settle_s", e.settle_s, false, 0.0, 1e3);
  std::string c;
  if (o.choice("classification", c, false, {"collision", "intentional_contact", "none"})) e.classification = c;
  if (auto u = o.object("unknown_sign", false)) {
    bool b = false;
    int i = 0;
    if (u->boolean("detected", b, false)) e.unknown_sign_detected = b;
    if (u->number("max_delay_ms", v, false, 0.0, 1e6)) e.unknown_sign_max_delay_ms = v;
    if (u->integer("isolated_body", i, false, -1, 63)) e.unknown_sign_isolated_body = i;
    if (u->number("max_free_motion_ratio", v, false, 0.0, 1e6)) e.unknown_sign_max_free_ratio = v;
    if (u->boolean("all_segment_signs_right", b, false)) e.all_segment_signs_right = b;
    if (u->integer("min_segments", i, false, 0, 1000000)) e.min_segments = i;
    u->finish();
  }
  o.finish();
}

void read_expect_payload(ObjectReader o, PayloadExpect& e) {
  bool b = false;
  double v = 0.0;
  if (o.boolean("accepted", b, false)) e.accepted = b;
  if (o.number("max_mass_error_kg", v, false, 0.0, 1e3)) e.max_mass_error_kg = v;
  if (o.number("max_com_error_mm", v, false, 0.0, 1e6)) e.max_com_error_mm = v;
  if (o.number("max_inertia_error_kgm2", v, false, 0.0, 1e3)) e.max_inertia_error_kgm2 = v;
  if (o.number("max_velocity_error_ratio_identified", v, false, 0.0, 1e6)) e.max_velocity_error_ratio_identified = v;
  if (o.number("min_velocity_error_ratio_unknown", v, false, 0.0, 1e6)) e.min_velocity_error_ratio_unknown = v;
  o.finish();
}

// "methods" (methods.h): contact-force identification at the scripted contacts' known
// points, the four industrial baselines beside the momentum residual. Rigid joints, the
// momentum residual (not the closed architecture: there is no r = J_Kᵀ F to invert).
void read_methods(ObjectReader o, const RobotInfo& robot, const Scenario& s, MethodsSpec& m) {
  o.boolean("contact_force", m.contact_force, false);
  if (m.contact_force) {
    bool scripted = false;
    for (const ContactSpec& c : s.contacts) scripted = scripted || c.type == ContactType::kForce;
    if (!scripted) o.errors().add(o.key_path("contact_force"), "needs a contact of type force (a known point on a link)");
  }
  if (auto b = o.object("baselines", false)) {
    BaselinesSpec& x = m.baselines;
    x.enabled = true;
    b->number("torque_variation_scale", x.torque_variation_scale, false, 0.0, 1e6, true);
    b->number("nominal_torque_scale", x.nominal_torque_scale, false, 0.0, 1e6, true);
    b->number("model_torque_scale", x.model_torque_scale, false, 0.0, 1e6, true);
    b->number("model_torque_cutoff_rad_s", x.model_torque_cutoff_rad_s, false, 0.0, 1e6);
    b->number("parallel_velocity_rad_s", x.parallel_velocity_rad_s, false, 0.0, 1e3, true);
    b->number("parallel_position_rad", x.parallel_position_rad, false, 0.0, 10.0, true);
    b->number("parallel_resync_s", x.parallel_resync_s, false, 0.0, 1e4);
    b->finish();
  }
  o.boolean("combinations", m.combinations, false);
  if (auto b = o.object("observer", false)) {
    ObserverTheorem1Spec& x = m.observer;
    x.enabled = true;
    b->number("eta", x.eta, false, 0.0, 1e6, true);
    b->number("v_max_rad_s", x.v_max_rad_s, false, 0.0, 1e3);
    b->number("pose_step_s", x.pose_step_s, false, 1e-4, 10.0);
    b->boolean("switching", x.switching, false);
    b->number("converge_fraction", x.converge_fraction, false, 0.0, 1.0, true);
    if (b->vector("initial_error_rad_s", x.initial_error_rad_s, false, robot.dof, -100.0, 100.0)) {
      double sum = 0.0;
      for (double v : x.initial_error_rad_s) sum += v * v;
      if (!(sum > 0.0)) b->errors().add(b->key_path("initial_error_rad_s"), "needs a non-zero error to converge from");
    }
    if (s.estimator.type != VelocitySource::kObserver) {
      b->errors().add(b->key_path("switching"), "needs estimator.type = observer (got numerical_differentiation)");
    }
    if (s.duration_s / x.pose_step_s > 1e6) b->errors().add(b->key_path("pose_step_s"), "more than 1e6 poses: raise it");
    b->finish();
  }
  if (m.combinations && !s.energy_residual.enabled) {
    o.errors().add(o.key_path("combinations"), "needs the top-level \"energy_residual\" block (σ and its threshold_W)");
  }
  o.finish();
  if (s.plant.elastic || s.controller.type == ControllerType::kPositionLoop) {
    o.errors().add("methods", "needs rigid joints and a torque-controlled arm (the momentum residual r = J_Kᵀ F)");
  }
}

void read_expect_methods(ObjectReader o, const Scenario& s, MethodsExpect& e) {
  double v = 0.0;
  int i = 0;
  if (o.number("max_contact_force_error_N", v, false, 0.0, 1e6)) e.max_contact_force_error_N = v;
  if (o.integer("min_contact_force_estimates", i, false, 0, 1000000)) e.min_contact_force_estimates = i;
  if ((e.max_contact_force_error_N || e.min_contact_force_estimates) && !s.methods.contact_force) {
    o.errors().add(o.key_path("max_contact_force_error_N"), "needs \"methods\": {\"contact_force\": true}");
  }
  if (o.has("observer") && !s.methods.observer.enabled) {
    o.errors().add(o.key_path("observer"), "needs the top-level \"methods.observer\" block");
  }
  if (auto x = o.object("observer", false)) {
    bool w = false;
    double v = 0.0;
    if (x->boolean("within_theorem1_time", w, false)) e.observer_within_theorem1_time = w;
    if (x->number("max_error_after_rad_s", v, false, 0.0, 1e3)) e.observer_max_error_after_rad_s = v;
    if (x->boolean("final_gain_meets_theorem1", w, false)) e.observer_final_gain_meets_theorem1 = w;
    if (e.observer_within_theorem1_time && s.methods.observer.initial_error_rad_s.empty()) {
      x->errors().add(x->key_path("within_theorem1_time"), "needs methods.observer.initial_error_rad_s");
    }
    x->finish();
  }
  if (auto b = o.object("detectors", false)) {
    for (int k = 0; k < kBaselineCount; ++k) {
      const std::string name = baseline_name(static_cast<Baseline>(k));
      const bool on = k < kIndustrialBaselineCount ? s.methods.baselines.enabled : s.methods.combinations;
      if (b->has(name) && !on) {
        b->errors().add(b->key_path(name), k < kIndustrialBaselineCount ? "needs the top-level \"methods.baselines\" block"
                                                                       : "needs \"methods\": {\"combinations\": true}");
      }
      if (auto d = b->object(name, false)) {
        MethodsExpect::Detector& x = e.detectors[static_cast<std::size_t>(k)];
        bool w = false;
        int i = 0;
        if (d->boolean("worse_than_momentum", w, false)) x.worse_than_momentum = w;
        if (d->integer("max_false_positives", i, false, 0, 1000000)) x.max_false_positives = i;
        if (d->integer("min_false_positives", i, false, 0, 1000000)) x.min_false_positives = i;
        if (d->integer("min_detected_events", i, false, 0, 1000000)) x.min_detected_events = i;
        if (d->integer("max_detected_events", i, false, 0, 1000000)) x.max_detected_events = i;
        std::string why;
        if (d->string("known_miss", why, false)) {
          if (why.empty()) d->errors().add(d->key_path("known_miss"), "needs the reason (a non-empty string)");
          x.known_miss = why;
        }
        d->finish();
      }
    }
    b->finish();
  }
  o.finish();
}

// expect.phases / closed_architecture / payload: each needs its top-level block.
void read_rigid_expectations(ObjectReader& o, const Scenario& s, ExpectSpec& e) {
  if (o.has("phases") && s.phases.empty()) o.errors().add(o.key_path("phases"), "needs the top-level \"phases\" list");
  if (auto p = o.object("phases", false)) read_expect_phases(*p, s.phases, s.energy_residual.enabled, e.phases);
  if (o.has("closed_architecture") && !s.closed_arch.enabled) {
    o.errors().add(o.key_path("closed_architecture"), "needs controller.type = position_loop");
  }
  if (auto c = o.object("closed_architecture", false)) read_expect_closed_arch(*c, e.closed_arch);
  if (o.has("payload") && !s.payload.identify) {
    o.errors().add(o.key_path("payload"), "needs the top-level \"payload\" block with \"identification\"");
  }
  if (auto p = o.object("payload", false)) read_expect_payload(*p, e.payload);
  if (o.has("methods") && !s.methods.contact_force && !s.methods.baselines.enabled && !s.methods.combinations &&
      !s.methods.observer.enabled) {
    o.errors().add(o.key_path("methods"), "needs the top-level \"methods\" block");
  }
  if (auto m = o.object("methods", false)) read_expect_methods(*m, s, e.methods);
}

// expect.events: an array of objects, one per contact episode (EventExpect, scenario.h).
void read_expect_events(ObjectReader& o, const RobotInfo& robot, std::vector<EventExpect>& out) {
  const json* a = o.array("events", false);
  if (a == nullptr) return;
  if (a->empty()) o.errors().add(o.key_path("events"), "expected at least one event object");
  for_each_object(*a, o.key_path("events"), o.errors(), "", [&](ObjectReader& ev) {
    EventExpect x;
    bool b = false;
    double d = 0.0;
    if (ev.boolean("detected", b, false)) x.detected = b;
    std::string link;
    if (ev.string("isolated_link", link, false)) {
      bool ok = link == "none" || link == "isolable" || link == "true_link";
      for (const auto& l : robot.body_link_names) ok = ok || l == link;
      if (!ok) {
        ev.errors().add(ev.key_path("isolated_link"), "'" + link + "' is not isolable, true_link, none or a body link of " +
                                                          robot.name + " (" + ObjectReader::join(robot.body_link_names) + ")");
      }
      x.isolated_link = link;
    }
    if (ev.boolean("false_isolation", b, false)) x.false_isolation = b;
    if (ev.number("max_delay_ms", d, false, 0.0, 1e7)) x.max_delay_ms = d;
    if (ev.number("max_delay_over_min_ms", d, false, 0.0, 1e7)) x.max_delay_over_min_ms = d;
    if (ev.boolean("within_iso_limits", b, false)) x.within_iso_limits = b;
    if (ev.number("max_contact_point_error_m", d, false, 0.0, 10.0)) x.max_contact_point_error_m = d;
    if (ev.string("known_miss", x.known_miss, false) && x.known_miss.empty()) {
      ev.errors().add(ev.key_path("known_miss"), "give the reason (a non-empty string)");
    }
    const bool iso_named = x.isolated_link && *x.isolated_link != "none";
    if (x.detected && !*x.detected && (iso_named || x.false_isolation || x.max_delay_ms || x.max_delay_over_min_ms ||
                                         x.max_contact_point_error_m)) {
      ev.errors().add(ev.path(), "detected is false: isolation and delay keys cannot apply");
    }
    if (x.isolated_link && x.false_isolation && *x.isolated_link == "isolable" && *x.false_isolation) {
      ev.errors().add(ev.key_path("false_isolation"), "contradicts isolated_link: no run can pass");
    }
    if (!x.known_miss.empty() && !x.detected && !x.isolated_link && !x.false_isolation && !x.max_delay_ms &&
        !x.max_delay_over_min_ms && !x.within_iso_limits && !x.max_contact_point_error_m) {
      ev.errors().add(ev.key_path("known_miss"), "names no expectation that is missed");
    }
    ev.finish();
    out.push_back(x);
  });
}

void read_expect(ObjectReader o, const RobotInfo& robot, const Scenario& s, ExpectSpec& e) {
  bool b = false;
  if (o.boolean("detected", b, false)) e.detected = b;
  std::string link;
  if (o.string("isolated_link", link, false)) {
    bool ok = link == "none";
    for (const auto& l : robot.body_link_names) ok = ok || l == link;
    if (!ok) {
      o.errors().add(o.key_path("isolated_link"), "'" + link + "' is not a body link of " + robot.name + " (" +
                                                      ObjectReader::join(robot.body_link_names) + ", or none)");
    }
    e.isolated_link = link;
  }
  double x = 0.0;
  int i = 0;
  if (o.number("max_delay_ms", x, false, 0.0, 1e7)) e.max_delay_ms = x;
  if (o.integer("max_false_positives", i, false, 0, 1000000)) e.max_false_positives = i;
  if (o.integer("max_false_isolations", i, false, 0, 1000000)) e.max_false_isolations = i;
  if (o.integer("min_false_isolations", i, false, 0, 1000000)) e.min_false_isolations = i;
  if (o.integer("min_detected_events", i, false, 0, 1000000)) e.min_detected_events = i;
  if (o.number("min_peak_contact_force_N", x, false, 0.0, 1e7)) e.min_peak_contact_force_N = x;
  if (o.number("max_peak_contact_force_N", x, false, 0.0, 1e7)) e.max_peak_contact_force_N = x;
  std::string r;
  if (o.choice("reaction", r, false, suite::strategy_names())) e.reaction = r;
  if (auto el = o.object("elastic", false)) read_expect_elastic(*el, robot, e.elastic);
  if (auto mt = o.object("missing_terms", false)) read_expect_missing_terms(*mt, robot, s, e.vsa);
  read_suite_expectations(o, e);  // suite_loader.cpp
  read_expect_events(o, robot, e.events);
  if (e.min_false_isolations && e.max_false_isolations && *e.min_false_isolations > *e.max_false_isolations) {
    o.errors().add(o.key_path("min_false_isolations"), "is above max_false_isolations: no run can pass");
  }
  if (e.min_peak_contact_force_N && e.max_peak_contact_force_N && *e.min_peak_contact_force_N > *e.max_peak_contact_force_N) {
    o.errors().add(o.key_path("min_peak_contact_force_N"), "is above max_peak_contact_force_N: no run can pass");
  }
  read_rigid_expectations(o, s, e);  // phases, closed_architecture, payload
  read_reaction_checks_expect(o.get("sequence", false), o.get("floating", false), o.get("impedance", false),
                              o.get("time_scaling", false), o.errors().file, e.reaction_checks,
                              *o.errors().lines);  // reaction_checks.h
  if (const json* v = o.get("phase_thresholds", false))
    read_phase_threshold_expect(*v, o.errors().file, e.phase_thresholds, *o.errors().lines);  // phase_thresholds.h
  o.finish();
}

// --- elastic joints (tests/sil/SCENARIO_FORMAT.md "Elastic joints"; sim/runner elastic.h) -----

void read_plant_elastic(ObjectReader& o, const RobotInfo& robot, const Scenario& s, PlantSpec& p) {
  const int n = robot.dof;
  o.boolean("elastic", p.elastic, false);
  const bool k = per_joint(o, "stiffness_Nm_per_rad", p.stiffness_Nm_per_rad, p.elastic, n, 0.0, 1e8, true);
  per_joint(o, "damping_Nms_per_rad", p.damping_Nms_per_rad, false, n, 0.0, 1e6);
  const bool b = per_joint(o, "motor_inertia_kgm2", p.motor_inertia_kgm2, p.elastic, n, 0.0, 1e4, true);
  if (!p.elastic) {
    for (const char* key : {"stiffness_Nm_per_rad", "damping_Nms_per_rad", "motor_inertia_kgm2"}) {
      if (o.has(key)) o.errors().add(o.key_path(key), "only meaningful with \"elastic\": true");
    }
    return;
  }
  if (p.damping_Nms_per_rad.empty()) p.damping_Nms_per_rad.assign(static_cast<std::size_t>(n), 0.0);
  if (!(k && b)) return;
  // The plant's RK4 needs h sqrt(K/B) <= 1 (sim/plant plant.h): say so before running.
  const double h = p.integration_dt_s > 0.0 ? p.integration_dt_s : s.control_dt_s / 4.0;
  for (int j = 0; j < n; ++j) {
    const auto u = static_cast<std::size_t>(j);
    const double w = std::sqrt(p.stiffness_Nm_per_rad[u] / p.motor_inertia_kgm2[u]);
    if (h * w > 1.0) {
      o.errors().add(o.key_path("stiffness_Nm_per_rad") + "[" + std::to_string(j) + "]",
                     "motor-side frequency sqrt(K/B) = " + fmt(w) + " rad/s of " + robot.joint_names[u] +
                         " is too fast for integration_dt_s " + fmt(h) + " (need integration_dt_s * sqrt(K/B) <= 1)");
    }
  }
}

void read_soft_contact(ObjectReader& o, ContactSpec& c) {
  const bool head = c.type == ContactType::kDummyHead;
  // defaults: sim/plant contacts.h (skin/skull penalty of the head; a party balloon)
  c.stiffness_N_m = head ? 1.0e5 : 500.0;
  c.damping_Ns_m = head ? 100.0 : 5.0;
  c.radius_m = head ? 0.08 : 0.15;
  o.vec3("center", c.center, true, kMaxContactCoordinate);
  o.number("radius_m", c.radius_m, false, 0.0, 10.0, true);
  o.number("stiffness_N_m", c.stiffness_N_m, false, 0.0, 1e8, true);
  o.number("damping_Ns_m", c.damping_Ns_m, false, 0.0, 1e6);
  if (head) {
    o.number("mass_kg", c.head_mass_kg, false, 0.0, 1e3, true);
    o.number("neck_stiffness_N_m", c.neck_stiffness_N_m, false, 0.0, 1e8, true);
    o.number("neck_damping_Ns_m", c.neck_damping_Ns_m, false, 0.0, 1e6);
  }
}

// Gains of the elastic strategies 2-4 used by the portfolio (reaction_params in elastic.h).
void read_reaction_elastic(ObjectReader& o, bool floating, bool reflex_torque, bool admittance, ReactionSpec& r) {
  if (!(floating || reflex_torque || admittance)) return;
  o.number("motor_damping_Nms", r.motor_damping_Nms, false, 0.0, 1e6);
  o.number("torque_kp", r.torque_kp, false, 0.0, 100.0);
  if (admittance) {
    o.number("admittance_gain", r.admittance_gain, true, 0.0, 100.0, true);
    o.number("admittance_kp", r.admittance_kp, false, 0.0, 1e7);
  }
}

void read_expect_elastic(ObjectReader o, const RobotInfo& robot, ElasticExpect& e) {
  double x = 0.0;
  if (o.number("min_peak_head_acceleration_g", x, false, 0.0, 1e5)) e.min_peak_head_acceleration_g = x;
  if (o.number("max_peak_head_acceleration_g", x, false, 0.0, 1e5)) e.max_peak_head_acceleration_g = x;
  if (o.number("max_contact_time_s", x, false, 0.0, 1e7)) e.max_contact_time_s = x;
  o.integer("joint", e.joint, false, 1, robot.dof);
  o.number("band_rad_s", e.band_rad_s, false, 0.0, 100.0, true);
  if (o.number("max_stop_ms", x, false, 0.0, 1e7)) e.max_stop_ms = x;
  bool b = false;
  if (o.boolean("reverses", b, false)) e.reverses = b;
  if (o.number("min_reversal_ms", x, false, 0.0, 1e7)) e.min_reversal_ms = x;
  if (o.number("max_reversal_ms", x, false, 0.0, 1e7)) e.max_reversal_ms = x;
  if (o.number("min_reverse_speed_rad_s", x, false, 0.0, 1e3)) e.min_reverse_speed_rad_s = x;
  if (o.number("max_admittance_tracking_error", x, false, 0.0, 1e3)) e.max_admittance_tracking_error = x;
  if (o.number("max_gravity_free_deviation_rad", x, false, 0.0, 1e3)) e.max_gravity_free_deviation_rad = x;
  if (o.number("min_gravity_free_deviation_rad", x, false, 0.0, 1e3)) e.min_gravity_free_deviation_rad = x;
  o.number("tracking_start_s", e.tracking_start_s, false, 0.0, 1e4);
  o.number("tracking_window_s", e.tracking_window_s, false, 0.0, 1e4, true);
  if (auto v = o.object("versus", false)) {
    Strategy r = Strategy::kNone;
    if (strategy_choice(*v, "reaction", r, true)) e.versus_reaction = r;
    if (v->number("max_peak_head_acceleration_ratio", x, false, 0.0, 1e6)) e.max_peak_head_acceleration_ratio = x;
    if (v->number("max_contact_time_ratio", x, false, 0.0, 1e6)) e.max_contact_time_ratio = x;
    if (v->number("max_contact_impulse_ratio", x, false, 0.0, 1e6)) e.max_contact_impulse_ratio = x;
    if (v->number("max_peak_contact_force_ratio", x, false, 0.0, 1e6)) e.max_peak_contact_force_ratio = x;
    if (v->number("max_reversal_time_ratio", x, false, 0.0, 1e6)) e.max_reversal_time_ratio = x;
    if (v->number("min_reverse_speed_ratio", x, false, 0.0, 1e6)) e.min_reverse_speed_ratio = x;
    v->finish();
  }
  if (e.needs_watched_joint() && e.joint == 0) {
    o.errors().add(o.key_path("joint"), "required: the joint (1.." + std::to_string(robot.dof) +
                                            ") whose velocity the stop/reversal/admittance keys are about");
  }
  if (e.min_peak_head_acceleration_g && e.max_peak_head_acceleration_g &&
      *e.min_peak_head_acceleration_g > *e.max_peak_head_acceleration_g) {
    o.errors().add(o.key_path("min_peak_head_acceleration_g"), "is above max_peak_head_acceleration_g: no run can pass");
  }
  o.finish();
}

// --- residuals as estimators of a missing term (vsa_spec.h, sim/runner vsa.h;
// tests/sil/SCENARIO_FORMAT.md "Variable stiffness and friction compensation") -------------

void read_variable_stiffness(ObjectReader o, const RobotInfo& robot, const Scenario& s, VsaSpec& v) {
  v.enabled = true;
  const int n = robot.dof;
  if (!s.plant.elastic) o.errors().add(o.path(), "variable-stiffness joints are elastic joints: needs plant.elastic = true");
  if (const json* a = o.array("joints", true)) {
    if (a->empty()) o.errors().add(o.key_path("joints"), "expected at least one joint object");
    std::vector<bool> seen(static_cast<std::size_t>(n), false);
    for_each_object(*a, o.key_path("joints"), o.errors(), "", [&](ObjectReader& j) {
      VsaJointSpec js;
      if (j.integer("joint", js.joint, true, 1, n)) {
        if (seen[static_cast<std::size_t>(js.joint - 1)]) j.errors().add(j.key_path("joint"), "joint given twice");
        seen[static_cast<std::size_t>(js.joint - 1)] = true;
      }
      if (const json* t = j.array("stiffness_Nm_per_rad", true)) {
        const std::string tw = j.key_path("stiffness_Nm_per_rad");
        if (t->empty() || t->size() > 16) j.errors().add(tw, "expected 1..16 [t_s, k_Nm_per_rad] points, got " + std::to_string(t->size()));
        for (std::size_t p = 0; p < t->size() && p < 16; ++p) {
          std::vector<double> pt;
          const std::string pw = tw + "[" + std::to_string(p) + "]";
          if (!j.check_vector((*t)[p], pw, pt, 2, 0.0, 1e8, false)) continue;
          if (!(pt[1] > 0.0)) j.errors().add(pw, "stiffness must be > 0, got " + fmt(pt[1]));
          if (!js.table.empty() && !(pt[0] > js.table.back()[0])) j.errors().add(pw, "times must increase strictly");
          js.table.push_back({{pt[0], pt[1]}});
        }
      }
      j.number("cubic_Nm_per_rad3", js.cubic_Nm_per_rad3, false, 0.0, 1e12);
      j.finish();
      // the plant's RK4 needs h sqrt(k/B) <= 1 for the stiffest preset (sim/plant plant.h)
      if (js.joint >= 1 && !s.plant.motor_inertia_kgm2.empty()) {
        const double h = s.plant.integration_dt_s > 0.0 ? s.plant.integration_dt_s : s.control_dt_s / 4.0;
        for (const auto& pt : js.table) {
          const double w = std::sqrt(pt[1] / s.plant.motor_inertia_kgm2[static_cast<std::size_t>(js.joint - 1)]);
          if (h * w > 1.0) {
            j.errors().add(j.key_path("stiffness_Nm_per_rad"), "sqrt(k/B) = " + fmt(w) +
                                                                   " rad/s is too fast for integration_dt_s " + fmt(h) +
                                                                   " (need integration_dt_s * sqrt(k/B) <= 1)");
            break;
          }
        }
      }
      v.joints.push_back(js);
    });
  }
  if (auto e = o.object("estimator", false)) {
    e->number("residual_gain_per_s", v.residual_gain_per_s, false, 0.0, 1e4, true);
    e->number("forgetting_time_s", v.forgetting_time_s, false, 0.0, 1e4, true);
    e->number("min_deflection_rad", v.min_deflection_rad, false, 0.0, 1.0, true);
    e->number("max_deflection_rad", v.max_deflection_rad, false, 0.0, 10.0, true);
    e->number("initial_stiffness_std_Nm_per_rad", v.initial_stiffness_std_Nm_per_rad, false, 0.0, 1e9, true);
    e->boolean("cubic", v.cubic, false);
    e->number("deflection_scale_rad", v.deflection_scale_rad, false, 0.0, 10.0, true);
    if (!(v.min_deflection_rad < v.max_deflection_rad)) {
      e->errors().add(e->key_path("min_deflection_rad"), "must be below max_deflection_rad (" + fmt(v.max_deflection_rad) + ")");
    }
    e->finish();
  }
  o.boolean("controller_uses_estimate", v.controller_uses_estimate, false);
  if (v.controller_uses_estimate && s.controller.type != ControllerType::kElasticPd) {
    o.errors().add(o.key_path("controller_uses_estimate"), "the estimate replaces elastic_pd's K: needs controller.type = elastic_pd");
  }
  o.finish();
}

void read_expect_missing_terms(ObjectReader o, const RobotInfo& robot, const Scenario& s, VsaExpect& e) {
  double x = 0.0;
  o.number("from_s", e.from_s, false, 0.0, s.duration_s);
  if (o.number("max_stiffness_error_Nm_per_rad", x, false, 0.0, 1e9)) e.max_stiffness_error_Nm_per_rad = x;
  if (o.number("max_stiffness_rms_Nm_per_rad", x, false, 0.0, 1e9)) e.max_stiffness_rms_Nm_per_rad = x;
  if (o.number("min_excited_fraction", x, false, 0.0, 1.0)) e.min_excited_fraction = x;
  if (o.number("max_tracking_rms_ratio", x, false, 0.0, 1e6)) e.max_tracking_rms_ratio = x;
  if (o.number("max_estimate_control_rms_ratio", x, false, 0.0, 1e6)) e.max_estimate_control_rms_ratio = x;
  o.integer("tracking_joint", e.tracking_joint, false, 1, robot.dof);
  const bool stiffness_keys = e.max_stiffness_error_Nm_per_rad || e.max_stiffness_rms_Nm_per_rad || e.min_excited_fraction;
  if (stiffness_keys && !s.vsa.enabled) o.errors().add(o.path(), "stiffness keys need the top-level \"variable_stiffness\" block");
  if ((e.max_tracking_rms_ratio || e.max_estimate_control_rms_ratio) && e.tracking_joint == 0) {
    o.errors().add(o.key_path("tracking_joint"), "required with a tracking ratio (the joint whose |q_d - q| is compared)");
  }
  if (e.max_tracking_rms_ratio && !(s.plant.elastic && s.controller.friction_compensation_gain_per_s > 0.0)) {
    o.errors().add(o.key_path("max_tracking_rms_ratio"),
                   "compares with the run without compensation: needs plant.elastic and controller.friction_compensation_gain_per_s > 0");
  }
  if (e.max_estimate_control_rms_ratio && !s.vsa.controller_uses_estimate) {
    o.errors().add(o.key_path("max_estimate_control_rms_ratio"),
                   "compares with the run on the nominal K: needs variable_stiffness.controller_uses_estimate = true");
  }
  o.finish();
}

// Cross-key rules of the elastic-joint keys (after everything was read).
void check_elastic_consistency(const Scenario& s, const Errors& err) {
  const bool elastic_pd = s.controller.type == ControllerType::kElasticPd;
  if (elastic_pd && !s.plant.elastic) {
    err.add("controller.type", "elastic_pd drives the motor side of elastic joints: needs plant.elastic = true");
  }
  if (s.controller.friction_compensation_gain_per_s > 0.0 && s.controller.type == ControllerType::kPositionLoop) {
    err.add("controller.friction_compensation_gain_per_s",
            "compensation subtracts r_F from a torque command: a closed architecture (position_loop) has none");
  }
  if (s.controller.friction_compensation_gain_per_s > 0.0 && s.plant.elastic && !elastic_pd) {
    err.add("controller.friction_compensation_gain_per_s",
            "on elastic joints the motor-side r_F (vsa.h) is subtracted from the motor torque: needs controller.type = elastic_pd");
  }
  auto check_strategy = [&](Strategy strategy, const std::string& where) {
    const std::string name = to_string(strategy);
    const bool elastic =
        strategy == Strategy::kFloating || strategy == Strategy::kReflexTorque || strategy == Strategy::kAdmittance;
    if (elastic && !(s.plant.elastic && elastic_pd)) {
      err.add(where, "'" + name + "' is an elastic-joint strategy (motor torque on the DLR joint-torque loop): "
                     "needs plant.elastic = true and controller.type = elastic_pd");
    }
    if (!elastic && elastic_pd && (strategy == Strategy::kReflex || strategy == Strategy::kZeroGravity)) {
      err.add(where, "'" + name + "' commands link torques (rigid arm); with elastic_pd use floating, "
                     "reflex_torque, admittance or stop_hold");
    }
  };
  for (int k = 1; k <= 4; ++k) {
    check_strategy(s.reaction.by_severity[static_cast<std::size_t>(k)],
                   s.reaction.portfolio ? "reaction.portfolio.severity_" + std::to_string(k)
                                        : std::string("reaction.strategy"));
    if (!s.reaction.portfolio) break;
  }
  const ElasticExpect& e = s.expect.elastic;
  if (e.versus_reaction) {
    check_strategy(*e.versus_reaction, "expect.elastic.versus.reaction");
    if (s.reaction.portfolio) {
      err.add("expect.elastic.versus", "compares one strategy with another: give reaction.strategy, not a portfolio");
    } else if (*e.versus_reaction == s.reaction.strategy) {
      err.add("expect.elastic.versus.reaction", "is the scenario's own strategy: the comparison would be with itself");
    }
  }
  const bool any_elastic_expect = e.joint > 0 || e.max_contact_time_s || e.min_peak_head_acceleration_g ||
                                  e.max_peak_head_acceleration_g || e.versus_reaction;
  if (any_elastic_expect && !s.plant.elastic) err.add("expect.elastic", "needs plant.elastic = true");
  bool head = false;
  for (const ContactSpec& c : s.contacts) head = head || c.type == ContactType::kDummyHead;
  const bool head_keys = e.min_peak_head_acceleration_g || e.max_peak_head_acceleration_g ||
                         e.max_peak_head_acceleration_ratio;
  if (head_keys && !head) err.add("expect.elastic", "head-acceleration keys need a contact of type dummy_head");
  if (e.max_admittance_tracking_error && (s.reaction.portfolio || s.reaction.strategy != Strategy::kAdmittance)) {
    err.add("expect.elastic.max_admittance_tracking_error", "only defined for reaction.strategy = admittance");
  }
}

// The blocks of energy_phases.h, closed_arch.h and payload_id.h, and how they combine with
// the rest: a closed architecture (controller.type = position_loop) has only q_ref out, so
// only a stop can react; its block is required then and refused otherwise.
void read_rigid_extensions(ObjectReader& top, const RobotInfo& robot, Scenario& s) {
  if (auto o = top.object("energy_residual", false)) read_energy_residual(*o, s.energy_residual);
  if (const json* a = top.array("phases", false)) read_phases(*a, "phases", s, top.errors(), s.phases);
  const bool position_loop = s.controller.type == ControllerType::kPositionLoop;
  if (position_loop) {
    s.closed_arch.enabled = true;
    s.closed_arch.drive_kp = s.controller.kp;
    s.closed_arch.drive_kd = s.controller.kd;
    if (!top.has("closed_architecture")) {
      top.errors().add("closed_architecture", "required with controller.type = position_loop (motor currents, detector)");
    }
    // core ReactionManager, position_controlled: only a frozen reference (stop_hold) or the
    // path's time scaling can be sent to a position drive (stop_brake needs brakes the SIL
    // plant does not have; the others need torque commands).
    std::vector<Strategy> used(s.reaction.by_severity.begin() + 1, s.reaction.by_severity.end());
    used.push_back(s.reaction.intentional);
    for (const Strategy x : used) {
      if (x != Strategy::kNone && x != Strategy::kStopHold && x != Strategy::kTimeScaling) {
        top.errors().add("reaction.strategy", std::string("'") + to_string(x) + "' cannot run on a closed architecture (controller.type = "
                                                           "position_loop: only q_ref is sent): use none, stop_hold or time_scaling");
        break;
      }
    }
  } else if (top.has("closed_architecture")) {
    top.errors().add("closed_architecture", std::string("only with controller.type = position_loop (got '") +
                                                name_of(s.controller.type) + "')");
  }
  if (auto o = top.object("closed_architecture", false)) {
    if (position_loop) read_closed_architecture(*o, robot, s.closed_arch);
  }
  if (auto o = top.object("payload", false)) read_payload(*o, s, s.payload);
  if (auto o = top.object("methods", false)) read_methods(*o, robot, s, s.methods);
}

// FNV-1a 64 (Fowler/Noll/Vo): the cache key of a URDF robot. Not a cryptographic hash: it
// only names a cache entry, whose build is tracked by its own build system.
void fnv1a(std::uint64_t& h, const std::string& bytes) {
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ull;
  }
  // a field separator that cannot be confused with the bytes: their length
  const std::string n = "\x1f" + std::to_string(bytes.size()) + "\x1f";
  for (const char c : n) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ull;
  }
}

// A regular file of at most 64 MiB (a robot description; a path such as /dev/zero or a FIFO
// must not hang the loader).
bool read_file_bytes(const std::string& path, std::string& out) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return false;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec || size > (std::uintmax_t{64} << 20)) return false;
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return false;
  out = text.str();
  return true;
}

// "robot": {"urdf", "root", "tip", "config", "lock", "name"} (SCENARIO_FORMAT.md "robot"). The
// URDF itself is checked by the code generator (its file:line messages), not here.
bool read_robot_object(ObjectReader o, const std::string& scenario_file, RobotDescription& d) {
  const std::size_t before = o.errors().lines->size();
  d = RobotDescription{};
  std::string urdf, config;
  std::string urdf_bytes, config_bytes;
  if (o.string("urdf", urdf, true)) {
    d.urdf = std::filesystem::absolute(resolve_relative_to(scenario_file, urdf)).lexically_normal().string();
    if (!read_file_bytes(d.urdf, urdf_bytes))
      o.errors().add(o.key_path("urdf"), d.urdf + ": cannot read the URDF file (not a readable regular file of at most 64 MiB; paths are relative to the scenario file)");
  }
  o.string("root", d.root, true);
  o.string("tip", d.tip, true);
  if (o.string("config", config, false)) {
    d.config = std::filesystem::absolute(resolve_relative_to(scenario_file, config)).lexically_normal().string();
    if (!read_file_bytes(d.config, config_bytes))
      o.errors().add(o.key_path("config"), d.config + ": cannot read the robot config file (not a readable regular file of at most 64 MiB)");
  }
  if (auto l = o.object("lock", false)) {
    const json* lj = o.get("lock", false);
    for (auto it = lj->begin(); it != lj->end(); ++it) {
      double v = 0.0;
      // a locked joint's position [rad or m]: the generator checks it against the joint's limits
      if (l->number(it.key(), v, true, -1e6, 1e6)) d.locks.emplace_back(it.key(), v);
    }
    std::sort(d.locks.begin(), d.locks.end());
  }
  auto identifier = [](const std::string& x) {
    if (x.empty() || x.size() > 64 || std::isdigit(static_cast<unsigned char>(x[0]))) return false;
    for (const char c : x) {
      if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
    }
    return true;
  };
  if (o.string("name", d.name, false)) {
    if (!identifier(d.name))
      o.errors().add(o.key_path("name"), "'" + d.name + "' is not a C++ identifier [A-Za-z_][A-Za-z0-9_]* of at most 64 characters");
  } else if (!d.urdf.empty()) {
    // default: the URDF file's stem, made an identifier
    std::string stem = std::filesystem::path(d.urdf).stem().string();
    for (char& c : stem) {
      if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) c = '_';
    }
    if (stem.empty() || std::isdigit(static_cast<unsigned char>(stem[0]))) stem = "robot_" + stem;
    d.name = stem.substr(0, 64);
  }
  for (const char* shipped : {"panda", "ur5", "planar2r"}) {
    if (d.name == shipped)
      o.errors().add(o.key_path(o.has("name") ? "name" : "urdf"),
                     "the model name '" + d.name + "' is a shipped robot's: give another with \"name\"");
  }
  o.finish();
  if (o.errors().lines->size() != before) return false;
  std::uint64_t h = 14695981039346656037ull;
  fnv1a(h, urdf_bytes);
  fnv1a(h, d.root);
  fnv1a(h, d.tip);
  fnv1a(h, config_bytes);
  for (const auto& l : d.locks) {
    char v[40];
    std::snprintf(v, sizeof v, "%.17g", l.second);
    fnv1a(h, l.first + "=" + v);
  }
  fnv1a(h, d.name);
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  d.key = hex;
  return true;
}

bool parse_scenario_checked(const std::string& text, const std::string& file, Scenario& s,
                            std::vector<std::string>& errors) {
  const std::size_t errors_before = errors.size();
  Errors err{file, &errors};
  json root;
  // strict_json: a duplicate key (the last would win silently), a NUL byte (the rest would be
  // ignored) and a number outside the double range (nlohmann throws out_of_range) are
  // reported with line and column, like a syntax error.
  strict_json::Failure failure;
  if (!strict_json::parse_strict(text, root, failure, /*ignore_comments=*/true)) {
    const std::string at = " (line " + std::to_string(failure.line) + ", column " + std::to_string(failure.column) + ")";
    if (!failure.key_path.empty()) {
      err.add(failure.key_path, "duplicate key" + at);
    } else if (failure.reason.rfind("NUL", 0) == 0 || failure.reason.rfind("number out of range", 0) == 0) {
      err.add("", failure.reason + at);
    } else {
      err.add("", "not valid JSON: " + failure.reason);  // nlohmann's reason names line and column
    }
    return false;
  }
  if (!root.is_object()) {
    err.add("", std::string("a scenario is a JSON object, got ") + type_name(root));
    return false;
  }
  s = Scenario{};
  s.file = file;
  ObjectReader top(root, "", err);
  top.string("name", s.name, true);
  top.string("description", s.description, false);
  // The robot decides what the rest means (joint count, link names): check it first.
  const RobotInfo* robot = nullptr;
  if (auto ro = top.has("robot") && top.get("robot", false)->is_object() ? top.object("robot", true) : std::nullopt) {
    if (read_robot_object(*ro, file, s.robot_description)) {
      s.robot = s.robot_description.name;
      s.robot_id = RobotId::kUrdf;
      robot = extra_robot();
      if (robot == nullptr || extra_robot_key() != s.robot_description.key) {
        robot = nullptr;
        err.add("robot", "this momenta-sil was not built for " + s.robot_description.urdf +
                             ": run the scenario through ./momenta sil (or momenta-sil SCENARIO), which generates and "
                             "compiles that robot first (robot_variant.h)");
      }
    }
  } else if (top.string("robot", s.robot, true)) {
    robot = find_robot(s.robot);
    if (robot != nullptr && !parse_name(s.robot, s.robot_id)) {
      err.add("robot", "'" + s.robot + "' has no runner (robots.cpp knows it, scenario_enums.h RobotId does not)");
      robot = nullptr;
    } else if (robot == nullptr) {
      std::vector<std::string> names;
      for (const auto& r : known_robots()) names.push_back(r.name);
      err.add("robot", "unknown robot '" + s.robot + "' (known: " + ObjectReader::join(names) + ")");
    }
  }
  top.number("duration_s", s.duration_s, true, 0.0, 7200.0, true);
  top.number("control_dt_s", s.control_dt_s, false, 1e-5, 0.01);
  if (robot == nullptr) {
    // Without a robot the remaining keys cannot be checked; mark them known so only the
    // robot error is reported.
    for (const char* k : {"plant", "sensors", "initial", "trajectory", "controller", "contacts", "estimator", "detector",
                          "intent", "reaction", "output", "expect", "energy_residual", "phases",
                          "closed_architecture", "payload", "variable_stiffness", "methods"}) {
      top.get(k, false);
    }
    top.finish();
    return false;
  }
  if (auto o = top.object("plant", false)) read_plant(*o, *robot, s, s.plant);
  if (auto o = top.object("sensors", false)) read_sensors(*o, s.sensors);
  if (auto o = top.object("initial", false)) {
    if (o->vector("q", s.q_initial, true, robot->dof)) check_within_limits(*robot, s.q_initial, o->key_path("q"), err);
    s.qd_initial.assign(static_cast<std::size_t>(robot->dof), 0.0);
    o->vector("qd", s.qd_initial, false, robot->dof, -100.0, 100.0);
    o->finish();
  }
  if (auto o = top.object("trajectory", true)) read_trajectory(*o, *robot, s, s.trajectory);
  if (auto o = top.object("controller", true)) read_controller(*o, *robot, s.controller);
  if (const json* c = top.array("contacts", false)) {
    for_each_object(*c, "contacts", err, "", [&](ObjectReader& o) {
      ContactSpec spec;
      read_contact(o, *robot, s, spec);
      s.contacts.push_back(spec);
    });
  }
  if (auto o = top.object("estimator", false)) read_estimator(*o, s.estimator);
  if (auto o = top.object("detector", true)) read_detector(*o, *robot, file, s.detector);
  if (auto o = top.object("intent", false)) read_intent(*o, s.intent);
  if (auto o = top.object("reaction", false)) read_reaction(*o, s, s.reaction);
  if (auto o = top.object("output", false)) read_output(*o, s.output);
  read_rigid_extensions(top, *robot, s);  // energy_residual, phases, closed_architecture, payload
  if (auto o = top.object("variable_stiffness", false)) read_variable_stiffness(*o, *robot, s, s.vsa);
  if (auto o = top.object("expect", true)) read_expect(*o, *robot, s, s.expect);
  top.finish();
  if (s.plant.integration_dt_s == 0.0) s.plant.integration_dt_s = s.control_dt_s / 4.0;
  check_elastic_consistency(s, err);
  // through_can carries what the drives' JointState frames carry: q, q̇ and one effort of kind
  // joint torque (the controller node rejects a motor-current effort); sensors outside the
  // catalogue would bypass the bus, so the scenarios that need them are refused, not half-wired.
  if (s.sensors.through_can != CanBus::kOff) {
    if (s.plant.elastic) {
      err.add("sensors.through_can", "the catalogue's joint-state frames carry no motor-side position (elastic joints)");
    }
    if (s.closed_arch.enabled) {
      err.add("sensors.through_can", "a closed architecture's effort is a motor current, which the controller node rejects");
    }
    if (s.controller.friction_compensation_gain_per_s > 0.0) {
      err.add("sensors.through_can", "friction compensation needs the joint torque sensors, which the catalogue does not carry");
    }
    if (robot->dof > 8) err.add("sensors.through_can", "the catalogue carries at most 8 joints");
  }
  const double cycles = s.duration_s / s.control_dt_s;
  if (cycles > 1e8) err.add("duration_s", "more than 1e8 control cycles (" + fmt(cycles) + "): split the run");
  // trace.csv: one row per trace_decimation cycles; 1 + 7 DoF + 11 columns at least (run.cpp
  // trace_columns; elastic joints, phases and the closed architecture add more)
  const double trace_values = (cycles / s.output.trace_decimation + 1.0) * (12.0 + 7.0 * robot->dof);
  if (trace_values > kMaxTraceValues)
    err.add("output.trace_decimation", "the trace would hold about " + fmt(trace_values) + " values (at most " +
                                           fmt(kMaxTraceValues) + "): raise trace_decimation or shorten the run");
  return errors.size() == errors_before;
}

}  // namespace

bool parse_scenario(const std::string& text, const std::string& file, Scenario& s, std::vector<std::string>& errors) {
  try {
    return parse_scenario_checked(text, file, s, errors);
  } catch (const std::exception& e) {  // a json type_error/out_of_range the readers missed: an input error, never an abort
    errors.push_back(file + ": (top level): cannot be read: " + e.what());
    return false;
  }
}

bool read_robot_description(const std::string& text, const std::string& file, RobotDescription& d,
                            std::vector<std::string>& errors) {
  try {
    const json root = json::parse(text, nullptr, /*allow_exceptions=*/false, /*ignore_comments=*/true);
    if (!root.is_object()) return false;
    const auto it = root.find("robot");
    if (it == root.end() || !it->is_object()) return false;
    Errors err{file, &errors};
    return read_robot_object(ObjectReader(*it, "robot", err), file, d);
  } catch (const std::exception&) {  // the full loader reports it
    return false;
  }
}

bool load_scenario(const std::string& path, Scenario& out, std::vector<std::string>& errors) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    errors.push_back(path + ": cannot open the file for reading");
    return false;
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) {
    errors.push_back(path + ": read error");
    return false;
  }
  return parse_scenario(text.str(), path, out, errors);
}

}  // namespace momenta::sil_runner
