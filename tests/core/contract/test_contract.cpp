// The failure contract of core/ (the table at the top of core/include/momenta/faults.h),
// checked on every core class that has Params, set_params and a per-sample call:
//   a NaN parameter            validate(&f) and validate() -> kInvalidParameter, f has the
//                              class's documented bit; set_params(p, &f) the same; every
//                              later call -> kInvalidParameter with the same bit;
//   the dt_s argument 0, < 0, NaN (classes with one) -> kInvalidInput + kBadSampleTime,
//                              and the next call with a good dt_s is accepted (a bad
//                              sample, not a configuration);
//   a NaN input                -> kInvalidInput + kNonFiniteInput;
//   valid params, good inputs  -> kOk (so the failures above come from the fault alone).
// One row per class: a class that deviates from the table fails its row by name.
// planar2r (2R): the cheapest generated model; the contract does not depend on the robot.
#include <momenta/control/cartesian_impedance.h>
#include <momenta/control/joint_controllers.h>
#include <momenta/detection/collision_detector.h>
#include <momenta/detection/contact_point.h>
#include <momenta/detection/contact_wrench.h>
#include <momenta/detection/current_signal_detector.h>
#include <momenta/detection/industrial_baselines.h>
#include <momenta/detection/isolation.h>
#include <momenta/detection/wrist_ft_fusion.h>
#include <momenta/estimation/numerical_differentiation.h>
#include <momenta/estimation/reduced_order_velocity_observer.h>
#include <momenta/faults.h>
#include <momenta/identification/current_sign_retrieval.h>
#include <momenta/identification/payload.h>
#include <momenta/pipeline/collision_pipeline.h>
#include <momenta/control/elastic_gravity.h>
#include <momenta/reaction/elastic_gravity_cancellation.h>
#include <momenta/reaction/reaction_manager.h>
#include <momenta/reaction/strategies.h>
#include <momenta/reaction/task_preservation.h>
#include <momenta/reaction/time_scaling.h>
#include <momenta/residuals/residuals.h>
#include <momenta/residuals/unsigned_current_residual.h>
#include <momenta/robots/planar2r.h>

#include <cfenv>
#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <CppUTest/TestHarness.h>

