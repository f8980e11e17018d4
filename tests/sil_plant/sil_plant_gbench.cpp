// momenta-sil-bench (`./momenta bench`): Google Benchmark rows of the SIL truth plant on the
// Panda (sim/plant plant.h + rigid_body_model.h).
//   TruthPlant/...  one Plant::advance(1 ms) per iteration, the controller's cycle, with the
//                   default truth of the scenarios (tests/sil/SCENARIO_FORMAT.md "plant.truth":
//                   seeded 3 % mass / 3 mm CoM / 10 % inertia errors, 2 % torque constant, 0.5 %
//                   ripple, the robot's friction) at RK4 substeps of 1 ms (scenario 10) and
//                   0.25 ms (the default integration_dt_s of most scenarios' 1 kHz cycles
//                   with 4 substeps); counter sim_s_per_s = simulated seconds per second
//                   (the iterations' 1 ms each over the row's CPU time, or wall time in the
//                   /real_time rows).
//   ForwardDynamics/{truth,generated}: one qdd = FD(q, qd, tau) — the truth evaluator
//                   (RigidBodyDynamics: RNEA + CRBA + Cholesky on run-time parameters) next to
//                   the generated model (what the controller uses).
// MOMENTA_SIL_BENCH_PER_CALL_MODEL: time RigidBodyModel::forward_dynamics instead of the
// evaluator (for a before/after against a plant header without RigidBodyDynamics).
// The command is the gravity torque of the start pose plus a slow sinusoid, so the arm moves
// (friction and ripple see a velocity) without leaving its workspace over a benchmark run.
#include <benchmark/benchmark.h>

#include <cmath>
#include <string>

#include <momenta/robots/panda.h>
#include <momenta/sim/plant/plant.h>
#include <momenta/sim/plant/rigid_body_model.h>

namespace {

using Robot = momenta::robots::panda;
using Plant = momenta::sil::Plant<Robot>;
using V = Plant::Vec;

Plant::Options default_truth(double substep_s) {
  Plant::Options o;
  o.integration_dt_s = substep_s;
  o.friction = true;
  o.inertial_errors.sigma_mass_rel = 0.03;
  o.inertial_errors.sigma_com_m = 0.003;
  o.inertial_errors.sigma_inertia_rel = 0.10;
  o.inertial_errors.seed = 1;
  for (int i = 0; i < Robot::kDof; ++i) {
    const auto k = static_cast<std::size_t>(i);
    o.motor_errors.torque_constant_scale[k] = 1.0 + 0.02 * ((i % 3) - 1);
    o.motor_errors.ripple_amplitude[k] = 0.005;
    o.motor_errors.ripple_phase_rad[k] = 0.7 * i;
  }
  return o;
}

V start_pose() {
  V q;
  q << 0.0, -0.4, 0.0, -2.0, 0.0, 1.6, 0.8;
  return q;
}

void BM_TruthPlant(benchmark::State& state, double substep_s) {
  Plant plant;
  std::string error;
  if (!plant.init(default_truth(substep_s), &error)) {
    state.SkipWithError(error.c_str());
    return;
  }
  const V q0 = start_pose();
  plant.reset(q0, V::Zero());
  V g;
  Robot::gravity_torque(q0, g);
  long long k = 0;
  for (auto _ : state) {
    const double t = 1e-3 * static_cast<double>(k++ % 20000);
    plant.set_command(V(g + V::Constant(2.0 * std::sin(2.0 * M_PI * 0.5 * t))));
    plant.advance(1e-3);
    benchmark::DoNotOptimize(plant.q().data());
  }
  if (plant.diverged()) state.SkipWithError("the plant diverged: the row would not time the normal path");
  state.counters["sim_s_per_s"] =
      benchmark::Counter(1e-3 * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
// sim_s_per_s: per second of the row's time, CPU time of the thread (what one idle core
// gives) and, in the /real_time rows, wall time (what a loaded machine gives).
BENCHMARK_CAPTURE(BM_TruthPlant, substep_1ms, 1e-3);
BENCHMARK_CAPTURE(BM_TruthPlant, substep_1ms, 1e-3)->UseRealTime();
BENCHMARK_CAPTURE(BM_TruthPlant, substep_0_25ms, 0.25e-3);
BENCHMARK_CAPTURE(BM_TruthPlant, substep_0_25ms, 0.25e-3)->UseRealTime();

// Inputs cycle through 64 states so that no call sees the previous call's q.
struct States {
  V q[64], qd[64], tau[64];
  States() {
    for (int s = 0; s < 64; ++s) {
      for (int j = 0; j < Robot::kDof; ++j) {
        q[s](j) = start_pose()(j) + 0.4 * std::sin(0.37 * s + j);
        qd[s](j) = 0.8 * std::cos(0.23 * s + 2 * j);
        tau[s](j) = 3.0 * std::sin(0.11 * s - j);
      }
    }
  }
};

void BM_ForwardDynamicsTruth(benchmark::State& state) {
  static const States in;
#ifdef MOMENTA_SIL_BENCH_PER_CALL_MODEL
  const auto truth = momenta::sil::RigidBodyModel<7>::from_robot<Robot>();
#else
  const momenta::sil::RigidBodyDynamics<7> truth(momenta::sil::RigidBodyModel<7>::from_robot<Robot>());
#endif
  V qdd;
  int s = 0;
  bool ok = true;
  for (auto _ : state) {
    ok = truth.forward_dynamics(in.q[s], in.qd[s], in.tau[s], qdd) && ok;
    benchmark::DoNotOptimize(qdd.data());
    s = (s + 1) & 63;
  }
  if (!ok) state.SkipWithError("forward dynamics refused a state");
}
BENCHMARK(BM_ForwardDynamicsTruth);

void BM_ForwardDynamicsGenerated(benchmark::State& state) {
  static const States in;
  V qdd;
  int s = 0;
  for (auto _ : state) {
    Robot::forward_dynamics(in.q[s], in.qd[s], in.tau[s], qdd);
    benchmark::DoNotOptimize(qdd.data());
    s = (s + 1) & 63;
  }
}
BENCHMARK(BM_ForwardDynamicsGenerated);

}  // namespace

BENCHMARK_MAIN();
