// The discretisation every residual shares (residual_common.h), checked where it can be
// isolated from plant effects:
//  - the stated error order: on a ramp of τ_K the discrete residual lags the continuous
//    filter by exactly τ̇_K (aT/(1 − a) + T/2 − 1/K) ≈ τ̇_K K T²/12 — second order in T;
//  - float: the same residual in single precision against double on a moving 7R trace.
#include <Eigen/Dense>

#include <momenta/residuals/momentum_residual.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "residual_runs.h"
#include "residual_scenarios.h"

#include <CppUTest/TestHarness.h>

using namespace residual_test;
using momenta::robots::panda;
using momenta::robots::planar2r;

namespace {

// The arm is held at rest by something outside the model (brakes, a clamp) while the motor
// torque, sampled (kSampledAtInstant), ramps above gravity: τ_K = −(τ − g) = −c t. Returns
// the residual's deviation from the continuous response −c (t − (1 − e^{−Kt})/K) at 0.5 s.
double ramp_lag_error(double T, double K, double c) {
  using V = planar2r::Vector<double>;
  momenta::MomentumResidual<planar2r>::Params p = momenta::MomentumResidual<planar2r>::Params::uniform(K);
  p.torque_sampling = momenta::TorqueSampling::kSampledAtInstant;
  momenta::MomentumResidual<planar2r> residual(p);
  const V q = Setup<planar2r>::q0();
  V g;
  planar2r::gravity_torque(q, g);
  momenta::FaultWord faults;
  const int n = static_cast<int>(std::lround(0.5 / T));
  {
    momenta_test::NoHeapScope no_heap;
    for (int k = 0; k <= n; ++k) {
      const V tau = g + V::Constant(c * k * T);
      CHECK(residual.update(q, V::Zero(), tau, T, faults) == momenta::Status::kOk);
    }
  }
  const double t = n * T;
  const double continuous = -c * (t - (1.0 - std::exp(-K * t)) / K);
  return residual.residual()(0) - continuous;
}

}  // namespace

TEST_GROUP(ResidualDiscretisation){};

TEST(ResidualDiscretisation, RampLagIsSecondOrderInSampleTime) {
  const double K = 50.0, c = 20.0;  // 20 Nm/s
  const double e1 = ramp_lag_error(1e-3, K, c), e2 = ramp_lag_error(2e-3, K, c);
  for (double T : {1e-3, 2e-3}) {
    const double a = std::exp(-K * T);
    const double exact = c * (a * T / (1.0 - a) + T / 2.0 - 1.0 / K);
    const double e = T == 1e-3 ? e1 : e2;
    std::printf("\n  T = %.0e s: lag error %.4e Nm, predicted %.4e, leading term c K T^2/12 = %.4e", T, e, exact,
                c * K * T * T / 12.0);
    DOUBLES_EQUAL(exact, e, 1e-9);
    DOUBLES_EQUAL(c * K * T * T / 12.0, e, 0.01 * c * K * T * T / 12.0);
  }
  std::printf("\n  ratio e(2T)/e(T) = %.4f (second order: 4)", e2 / e1);
  DOUBLES_EQUAL(4.0, e2 / e1, 0.02);
}

// Float on the 7R: every update in single precision from the same samples. The error is
// rounding of p and β: ε_f|p|/T ≈ 6e-8 · 3 Nms / 1 ms ≈ 2e-4 Nm per sample, which the filter
// averages over ~1/(K T) = 25 samples (measured 3e-5 Nm, printed); bound 5e-4 Nm, against
// a contact torque of 1.6 Nm here.
#ifndef MOMENTA_SANITIZER_SUBSET  // 6/7-DoF cases: not in the sanitizer build (tests/sanitize/README.md)
TEST(ResidualDiscretisation, FloatMomentumResidualTracksDouble_panda) {
  using V = panda::Vector<double>;
  const PointContact<panda> contact = setup_contact<panda>(15.0);
  RunConfig cfg;
  cfg.samples = 1200;
  cfg.contact_on = 300;
  cfg.contact_off = 700;
  TrackingController<panda> track;
  track.ct.ref.q0 = Setup<panda>::q0();
  track.ct.ref.amplitude = Setup<panda>::amplitude();
  const auto trace = simulate_rigid<panda>(Setup<panda>::q0(), test_gains<panda>(), cfg, track, contact);
  const auto d = run_momentum<panda, double>(trace, momentum_params<panda>());
  momenta::MomentumResidual<panda, float>::Params pf;
  pf.gain_per_s = test_gains<panda>().cast<float>();
  pf.max_position_step = panda::Vector<float>::Constant(0.05f);
  pf.max_velocity = panda::Vector<float>::Constant(20.0f);
  const auto f = run_momentum<panda, float>(trace, pf);
  LONGS_EQUAL(0, f.failures());
  const double diff = max_abs_diff(f.out, &d.out, 0, cfg.samples, 0, panda::kDof);
  const double first = max_abs_diff(f.out, static_cast<const std::vector<V>*>(nullptr), 0, 1, 0, panda::kDof);
  std::printf("\n  [panda] float vs double momentum residual: max |r_f - r_d| = %.2e Nm", diff);
  CHECK(first == 0.0);  // anchored without a kick in float too
  CHECK(diff <= 5e-4);
}
#endif