namespace {

using namespace momenta;
using Robot = robots::planar2r;
using V = Robot::Vector<double>;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kT = 1e-3;

// What one call of the class's per-sample function needs to know.
struct Call {
  double dt_s = kT;        // the dt_s argument (classes without one ignore it)
  bool nan_input = false;  // one input coefficient NaN
};

// One class: set_params with valid or NaN-spoilt parameters, then a warm-up call with good
// inputs where the class needs an anchor (not with bad parameters), then `call`.
struct Row {
  std::string name;
  std::uint32_t bad_param_bit;  // the bit its header documents for the spoilt field
  bool has_dt;
  // validate(&f) of the spoilt params; validate() of the same.
  std::function<Status(FaultWord*)> validate_bad;
  // set_params(valid or spoilt, &set) then call(s): returns the status of the LAST call and
  // the bits of every call in `calls` (not the set_params word).
  std::function<Status(bool bad_params, const std::vector<Call>& calls, FaultWord& set, FaultWord& calls_faults)> run;
};

V vec(double a, double b) { return (V() << a, b).finished(); }
V input(const Call& c, double value = 0.1) { return c.nan_input ? vec(value, kNaN) : V::Constant(value); }

// The generic driver: `make` builds valid Params, `spoil` puts a NaN into one field, `warm`
// anchors a fresh object with a good sample (may be a no-op), `step` is the per-sample call.
template <class C, class P, class Make, class Spoil, class Warm, class Step>
Row row(std::string name, std::uint32_t bit, bool has_dt, Make make, Spoil spoil, Warm warm, Step step) {
  Row r;
  r.name = std::move(name);
  r.bad_param_bit = bit;
  r.has_dt = has_dt;
  r.validate_bad = [make, spoil](FaultWord* f) {
    P p = make();
    spoil(p);
    return p.validate(f);
  };
  r.run = [make, spoil, warm, step](bool bad, const std::vector<Call>& calls, FaultWord& set, FaultWord& faults) {
    P p = make();
    if (bad) spoil(p);
    C c;
    const Status st = c.set_params(p, &set);
    if (bad && st != Status::kInvalidParameter) return Status::kOk;  // reported by the caller's check
    if (!bad) {
      FaultWord warm_faults;
      warm(c, warm_faults);
    }
    Status last = Status::kOk;
    for (const Call& call : calls) last = step(c, call, faults);
    return last;
  };
  return r;
}

auto no_warm = [](auto&, FaultWord&) {};

std::vector<Row> rows() {
  std::vector<Row> out;
  // --- estimation/
  {
    using C = ReducedOrderVelocityObserver<Robot, double>;
    out.push_back(row<C, C::Params>(
        "ReducedOrderVelocityObserver", fault::kBadGain, true, [] { return C::Params{}; },
        [](C::Params& p) { p.gain_per_s = kNaN; }, [](C& c, FaultWord& f) { c.reset(V::Zero(), V::Zero(), f); },
        [](C& c, const Call& k, FaultWord& f) { return c.update(input(k, 1e-4), V::Zero(), k.dt_s, f); }));
  }
  {
    using C = NumericalDifferentiation<Robot, double>;
    out.push_back(row<C, C::Params>(
        "NumericalDifferentiation", fault::kBadThreshold, true, [] { return C::Params{}; },
        [](C::Params& p) { p.max_joint_speed_rad_s = kNaN; },
        [](C& c, FaultWord& f) { c.reset(V::Zero(), V::Zero(), f); },
        [](C& c, const Call& k, FaultWord& f) { return c.update(input(k, 1e-4), k.dt_s, f); }));
  }
  // --- residuals/
  {
    using C = MomentumResidual<Robot, double>;
    out.push_back(row<C, C::Params>(
        "MomentumResidual", fault::kBadGain, true, [] { return C::Params::uniform(25.0); },
        [](C::Params& p) { p.gain_per_s(1) = kNaN; }, no_warm,
        [](C& c, const Call& k, FaultWord& f) { return c.update(V::Zero(), input(k), V::Zero(), k.dt_s, f); }));
  }
  {
    using C = EnergyResidual<Robot, double>;
    out.push_back(row<C, C::Params>(
        "EnergyResidual", fault::kBadGain, true, [] { return C::Params::uniform(25.0); },
        [](C::Params& p) { p.gain_per_s = kNaN; }, no_warm,
        [](C& c, const Call& k, FaultWord& f) { return c.update(V::Zero(), input(k), V::Zero(), k.dt_s, f); }));
  }
  {
    using C = ElasticJointResidual<Robot, double>;
    out.push_back(row<C, C::Params>(
        "ElasticJointResidual", fault::kBadThreshold, true, [] { return C::Params::uniform(25.0); },
        [](C::Params& p) { p.max_position_step(0) = kNaN; }, no_warm,
        [](C& c, const Call& k, FaultWord& f) { return c.update(V::Zero(), input(k), V::Zero(), k.dt_s, f); }));
  }
  {
    using C = FrictionResidual<Robot, double>;
    out.push_back(row<C, C::Params>(
        "FrictionResidual", fault::kBadGain, true, [] { return C::Params::uniform(25.0, V::Constant(0.5)); },
        [](C::Params& p) { p.motor_inertia(0) = kNaN; }, no_warm,
        [](C& c, const Call& k, FaultWord& f) {
          return c.update(V::Zero(), input(k), V::Zero(), V::Zero(), k.dt_s, f);
        }));
  }
  {
    using C = UnsignedCurrentResidual<Robot, double>;
    out.push_back(row<C, C::Params>(
        "UnsignedCurrentResidual", fault::kBadThreshold, true,
        [] {
          C::Params p;
          p.residual = MomentumResidual<Robot, double>::Params::uniform(25.0);
          p.threshold_Nm = V::Constant(1.0);
          return p;
        },
        [](C::Params& p) { p.threshold_Nm(1) = kNaN; }, no_warm,
        [](C& c, const Call& k, FaultWord& f) {
          return c.update(V::Zero(), input(k), V::Zero(), V::Zero(), k.dt_s, f);
        }));
  }
  // --- detection/
  {
    using C = CollisionDetector<Robot, double>;
    out.push_back(row<C, C::Params>(
        "CollisionDetector", fault::kBadThreshold, false,
        [] { return C::Params::from_rated_torque(V::Constant(10.0), 0.05, 0.1, 1.0, 2.0); },
        [](C::Params& p) { p.cruising.contact(0) = kNaN; }, no_warm,
        [](C& c, const Call& k, FaultWord& f) { return c.update(input(k), MotionPhase::kCruising, f); }));
  }
  {
    using C = CollisionIsolator<Robot, double>;
    out.push_back(row<C, C::Params>(
        "CollisionIsolator", fault::kBadThreshold, false,
        [] {
          C::Params p;
          p.significance_threshold = V::Constant(0.5);
          return p;
        },
        [](C::Params& p) { p.significance_threshold(0) = kNaN; }, no_warm,
        [](C& c, const Call& k, FaultWord& f) { return c.update(input(k), f); }));
  }
  {
    using C = CurrentSignalDetector<Robot, double>;
    out.push_back(row<C, C::Params>(
        "CurrentSignalDetector", fault::kBadGain, true,
        [] {
          C::Params p;
          p.high_pass_cutoff_rad_s = V::Constant(50.0);
          p.low_pass_cutoff_rad_s = V::Constant(5.0);
          p.collision_base_A = V::Constant(1.0);
          p.contact_base_A = V::Constant(0.5);
          p.max_current_A = V::Constant(10.0);
          return p;
        },
        [](C::Params& p) { p.low_pass_cutoff_rad_s(1) = kNaN; }, no_warm,
        [](C& c, const Call& k, FaultWord& f) {
          return c.update(input(k), V::Zero(), V::Zero(), V::Zero(), k.dt_s, f);
        }));
  }
  {
    using C = TorqueVariationDetector<Robot, double>;
    out.push_back(row<C, C::Params>(
        "TorqueVariationDetector", fault::kBadThreshold, false,
        [] {
          C::Params p;
          p.threshold = V::Constant(1.0);
          return p;
        },
        [](C::Params& p) { p.threshold(0) = kNaN; }, no_warm,
        [](C& c, const Call& k, FaultWord& f) { return c.update(input(k), f); }));
  }
  {
    using C = NominalTorqueDetector<Robot, double>;
    out.push_back(row<C, C::Params>(
        "NominalTorqueDetector", fault::kBadThreshold, false,
        [] {
          C::Params p;
          p.threshold_Nm = V::Constant(1.0);
          return p;
        },
        [](C::Params& p) { p.threshold_Nm(1) = kNaN; }, no_warm,
        [](C& c, const Call& k, FaultWord& f) { return c.update(input(k), V::Zero(), V::Zero(), V::Zero(), f); }));
  }
  {
    using C = ModelTorqueDetector<Robot, double>;
    out.push_back(row<C, C::Params>(
        "ModelTorqueDetector", fault::kBadGain, true,
        [] {
          C::Params p;
          p.threshold_Nm = V::Constant(1.0);
          p.low_pass = true;
          return p;
        },
        [](C::Params& p) { p.cutoff_rad_s = kNaN; }, no_warm,
        [](C& c, const Call& k, FaultWord& f) { return c.update(V::Zero(), input(k), V::Zero(), k.dt_s, f); }));
  }
  {
    using C = ParallelSimulationDetector<Robot, double>;
    out.push_back(row<C, C::Params>(
        "ParallelSimulationDetector", fault::kBadThreshold, true,
        [] {
          C::Params p;
          p.velocity_threshold_rad_s = V::Constant(0.5);
          p.position_threshold_rad = V::Constant(0.1);
          return p;
        },
        [](C::Params& p) { p.resync_period_s = kNaN; }, no_warm,
        [](C& c, const Call& k, FaultWord& f) { return c.update(V::Zero(), input(k), V::Zero(), k.dt_s, f); }));
  }
  {
    using C = WristFtFusion<Robot, double>;
    out.push_back(row<C, C::Params>(
        "WristFtFusion", fault::kBadThreshold, true,
        [] {
          C::Params p;
          p.residual_threshold_Nm = V::Constant(1.0);
          p.force_threshold_N = 5.0;
          p.moment_threshold_Nm = 1.0;
          p.max_force_N = 100.0;
          p.max_moment_Nm = 10.0;
          return p;
        },
        [](C::Params& p) { p.force_threshold_N = kNaN; }, no_warm,
        [](C& c, const Call& k, FaultWord& f) {
          Robot::Vector6<double> w = Robot::Vector6<double>::Zero();
          if (k.nan_input) w(2) = kNaN;
          return c.update(V::Zero(), w, k.dt_s, f);
        }));
  }
  {
    using C = ContactWrenchEstimator<Robot, double, ContactModel::kForce>;
    out.push_back(row<C, C::Params>(
        "ContactWrenchEstimator", fault::kBadGain, false, [] { return C::Params{}; },
        [](C::Params& p) { p.max_damping = kNaN; }, no_warm,
        [](C& c, const Call& k, FaultWord& f) {
          // body 1 of a 2R arm: 2 joints for 3 unknowns is ill-conditioned by rank, a result
          // nonetheless (kIllConditioned); what is checked here is what comes before it.
          const Status st = c.estimate(input(k), 1, Eigen::Vector3d(0.1, 0.0, 0.0), V::Constant(0.3), f);
          return st == Status::kIllConditioned ? Status::kOk : st;
        }));
  }
  {
    using C = ContactPointEstimator<Robot, double>;
    out.push_back(row<C, C::Params>(
        "ContactPointEstimator", fault::kBadGain, false, [] { return C::Params{}; },
        [](C::Params& p) { p.min_force = kNaN; }, no_warm,
        [](C& c, const Call& k, FaultWord& f) {
          const Status st = c.estimate(input(k), 1, V::Constant(0.3), f);
          return st == Status::kIllConditioned ? Status::kOk : st;  // 2R: chain too short (a result)
        }));
  }
  // --- identification/
  {
    using C = PayloadEstimator<Robot, double>;
    out.push_back(row<C, C::Params>(
        "PayloadEstimator", fault::kBadThreshold, false, [] { return C::Params{}; },
        [](C::Params& p) { p.max_fit_rms = kNaN; }, no_warm,
        [](C& c, const Call& k, FaultWord& f) {
          return c.add_static_sample(V::Constant(0.3), V::Zero(), input(k), f);
        }));
  }
  {
    using C = CurrentSignRetrieval<Robot, double>;
    out.push_back(row<C, C::Params>(
        "CurrentSignRetrieval", fault::kBadThreshold, false,
        [] {
          C::Params p;
          p.zero_level_Nm = V::Constant(0.1);
          p.start_level_Nm = V::Constant(0.5);
          return p;
        },
        [](C::Params& p) { p.zero_level_Nm(0) = kNaN; }, no_warm,
        [](C& c, const Call& k, FaultWord& f) { return c.update(input(k), V::Constant(1.0), f); }));
  }
  // --- control/
  {
    using C = JointPdGravity<Robot, double>;
    out.push_back(row<C, C::Params>(
        "JointPdGravity", fault::kBadGain, false, [] { return C::Params::uniform(100.0, 10.0); },
        [](C::Params& p) { p.kd(1) = kNaN; }, no_warm,
        [](C& c, const Call& k, FaultWord& f) {
          V tau;
          return c.compute(V::Zero(), input(k), V::Zero(), V::Zero(), tau, f);
        }));
  }
  {
    using C = ComputedTorque<Robot, double>;
    out.push_back(row<C, C::Params>(
        "ComputedTorque", fault::kBadGain, false, [] { return C::Params::uniform(100.0, 20.0); },
        [](C::Params& p) { p.kp(0) = kNaN; }, no_warm,
        [](C& c, const Call& k, FaultWord& f) {
          V tau;
          return c.compute(V::Zero(), V::Zero(), V::Zero(), V::Zero(), input(k), tau, f);
        }));
  }
  {
    using C = ElasticJointPd<Robot, double>;
    out.push_back(row<C, C::Params>(
        "ElasticJointPd", fault::kBadGain, false,
        [] {
          C::Params p;
          p.gains = JointGains<Robot, double>::uniform(100.0, 10.0);
          p.elastic = ElasticGravity<Robot, double>::Params::uniform(5000.0);
          return p;
        },
        [](C::Params& p) { p.elastic.stiffness_Nm_per_rad(1) = kNaN; }, no_warm,
        [](C& c, const Call& k, FaultWord& f) {
          V tau;
          return c.compute(V::Zero(), V::Zero(), input(k), tau, f);
        }));
  }
  {
    using C = PositionReference<Robot, double>;
    out.push_back(row<C, C::Params>(
        "PositionReference", fault::kBadGain, true, [] { return C::Params::from_model(); },
        [](C::Params& p) { p.max_velocity(0) = kNaN; }, no_warm,
        [](C& c, const Call& k, FaultWord& f) {
          V q_ref;
          return c.compute(input(k), k.dt_s, q_ref, f);
        }));
  }
  {
    using C = CartesianImpedance<Robot, double>;
    out.push_back(row<C, C::Params>(
        "CartesianImpedance", fault::kBadGain, false, [] { return C::Params::uniform(500.0, 50.0, 20.0, 2.0); },
        [](C::Params& p) { p.stiffness(3) = kNaN; }, no_warm,
        [](C& c, const Call& k, FaultWord& f) {
          V tau;
          return c.compute(V::Constant(0.3), input(k), Eigen::Vector3d(0.5, 0.5, 0.0), Eigen::Matrix3d::Identity(),
                           Robot::Vector6<double>::Zero(), tau, f);
        }));
  }
  // --- reaction/
  {
    using C = ElasticGravity<Robot, double>;
    out.push_back(row<C, C::Params>(
        "ElasticGravity", fault::kBadGain, false, [] { return C::Params::uniform(5000.0); },
        [](C::Params& p) { p.stiffness_Nm_per_rad(0) = kNaN; }, no_warm,
        [](C& c, const Call& k, FaultWord& f) {
          V theta_d;
          return c.motor_reference(input(k), theta_d, f);
        }));
  }
  {
    using C = ElasticGravityCancellation<Robot, double>;
    out.push_back(row<C, C::Params>(
        "ElasticGravityCancellation", fault::kBadGain, false,
        [] {
          C::Params p;
          p.stiffness_Nm_per_rad = V::Constant(5000.0);
          p.motor_inertia_kgm2 = V::Constant(0.5);
          return p;
        },
        [](C::Params& p) { p.link_damping_Nms_per_rad(1) = kNaN; }, no_warm,
        [](C& c, const Call& k, FaultWord& f) {
          C::Output o;
          return c.compute(V::Zero(), V::Zero(), input(k), V::Zero(), o, f);
        }));
  }
  {
    using C = TimeScaling<double>;
    out.push_back(row<C, C::Params>(
        "TimeScaling", fault::kBadGain, true,
        [] {
          C::Params p;
          p.s_end = 2.0;
          return p;
        },
        [](C::Params& p) { p.slow_ratio = kNaN; }, no_warm,
        [](C& c, const Call& k, FaultWord& f) { return c.step(k.dt_s, f); }));
  }
  {
    using C = TaskPreservingReflex<Robot, double>;
    out.push_back(row<C, C::Params>(
        "TaskPreservingReflex", fault::kBadGain, false,
        [] {
          C::Params p;
          p.reflex_gain = V::Constant(1.0);
          p.relax_on_Nm = 2.0;
          p.relax_off_Nm = 1.0;
          p.abort_on_Nm = 10.0;
          p.abort_off_Nm = 5.0;
          p.abort_task_error_m = 0.1;
          p.abort_task_error_off_m = 0.05;
          return p;
        },
        [](C::Params& p) { p.reflex_gain(0) = kNaN; }, no_warm,
        [](C& c, const Call& k, FaultWord& f) {
          Command<Robot, double> cmd;
          const Status st = c.compute(V::Constant(0.3), input(k, 0.0), V::Zero(), 0.0, cmd, f);
          return st == Status::kIllConditioned ? Status::kOk : st;  // 2R: projection singular
        }));
  }
  {
    using C = ElasticReaction<Robot, double>;
    out.push_back(row<C, C::Params>(
        "ElasticReaction", fault::kBadGain, true,
        [] {
          C::Params p;
          p.gravity = ElasticGravity<Robot, double>::Params::uniform(5000.0);
          p.kd = p.kp_admittance = p.reflex_gain = p.admittance_gain = V::Constant(1.0);
          return p;
        },
        [](C::Params& p) { p.kd(0) = kNaN; }, no_warm,
        [](C& c, const Call& k, FaultWord& f) {
          ElasticJointState<Robot, double> x;
          x.theta = input(k, 0.0);
          Command<Robot, double> cmd;
          return c.compute(Strategy::kAdmittance, x, k.dt_s, cmd, f);
        }));
  }
  // --- pipeline/: its dt argument is `periods` (a count of T): 0 is the bad one.
  {
    using C = CollisionPipeline<Robot, double>;
    out.push_back(row<C, C::Params>(
        "CollisionPipeline", fault::kBadGain, true, [] { return default_params<Robot, double>(kT); },
        [](C::Params& p) { p.residual.gain_per_s(0) = kNaN; },
        [](C& c, FaultWord& f) {
          C::Output o;
          c.step(V::Zero(), V::Zero(), o, f);
        },
        [](C& c, const Call& k, FaultWord& f) {
          C::Output o;
          const int periods = k.dt_s == kT ? 1 : (k.dt_s == 2 * kT ? 2 : 0);
          return c.step(input(k, 0.0), V::Zero(), o, f, periods);
        }));
  }
  return out;
}

}  // namespace

