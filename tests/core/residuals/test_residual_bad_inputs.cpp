// Bad inputs for every residual class (residual_common.h "Input gate"), on planar2r and
// panda, in the middle of a contact so that the held output is not trivially zero:
//   NaN/±Inf in any input           -> kInvalidInput,     fault::kNonFiniteInput
//   a position glitch / real offset -> kInvalidInput,     fault::kPositionJump (offset: until reset())
//   dt_s <= 0, NaN, Inf             -> kInvalidInput,     fault::kBadSampleTime (a bad sample, faults.h)
//   gain (or B) <= 0, NaN, Inf      -> kInvalidParameter, fault::kBadGain (validate() and update())
//   jump limit <= 0, NaN            -> kInvalidParameter, fault::kBadThreshold
//   |velocity| beyond max_velocity  -> kInvalidInput,     fault::kSensorRange
//   finite inputs that overflow     -> kInvalidInput,     fault::kResultOverflow
// Every time: the output is held bit for bit, and after the fault the residual re-anchors
// without a kick (its deviation from an undisturbed run never grows beyond the deviation
// the hold itself caused, and dies out).
#include <Eigen/Dense>

#include <momenta/residuals/residuals.h>

#include <cfenv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "elastic_runs.h"
#include "residual_runs.h"
#include "residual_scenarios.h"

#include <CppUTest/TestHarness.h>

using namespace residual_test;
using momenta::FaultWord;
using momenta::Status;
using momenta::robots::panda;
using momenta::robots::planar2r;

