// Pipeline rows of momenta-core-bench: ns per CollisionPipeline::step() on the default 7R
// (panda) with default_params at 1 kHz, and the momentum residual with its coefficients
// precomputed for the fixed period (compare with residual/momentum/panda/*, which computes
// exp(-K_I T) every update).
// Inputs: a smooth periodic motion of 1024 samples (q_j = c_j + A_j sin(2 pi k / 1024),
// so the cycle wraps without a jump and every sample is accepted), torque = inverse
// dynamics of that motion (r stays near 0: the no-contact path, the common one), and 60 N
// of contact torque on body 3 over the second half (detector and isolator see levels
// change). A row whose steps are not all kOk is reported as an error, not timed silently.
#include <momenta/pipeline/collision_pipeline.h>
#include <momenta/robots/panda.h>

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstddef>
#include <vector>

namespace {

using Robot = momenta::robots::panda;
constexpr std::size_t kSamples = 1024;  // power of two: the index wraps with a mask
constexpr double kT = 1e-3;

template <class S>
struct Sample {
  Robot::Vector<S> q, qd, tau;
};

template <class S>
const std::vector<Sample<S>>& samples() {
  static const std::vector<Sample<S>> all = [] {
    using V = Robot::Vector<double>;
    V c, a;
    c << 0.0, -0.6, 0.0, -2.0, 0.0, 1.6, 0.8;
    a << 0.3, 0.2, -0.25, 0.3, 0.4, -0.3, 0.5;
    const double w = 2.0 * M_PI / (static_cast<double>(kSamples) * kT);
    std::vector<Sample<S>> v;
    for (std::size_t k = 0; k < kSamples; ++k) {
      const double t = static_cast<double>(k) * kT;
      V q, qd, qdd, tau;
      for (int j = 0; j < 7; ++j) {
        q(j) = c(j) + a(j) * std::sin(w * t);
        qd(j) = a(j) * w * std::cos(w * t);
        qdd(j) = -a(j) * w * w * std::sin(w * t);
      }
      Robot::inverse_dynamics(q, qd, qdd, tau);
      if (k >= kSamples / 2) {
        Robot::Jacobian<double> J;
        Robot::point_jacobian(3, Eigen::Vector3d(-0.04, 0.2, 0.0), q, J);
        tau -= J.template topRows<3>().transpose() * Eigen::Vector3d(0.0, 0.0, -60.0);
      }
      v.push_back({q.cast<S>(), qd.cast<S>(), tau.cast<S>()});
    }
    return v;
  }();
  return all;
}

template <class S, bool kGivenVelocity>
void BM_Pipeline(benchmark::State& bench) {
  using P = momenta::CollisionPipeline<Robot, S>;
  P pipeline;
  momenta::FaultWord faults;
  if (pipeline.set_params(momenta::default_params<Robot, S>(static_cast<S>(kT)), &faults) != momenta::Status::kOk) {
    bench.SkipWithError("default_params refused");
    return;
  }
  const auto& all = samples<S>();
  typename P::Output out;
  std::size_t k = 0, failures = 0;
  for (auto _ : bench) {
    const Sample<S>& s = all[k++ & (kSamples - 1)];
    const momenta::Status st = kGivenVelocity ? pipeline.step_with_velocity(s.q, s.qd, s.tau, out, faults)
                                              : pipeline.step(s.q, s.tau, out, faults);
    failures += st != momenta::Status::kOk;
    benchmark::DoNotOptimize(out);
  }
  if (failures > 0) bench.SkipWithError("steps rejected: the row would not time the full work");
}

template <class S>
void BM_MomentumResidualFixedPeriod(benchmark::State& bench) {
  using R = momenta::MomentumResidual<Robot, S>;
  typename R::Params p = R::Params::uniform(static_cast<S>(25));
  p.period_s = static_cast<S>(kT);
  R residual(p);
  const auto& all = samples<S>();
  momenta::FaultWord faults;
  std::size_t k = 0, failures = 0;
  for (auto _ : bench) {
    const Sample<S>& s = all[k++ & (kSamples - 1)];
    failures += residual.update(s.q, s.qd, s.tau, static_cast<S>(kT), faults) != momenta::Status::kOk;
    benchmark::DoNotOptimize(residual);
  }
  if (failures > 0) bench.SkipWithError("updates rejected: the row would not time the full work");
}

}  // namespace

BENCHMARK(BM_Pipeline<double, false>)->Name("pipeline/observer_residual_decision/panda/double");
BENCHMARK(BM_Pipeline<float, false>)->Name("pipeline/observer_residual_decision/panda/float");
BENCHMARK(BM_Pipeline<double, true>)->Name("pipeline/residual_decision_velocity_given/panda/double");
BENCHMARK(BM_Pipeline<float, true>)->Name("pipeline/residual_decision_velocity_given/panda/float");
BENCHMARK(BM_MomentumResidualFixedPeriod<double>)->Name("residual/momentum_fixed_period/panda/double");
BENCHMARK(BM_MomentumResidualFixedPeriod<float>)->Name("residual/momentum_fixed_period/panda/float");