TEST_GROUP(CoreContract){void teardown() override{std::feclearexcept(FE_ALL_EXCEPT);
}  // NaN inputs on purpose
}
;

TEST(CoreContract, EveryClassStartsFromAWorkingConfiguration) {
  for (const Row& r : rows()) {
    FaultWord set, f;
    const Status st = r.run(false, {Call{}, Call{}}, set, f);
    CHECK_TEXT(st == Status::kOk, (r.name + ": good call not kOk").c_str());
    CHECK_TEXT(set.raw == 0u, (r.name + ": valid params set bits").c_str());
  }
}

TEST(CoreContract, ANaNParameterIsKInvalidParameterWithItsBitFromValidateSetParamsAndEveryCall) {
  for (const Row& r : rows()) {
    FaultWord vf;
    CHECK_TEXT(r.validate_bad(&vf) == Status::kInvalidParameter, (r.name + ": validate(&f)").c_str());
    CHECK_TEXT(vf.has(r.bad_param_bit), (r.name + ": validate bit").c_str());
    CHECK_TEXT(r.validate_bad(nullptr) == Status::kInvalidParameter, (r.name + ": validate()").c_str());
    FaultWord set, f;
    const Status st = r.run(true, {Call{}, Call{}, Call{}}, set, f);
    CHECK_TEXT(set.has(r.bad_param_bit), (r.name + ": set_params bit").c_str());
    CHECK_TEXT(st == Status::kInvalidParameter, (r.name + ": call after bad set_params").c_str());
    CHECK_TEXT(f.has(r.bad_param_bit), (r.name + ": call bit").c_str());
  }
}