namespace {

constexpr double kT = 1e-3;
constexpr int kSamples = 600;
constexpr int kFaultAt = 400;  // inside the contact [300, 700)

template <class Robot>
using V = typename Robot::template Vector<double>;

template <class Robot>
struct In {
  V<Robot> q, qd, tau, aux;
};

// A moving arm with a force against the motion: every rigid residual is busy at kFaultAt.
// (Made afresh per test: a cached static would show up in CppUTest's leak check.)
template <class Robot>
std::vector<Sample<Robot>> rigid_trace() {
  return [] {
    PointContact<Robot> contact = setup_contact<Robot>(15.0);
    contact.mode = PointContact<Robot>::Mode::kAgainstVelocity;
    RunConfig cfg;
    cfg.samples = kSamples;
    cfg.contact_on = 300;
    cfg.contact_off = 700;
    TrackingController<Robot> track;
    track.ct.ref.q0 = Setup<Robot>::q0();
    track.ct.ref.amplitude = Setup<Robot>::amplitude();
    return simulate_rigid<Robot>(Setup<Robot>::q0(), test_gains<Robot>(), cfg, track, contact);
  }();
}
template <class Robot>
std::vector<ElasticSample<Robot>> elastic_trace() {
  return [] {
    const auto plant = elastic_params<Robot>(Setup<Robot>::q0());
    RunConfig cfg;
    cfg.samples = kSamples;
    cfg.contact_on = 300;
    cfg.contact_off = 700;
    return simulate_elastic<Robot>(plant, Setup<Robot>::q0(), test_gains<Robot>(), V<Robot>::Constant(300.0), cfg,
                                   elastic_controller<Robot>(plant, true), setup_contact<Robot>(15.0), true,
                                   NoHook<Robot>{});
  }();
}

template <class P>
P with_velocity_limit(P p) {
  p.max_velocity.setConstant(20.0);  // rad/s: the test motions stay below 3
  return p;
}

// One adapter per residual class: its parameters, its inputs from a trace sample, its
// update() and its output as a vector.
template <class Robot>
struct MomentumCase {
  using R = momenta::MomentumResidual<Robot>;
  using P = typename R::Params;
  static P params() { return momentum_params<Robot>(); }
  static std::vector<In<Robot>> inputs() {
    std::vector<In<Robot>> in;
    for (const auto& s : rigid_trace<Robot>()) in.push_back({s.q, s.qd, s.tau_held, V<Robot>::Zero()});
    return in;
  }
  static Status update(R& r, const In<Robot>& in, double dt, FaultWord& f) {
    return r.update(in.q, in.qd, in.tau, in.aux, dt, f);
  }
  static V<Robot> output(const R& r) { return r.residual(); }
  static void set_gain(P& p, double k) { p.gain_per_s(0) = k; }
  static void set_step(P& p, double s) { p.max_position_step(Robot::kDof - 1) = s; }
};
template <class Robot>
struct EnergyCase {
  using R = momenta::EnergyResidual<Robot>;
  using P = typename R::Params;
  static P params() { return with_velocity_limit(energy_params<Robot>(momenta::EnergyForm::kKineticEnergy)); }
  static std::vector<In<Robot>> inputs() { return MomentumCase<Robot>::inputs(); }
  static Status update(R& r, const In<Robot>& in, double dt, FaultWord& f) {
    return r.update(in.q, in.qd, in.tau, in.aux, dt, f);
  }
  static V<Robot> output(const R& r) { return V<Robot>::Constant(r.residual()); }
  static void set_gain(P& p, double k) { p.gain_per_s = k; }
  static void set_step(P& p, double s) { p.max_position_step(0) = s; }
};
template <class Robot>
struct ElasticCase {
  using R = momenta::ElasticJointResidual<Robot>;
  using P = typename R::Params;
  static P params() { return with_velocity_limit(P::uniform(50.0, 0.05)); }
  static std::vector<In<Robot>> inputs() {
    std::vector<In<Robot>> in;
    for (const auto& s : elastic_trace<Robot>()) in.push_back({s.q, s.qd, s.tau_J, V<Robot>::Zero()});
    return in;
  }
  static Status update(R& r, const In<Robot>& in, double dt, FaultWord& f) {
    return r.update(in.q, in.qd, in.tau, in.aux, dt, f);
  }
  static V<Robot> output(const R& r) { return r.residual(); }
  static void set_gain(P& p, double k) { p.gain_per_s(Robot::kDof - 1) = k; }
  static void set_step(P& p, double s) { p.max_position_step(0) = s; }
};
template <class Robot>
struct FrictionCase {
  using R = momenta::FrictionResidual<Robot>;
  using P = typename R::Params;
  static P params() {
    return with_velocity_limit(P::uniform(300.0, elastic_params<Robot>(Setup<Robot>::q0()).B, 0.05));
  }
  static std::vector<In<Robot>> inputs() {
    std::vector<In<Robot>> in;
    for (const auto& s : elastic_trace<Robot>()) in.push_back({s.theta, s.theta_dot, s.tau_m_held, s.tau_J});
    return in;
  }
  static Status update(R& r, const In<Robot>& in, double dt, FaultWord& f) {
    return r.update(in.q, in.qd, in.tau, in.aux, dt, f);
  }
  static V<Robot> output(const R& r) { return r.residual(); }
  static void set_gain(P& p, double k) { p.gain_per_s(0) = k; }
  static void set_step(P& p, double s) { p.max_position_step(0) = s; }
};

// Runs the inputs with `corrupt` applied at sample k (returns the dt to use), records
// outputs and statuses; update() under NoHeapScope.
template <class Case, class Robot, class Corrupt>
Run<V<Robot>> drive(const std::vector<In<Robot>>& inputs, Corrupt&& corrupt) {
  typename Case::R residual(Case::params());
  Run<V<Robot>> run;
  for (size_t k = 0; k < inputs.size(); ++k) {
    In<Robot> in = inputs[k];
    const double dt = corrupt(static_cast<int>(k), in, residual);
    Status s;
    {
      momenta_test::NoHeapScope no_heap;
      s = Case::update(residual, in, dt, run.faults);
    }
    run.status.push_back(s);
    run.out.push_back(Case::output(residual));
  }
  return run;
}

// The checks every fault shares: bad samples [k0, k1) give `status` and `bit`, the output is
// held bit for bit, the sample after them is kOk with the output still held (re-anchor),
// and from then on the deviation from the clean run never exceeds the one at the hold and
// has died out by the end.
template <class Robot>
void check_fault_and_recovery(const Run<V<Robot>>& clean, const Run<V<Robot>>& run, int k0, int k1, Status status,
                              std::uint32_t bit) {
  CHECK(run.faults.has(bit));
  for (int k = 0; k < static_cast<int>(run.out.size()); ++k) {
    const auto ku = static_cast<size_t>(k);
    if (k >= k0 && k < k1) {
      CHECK(run.status[ku] == status);
      CHECK(run.out[ku] == run.out[static_cast<size_t>(k0 - 1)]);
    } else {
      CHECK(run.status[ku] == Status::kOk);
    }
  }
  CHECK(run.out[static_cast<size_t>(k1)] == run.out[static_cast<size_t>(k0 - 1)]);
  const double at_hold = (run.out[static_cast<size_t>(k1)] - clean.out[static_cast<size_t>(k1)]).cwiseAbs().maxCoeff();
  for (size_t k = static_cast<size_t>(k1); k < run.out.size(); ++k)
    CHECK((run.out[k] - clean.out[k]).cwiseAbs().maxCoeff() <= at_hold + 1e-12);
  const double at_end = (run.out.back() - clean.out.back()).cwiseAbs().maxCoeff();
  CHECK(at_end <= 0.02 * at_hold + 1e-9);
  CHECK(clean.out[static_cast<size_t>(k0 - 1)].cwiseAbs().maxCoeff() > 1e-2);  // the hold is not trivially 0
}

template <class Case, class Robot>
Run<V<Robot>> clean_run(const std::vector<In<Robot>>& inputs) {
  const auto clean = drive<Case, Robot>(inputs, [](int, In<Robot>&, typename Case::R&) { return kT; });
  LONGS_EQUAL(0, clean.failures());
  CHECK_FALSE(clean.faults.any());
  return clean;
}

template <class Case, class Robot>
void non_finite_inputs_are_rejected_and_output_held() {
  const auto inputs = Case::inputs();
  const auto clean = clean_run<Case, Robot>(inputs);
  const double bad_values[] = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                               -std::numeric_limits<double>::infinity()};
  for (int field = 0; field < 4; ++field) {
    for (double bad : bad_values) {
      const auto run = drive<Case, Robot>(inputs, [&](int k, In<Robot>& in, typename Case::R&) {
        if (k == kFaultAt || k == kFaultAt + 1) {
          V<Robot>* fields[] = {&in.q, &in.qd, &in.tau, &in.aux};
          (*fields[field])(k % Robot::kDof) = bad;
        }
        return kT;
      });
      check_fault_and_recovery<Robot>(clean, run, kFaultAt, kFaultAt + 2, Status::kInvalidInput,
                                      momenta::fault::kNonFiniteInput);
    }
  }
}