TEST(CoreContract, ABadDtArgumentIsKInvalidInputWithKBadSampleTimeAndTheNextGoodSampleIsAccepted) {
  int checked = 0;
  for (const Row& r : rows()) {
    if (!r.has_dt) continue;
    for (double bad : {0.0, -kT, kNaN}) {
      FaultWord set, f;
      Call c;
      c.dt_s = bad;
      CHECK_TEXT(r.run(false, {c}, set, f) == Status::kInvalidInput, (r.name + ": bad dt status").c_str());
      CHECK_TEXT(f.has(fault::kBadSampleTime), (r.name + ": bad dt bit").c_str());
      FaultWord set2, f2;
      CHECK_TEXT(r.run(false, {c, Call{}}, set2, f2) == Status::kOk, (r.name + ": not accepted after bad dt").c_str());
    }
    ++checked;
  }
  CHECK(checked >= 14);  // every class with a dt_s argument is in the table above
}

TEST(CoreContract, ANaNInputIsKInvalidInputWithKNonFiniteInput) {
  for (const Row& r : rows()) {
    if (r.name == "TimeScaling") {
      // its only input is dt_s: a NaN is the dt_s row (kBadSampleTime), checked above
      continue;
    }
    FaultWord set, f;
    Call c;
    c.nan_input = true;
    CHECK_TEXT(r.run(false, {c}, set, f) == Status::kInvalidInput, (r.name + ": NaN input status").c_str());
    CHECK_TEXT(f.has(fault::kNonFiniteInput), (r.name + ": NaN input bit").c_str());
  }
}

// The table's own rows that no class above can show alone.
TEST(CoreContract, AnIndexOutOfRangeIsKBadIndexAndAnOverflowingResultIsKResultOverflow) {
  ContactWrenchEstimator<Robot, double, ContactModel::kForce> wrench;
  FaultWord f;
  CHECK(wrench.estimate(V::Zero(), Robot::kDof, Eigen::Vector3d::Zero(), V::Zero(), f) == Status::kInvalidInput);
  CHECK(f.has(fault::kBadIndex));
  CHECK_FALSE(f.has(fault::kSensorRange));

  // Finite inputs, non-finite result: a velocity limit of DBL_MAX lets 1e308 rad/s in, and
  // p = M q̇ overflows.
  auto p = MomentumResidual<Robot, double>::Params::uniform(25.0);
  p.max_velocity = V::Constant(std::numeric_limits<double>::max());
  MomentumResidual<Robot, double> r(p);
  FaultWord g;
  CHECK(r.update(V::Zero(), V::Zero(), V::Zero(), kT, g) == Status::kOk);
  CHECK(r.update(V::Zero(), V::Constant(1e308), V::Zero(), kT, g) == Status::kInvalidInput);
  CHECK(g.has(fault::kResultOverflow));
  CHECK_FALSE(g.has(fault::kSensorRange));
}

// Bit positions go onto CAN as-is (faults.h): one bit each, all in the core half.
TEST(CoreContract, CoreFaultBitsAreDistinctSingleBitsBelow16) {
  const std::uint32_t bits[] = {fault::kNonFiniteInput, fault::kPositionJump,     fault::kBadSampleTime,
                                fault::kBadGain,        fault::kNotInitialised,   fault::kFixedPointSaturation,
                                fault::kIllConditioned, fault::kObserverDiverged, fault::kSensorRange,
                                fault::kBadThreshold,   fault::kEstimateRejected, fault::kBadIndex,
                                fault::kResultOverflow};
  std::uint32_t all = 0u;
  for (std::uint32_t b : bits) {
    CHECK((b & (b - 1u)) == 0u);
    CHECK(b < (1u << 16));
    CHECK((all & b) == 0u);
    all |= b;
  }
}