template <class Case, class Robot>
void position_jumps_are_rejected() {
  const auto inputs = Case::inputs();
  const auto clean = clean_run<Case, Robot>(inputs);
  // A one-sample glitch of 0.2 rad (limit 0.05 per sample).
  const auto glitch = drive<Case, Robot>(inputs, [](int k, In<Robot>& in, typename Case::R&) {
    if (k == kFaultAt) in.q(Robot::kDof - 1) += 0.2;
    return kT;
  });
  check_fault_and_recovery<Robot>(clean, glitch, kFaultAt, kFaultAt + 1, Status::kInvalidInput,
                                  momenta::fault::kPositionJump);
  // A real offset (re-homed encoder): rejected on every sample until reset(), then kOk and
  // the output restarts at 0 without a kick.
  const int reset_at = kFaultAt + 50;
  const auto offset = drive<Case, Robot>(inputs, [&](int k, In<Robot>& in, typename Case::R& r) {
    if (k >= kFaultAt) in.q(0) += 0.2;
    if (k == reset_at) r.reset();
    return kT;
  });
  CHECK(offset.faults.has(momenta::fault::kPositionJump));
  for (int k = kFaultAt; k < reset_at; ++k) {
    CHECK(offset.status[static_cast<size_t>(k)] == Status::kInvalidInput);
    CHECK(offset.out[static_cast<size_t>(k)] == offset.out[static_cast<size_t>(kFaultAt - 1)]);
  }
  for (size_t k = static_cast<size_t>(reset_at); k < inputs.size(); ++k) CHECK(offset.status[k] == Status::kOk);
  CHECK(offset.out[static_cast<size_t>(reset_at)].cwiseAbs().maxCoeff() == 0.0);
}

template <class Case, class Robot>
void bad_sample_times_are_rejected() {
  const auto inputs = Case::inputs();
  const auto clean = clean_run<Case, Robot>(inputs);
  for (double bad_dt : {0.0, -1e-3, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    const auto run = drive<Case, Robot>(inputs, [&](int k, In<Robot>&, typename Case::R&) {
      return k == kFaultAt ? bad_dt : kT;
    });
    check_fault_and_recovery<Robot>(clean, run, kFaultAt, kFaultAt + 1, Status::kInvalidInput,
                                    momenta::fault::kBadSampleTime);
  }
}

template <class Case, class Robot>
void bad_parameters_are_rejected() {
  const auto inputs = Case::inputs();
  using P = typename Case::P;
  auto expect_rejected = [&](const P& p, std::uint32_t bit) {
    FaultWord vf;
    CHECK(p.validate(&vf) == Status::kInvalidParameter);
    CHECK(vf.has(bit));
    typename Case::R residual(p);
    FaultWord f;
    for (int k = 0; k < 5; ++k) {
      momenta_test::NoHeapScope no_heap;
      CHECK(Case::update(residual, inputs[static_cast<size_t>(k)], kT, f) == Status::kInvalidParameter);
    }
    CHECK(f.has(bit));
    CHECK(Case::output(residual).cwiseAbs().maxCoeff() == 0.0);
    // Valid parameters make it work again.
    CHECK(residual.set_params(Case::params()) == Status::kOk);
    CHECK(Case::update(residual, inputs[5], kT, f) == Status::kOk);
  };
  for (double bad : {0.0, -10.0, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    P p = Case::params();
    Case::set_gain(p, bad);
    expect_rejected(p, momenta::fault::kBadGain);
  }
  for (double bad : {0.0, -0.1, std::numeric_limits<double>::quiet_NaN()}) {
    P p = Case::params();
    Case::set_step(p, bad);
    expect_rejected(p, momenta::fault::kBadThreshold);
    P pv = Case::params();
    pv.max_velocity(0) = bad;
    expect_rejected(pv, momenta::fault::kBadThreshold);
  }
  expect_rejected(P{}, momenta::fault::kBadGain);  // default-constructed: no gains yet
  CHECK(Case::params().validate() == Status::kOk);
}

template <class Case, class Robot>
void implausible_velocities_are_rejected() {
  const auto inputs = Case::inputs();
  const auto clean = clean_run<Case, Robot>(inputs);
  // 1e300 rad/s is finite: without the plausibility limit (20 rad/s here) it would give a
  // finite, absurd residual.
  const auto run = drive<Case, Robot>(inputs, [](int k, In<Robot>& in, typename Case::R&) {
    if (k == kFaultAt) in.qd(0) = 1e300;
    if (k == kFaultAt + 1) in.qd(Robot::kDof - 1) = -25.0;
    return kT;
  });
  check_fault_and_recovery<Robot>(clean, run, kFaultAt, kFaultAt + 2, Status::kInvalidInput,
                                  momenta::fault::kSensorRange);
}

// Last line of defence: with the velocity limit set to the largest double, a velocity of
// 1.7e308 overflows (p, T or B θ̇ times (1 − a)/T) and the non-finite result is rejected.
template <class Case, class Robot>
void overflowing_results_are_rejected() {
  const auto inputs = Case::inputs();
  const auto clean = clean_run<Case, Robot>(inputs);
  typename Case::P p = Case::params();
  p.max_velocity = V<Robot>::Constant(std::numeric_limits<double>::max());
  typename Case::R residual(p);
  Run<V<Robot>> run;
  for (size_t k = 0; k < inputs.size(); ++k) {
    In<Robot> in = inputs[k];
    if (static_cast<int>(k) == kFaultAt) in.qd = V<Robot>::Constant(1.7e308);
    {
      momenta_test::NoHeapScope no_heap;
      run.status.push_back(Case::update(residual, in, kT, run.faults));
    }
    run.out.push_back(Case::output(residual));
  }
  // The overflow was provoked on purpose: clear the FP flags so the IEEE754 plugin does not
  // report it.
  std::feclearexcept(FE_ALL_EXCEPT);
  check_fault_and_recovery<Robot>(clean, run, kFaultAt, kFaultAt + 1, Status::kInvalidInput,
                                  momenta::fault::kResultOverflow);
}

}  // namespace

TEST_GROUP(ResidualBadInputs){};

#define MOMENTA_BAD_INPUT_TESTS(CASE, ROBOT)                                                                  \
  TEST(ResidualBadInputs, CASE##_NonFiniteInputsRejectedOutputHeld_##ROBOT) {                                 \
    non_finite_inputs_are_rejected_and_output_held<CASE<ROBOT>, ROBOT>();                                     \
  }                                                                                                           \
  TEST(ResidualBadInputs, CASE##_PositionJumpsRejected_##ROBOT) { position_jumps_are_rejected<CASE<ROBOT>, ROBOT>(); } \
  TEST(ResidualBadInputs, CASE##_BadSampleTimesRejected_##ROBOT) {                                            \
    bad_sample_times_are_rejected<CASE<ROBOT>, ROBOT>();                                                      \
  }                                                                                                           \
  TEST(ResidualBadInputs, CASE##_BadParametersRejected_##ROBOT) { bad_parameters_are_rejected<CASE<ROBOT>, ROBOT>(); } \
  TEST(ResidualBadInputs, CASE##_ImplausibleVelocitiesRejected_##ROBOT) {                                     \
    implausible_velocities_are_rejected<CASE<ROBOT>, ROBOT>();                                                \
  }                                                                                                           \
  TEST(ResidualBadInputs, CASE##_OverflowRejected_##ROBOT) { overflowing_results_are_rejected<CASE<ROBOT>, ROBOT>(); }

MOMENTA_BAD_INPUT_TESTS(MomentumCase, planar2r)
#ifndef MOMENTA_SANITIZER_SUBSET  // 6/7-DoF cases: not in the sanitizer build (tests/sanitize/README.md)
MOMENTA_BAD_INPUT_TESTS(MomentumCase, panda)
#endif
MOMENTA_BAD_INPUT_TESTS(EnergyCase, planar2r)
#ifndef MOMENTA_SANITIZER_SUBSET  // 6/7-DoF cases: not in the sanitizer build (tests/sanitize/README.md)
MOMENTA_BAD_INPUT_TESTS(EnergyCase, panda)
#endif
MOMENTA_BAD_INPUT_TESTS(ElasticCase, planar2r)
#ifndef MOMENTA_SANITIZER_SUBSET  // 6/7-DoF cases: not in the sanitizer build (tests/sanitize/README.md)
MOMENTA_BAD_INPUT_TESTS(ElasticCase, panda)
#endif
MOMENTA_BAD_INPUT_TESTS(FrictionCase, planar2r)
#ifndef MOMENTA_SANITIZER_SUBSET  // 6/7-DoF cases: not in the sanitizer build (tests/sanitize/README.md)
MOMENTA_BAD_INPUT_TESTS(FrictionCase, panda)
#endif
