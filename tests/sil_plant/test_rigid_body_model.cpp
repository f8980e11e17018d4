// The truth plant's run-time RigidBodyModel (sim/plant/include/momenta/sim/plant/rigid_body_model.h)
//   - equal parameters: M, g, c, inverse and forward dynamics, T, U against the generated
//     model (an independent implementation: codegen's symbolic graph vs the run-time
//     recursions) on panda, ur5, planar2r and random URDFs with prismatic joints and
//     awkward frames (tests/dynamics/random_urdf), at many random states;
//   - perturbed parameters (where no generated reference exists): physics identities
//     M = M^T > 0, FD(ID(qdd)) = qdd, T = 1/2 qd^T M qd (per-body sum vs CRBA), the power
//     identity d(T + U)/dt = qd . ID(q, qd, qdd) along a trajectory, g = dU/dq;
//   - the error model: deterministic draws, stated sigma, invalid bodies rejected with a
//     reason, the triangle inequality kept.
#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include <momenta/robots/panda.h>
#include <momenta/robots/planar2r.h>
#include <momenta/robots/ur5.h>
#include <momenta/sim/plant/rigid_body_model.h>

#if MOMENTA_SIL_RANDOM_ROBOTS
#include <momenta/robots/rand_03.h>
#include <momenta/robots/rand_07.h>
#include <momenta/robots/rand_08.h>
#include <momenta/robots/rand_16.h>
#endif

#include "sil_test_support.h"

#include <CppUTest/TestHarness.h>

namespace {

using momenta::sil::BodyError;
using momenta::sil::InertialErrors;
using momenta::sil::RigidBodyModel;

// Worst deviation of a against b, relative to max(1, |b|_inf): the generated model's
// figures are O(1..100) in SI units, so a floor of 1 makes tiny entries absolute.
template <class A, class B>
double rel_dev(const A& a, const B& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
}
double rel_dev(double a, double b) { return std::abs(a - b) / std::max(1.0, std::abs(b)); }

struct Worst {
  double M = 0, g = 0, c = 0, id = 0, fd = 0, T = 0, U = 0;
  double max() const { return std::max({M, g, c, id, fd, T, U}); }
};

// Bound 1e-9 (the acceptance figure); both sides are double-precision evaluations of
// the same physics, so the honest expectation is ~1e-14 and 1e-9 leaves the margin for
// ill-conditioned M in FD (cond(M) ~ 1e4 on the wrists).
constexpr double kEqualBound = 1e-9;

template <class Robot>
Worst compare_with_generated(int states, std::uint64_t seed) {
  constexpr int N = Robot::kDof;
  using V = Eigen::Matrix<double, N, 1>;
  using M = Eigen::Matrix<double, N, N>;
  const auto model = RigidBodyModel<N>::template from_robot<Robot>();
  std::string why;
  CHECK_TRUE_TEXT(model.validate(&why), why.c_str());
  std::mt19937_64 rng(seed);
  Worst w;
  for (int n = 0; n < states; ++n) {
    const V q = sil_test::random_q<Robot>(rng);
    const V qd = sil_test::random_vec<Robot>(rng, 2.0);
    const V qdd = sil_test::random_vec<Robot>(rng, 5.0);
    const V tau = sil_test::random_vec<Robot>(rng, 20.0);
    M Mg, Mm;
    Robot::mass_matrix(q, Mg);
    model.mass_matrix(q, Mm);
    w.M = std::max(w.M, rel_dev(Mm, Mg));
    V a, b;
    Robot::gravity_torque(q, a);
    model.gravity_torque(q, b);
    w.g = std::max(w.g, rel_dev(b, a));
    Robot::coriolis_torque(q, qd, a);
    model.coriolis_torque(q, qd, b);
    w.c = std::max(w.c, rel_dev(b, a));
    Robot::inverse_dynamics(q, qd, qdd, a);
    model.inverse_dynamics(q, qd, qdd, b);
    w.id = std::max(w.id, rel_dev(b, a));
    Robot::forward_dynamics(q, qd, tau, a);
    CHECK_TRUE(model.forward_dynamics(q, qd, tau, b));
    w.fd = std::max(w.fd, rel_dev(b, a));
    w.T = std::max(w.T, rel_dev(model.kinetic_energy(q, qd), Robot::kinetic_energy(q, qd)));
    w.U = std::max(w.U, rel_dev(model.potential_energy(q), Robot::potential_energy(q)));
  }
  std::printf("\n  %-9s RigidBodyModel vs generated, %d states: M %.1e g %.1e c %.1e ID %.1e FD %.1e "
              "T %.1e U %.1e",
              Robot::kName, states, w.M, w.g, w.c, w.id, w.fd, w.T, w.U);
  return w;
}

template <class Robot>
void equals_generated(std::uint64_t seed) {
  const Worst w = compare_with_generated<Robot>(300, seed);
  CHECK_TRUE(w.max() <= kEqualBound);
}

// A strongly perturbed truth: sigma 20 % mass, 2 cm CoM, 20 % principal moments.
template <int N>
RigidBodyModel<N> perturbed(RigidBodyModel<N> m, std::uint64_t seed) {
  InertialErrors<N> e;
  e.sigma_mass_rel = 0.2;
  e.sigma_com_m = 0.02;
  e.sigma_inertia_rel = 0.2;
  e.seed = seed;
  std::string why;
  CHECK_TRUE_TEXT(momenta::sil::apply_inertial_errors(e, m, &why), why.c_str());
  return m;
}

template <class Robot>
void identities_with_perturbed_parameters(std::uint64_t seed) {
  constexpr int N = Robot::kDof;
  using V = Eigen::Matrix<double, N, 1>;
  using M = Eigen::Matrix<double, N, N>;
  const auto nominal = RigidBodyModel<N>::template from_robot<Robot>();
  const auto model = perturbed(nominal, seed);
  std::mt19937_64 rng(seed);
  double worst_fd = 0, worst_T = 0, worst_power = 0, worst_grad = 0, min_eig = 1e300, moved = 0;
  for (int n = 0; n < 100; ++n) {
    const V q = sil_test::random_q<Robot>(rng);
    const V qd = sil_test::random_vec<Robot>(rng, 2.0);
    const V qdd = sil_test::random_vec<Robot>(rng, 5.0);
    M Mm, Mn;
    model.mass_matrix(q, Mm);
    nominal.mass_matrix(q, Mn);
    moved = std::max(moved, rel_dev(Mm, Mn));
    CHECK_TRUE((Mm - Mm.transpose()).cwiseAbs().maxCoeff() <= 1e-12 * Mm.cwiseAbs().maxCoeff());
    const Eigen::SelfAdjointEigenSolver<M> es(Mm);
    min_eig = std::min(min_eig, es.eigenvalues()(0));
    // FD(ID(qdd)) = qdd: RNEA forward/backward vs CRBA + Cholesky
    V tau, back;
    model.inverse_dynamics(q, qd, qdd, tau);
    CHECK_TRUE(model.forward_dynamics(q, qd, tau, back));
    worst_fd = std::max(worst_fd, rel_dev(back, qdd));
    // T by per-body spatial velocities vs 1/2 qd^T M qd with M from CRBA
    worst_T = std::max(worst_T, rel_dev(model.kinetic_energy(q, qd), 0.5 * qd.dot(Mm * qd)));
    // Power: along q(t) = q + qd t + qdd t^2/2, d(T+U)/dt at t = 0 equals qd . tau(q, qd, qdd)
    // (Lagrange: the generalized forces' power). 4th-order central difference, dt = 1e-4:
    // truncation ~ dt^4 E''''' ~ 1e-14, round-off ~ 1e-16 E / dt ~ 1e-11.
    auto E = [&](double t) {
      const V qt = q + qd * t + 0.5 * qdd * t * t;
      const V qdt = qd + qdd * t;
      return model.kinetic_energy(qt, qdt) + model.potential_energy(qt);
    };
    const double dt = 1e-4;
    const double dE = (-E(2 * dt) + 8 * E(dt) - 8 * E(-dt) + E(-2 * dt)) / (12 * dt);
    const double P = qd.dot(tau);
    worst_power = std::max(worst_power, std::abs(dE - P) / std::max(1.0, tau.cwiseAbs().maxCoeff() * qd.norm()));
    // g = dU/dq by central differences (h = 1e-6: truncation ~1e-12 g''', round-off 1e-10 U/h)
    V g;
    model.gravity_torque(q, g);
    V grad;
    for (int i = 0; i < N; ++i) {
      V qp = q, qm = q;
      qp(i) += 1e-6;
      qm(i) -= 1e-6;
      grad(i) = (model.potential_energy(qp) - model.potential_energy(qm)) / 2e-6;
    }
    worst_grad = std::max(worst_grad, rel_dev(grad, g));
  }
  std::printf("\n  %-9s perturbed truth (M moved %.2f rel): min eig(M) %.2e, |FD(ID)-qdd| %.1e, "
              "T vs qd'Mqd/2 %.1e, power %.1e, g vs dU/dq %.1e",
              Robot::kName, moved, min_eig, worst_fd, worst_T, worst_power, worst_grad);
  CHECK_TRUE(moved > 0.01);  // the draw really changed the dynamics
  CHECK_TRUE(min_eig > 0.0);
  CHECK_TRUE(worst_fd <= 1e-9);   // rounding only: cond(M) ~1e4 times 1e-16
  CHECK_TRUE(worst_T <= 1e-12);   // two summation orders of the same quadratic form
  CHECK_TRUE(worst_power <= 1e-7);  // the finite-difference error estimate above, x 1e4
  CHECK_TRUE(worst_grad <= 1e-7);   // 1e-10 round-off estimate x 1e3
}

}  // namespace

TEST_GROUP(RigidBodyModel){};

TEST(RigidBodyModel, EqualsGeneratedPanda) { equals_generated<momenta::robots::panda>(11); }
TEST(RigidBodyModel, EqualsGeneratedUr5) { equals_generated<momenta::robots::ur5>(12); }
TEST(RigidBodyModel, EqualsGeneratedPlanar2r) { equals_generated<momenta::robots::planar2r>(13); }
#if MOMENTA_SIL_RANDOM_ROBOTS
// Random URDFs (tests/dynamics): prismatic joints, rotated origins, off-axis inertias,
// merged fixed links, odd gravity vectors (rand_08, rand_16).
TEST(RigidBodyModel, EqualsGeneratedRandomUrdfs) {
  equals_generated<momenta::robots::rand_03>(14);
  equals_generated<momenta::robots::rand_07>(15);
  equals_generated<momenta::robots::rand_08>(16);
  equals_generated<momenta::robots::rand_16>(17);
}
#endif

TEST(RigidBodyModel, IdentitiesWithPerturbedParametersPanda) {
  identities_with_perturbed_parameters<momenta::robots::panda>(21);
}
TEST(RigidBodyModel, IdentitiesWithPerturbedParametersUr5) {
  identities_with_perturbed_parameters<momenta::robots::ur5>(22);
}
TEST(RigidBodyModel, IdentitiesWithPerturbedParametersPlanar2r) {
  identities_with_perturbed_parameters<momenta::robots::planar2r>(23);
}
#if MOMENTA_SIL_RANDOM_ROBOTS
TEST(RigidBodyModel, IdentitiesWithPerturbedParametersRandomPrismatic) {
  identities_with_perturbed_parameters<momenta::robots::rand_07>(24);
  identities_with_perturbed_parameters<momenta::robots::rand_08>(25);
}
#endif

// Scaling every mass and inertia by s scales M, c, g, T, U by s (the old mass_scale).
TEST(RigidBodyModel, ScaleInertiaScalesTheDynamics) {
  using R = momenta::robots::panda;
  using V = Eigen::Matrix<double, 7, 1>;
  auto m = RigidBodyModel<7>::from_robot<R>();
  m.scale_inertia(1.05);
  std::mt19937_64 rng(31);
  for (int n = 0; n < 20; ++n) {
    const V q = sil_test::random_q<R>(rng), qd = sil_test::random_vec<R>(rng, 2.0);
    const V qdd = sil_test::random_vec<R>(rng, 5.0);
    V a, b;
    R::inverse_dynamics(q, qd, qdd, a);
    m.inverse_dynamics(q, qd, qdd, b);
    CHECK_TRUE(rel_dev(b, Eigen::Matrix<double, 7, 1>(1.05 * a)) <= kEqualBound);
    CHECK_TRUE(rel_dev(m.kinetic_energy(q, qd), 1.05 * R::kinetic_energy(q, qd)) <= kEqualBound);
  }
}

// A point mass merged into the tip body: gravity torque gains J_c^T m g (J_c the generated
// point Jacobian of the mass's position: a kinematic reference).
TEST(RigidBodyModel, PointMassAddsItsGravityTorque) {
  using R = momenta::robots::panda;
  using V = Eigen::Matrix<double, 7, 1>;
  const auto m0 = RigidBodyModel<7>::from_robot<R>();
  auto m1 = m0;
  const Eigen::Vector3d r(0.03, -0.02, 0.11);
  m1.add_point_mass(R::kTipBody, 2.5, r);
  std::mt19937_64 rng(32);
  for (int n = 0; n < 20; ++n) {
    const V q = sil_test::random_q<R>(rng);
    V g0, g1;
    m0.gravity_torque(q, g0);
    m1.gravity_torque(q, g1);
    R::Jacobian<double> J;
    R::point_jacobian(R::kTipBody, r, q, J);
    const Eigen::Vector3d grav(R::kGravity[0], R::kGravity[1], R::kGravity[2]);
    const V expected = g0 - J.topRows<3>().transpose() * (2.5 * grav);
    CHECK_TRUE(rel_dev(g1, expected) <= kEqualBound);
  }
}

TEST(RigidBodyModel, DrawsAreSeededAndHaveTheStatedSigma) {
  using R = momenta::robots::panda;
  const auto nominal = RigidBodyModel<7>::from_robot<R>();
  InertialErrors<7> e;
  e.sigma_mass_rel = 0.1;
  e.sigma_com_m = 0.01;
  e.seed = 42;
  auto a = nominal, b = nominal, c = nominal;
  std::string why;
  CHECK_TRUE(momenta::sil::apply_inertial_errors(e, a, &why));
  CHECK_TRUE(momenta::sil::apply_inertial_errors(e, b, &why));
  e.seed = 43;
  CHECK_TRUE(momenta::sil::apply_inertial_errors(e, c, &why));
  for (int i = 0; i < 7; ++i) {
    CHECK_EQUAL(a.bodies[i].mass, b.bodies[i].mass);  // same seed, same truth (bit-exact)
    CHECK_TRUE(a.bodies[i].com == b.bodies[i].com);
  }
  CHECK_TRUE(a.bodies[3].mass != c.bodies[3].mass);
  // The sample std of the relative mass error over many seeds is the stated sigma: with
  // 7 x 400 draws the std of the sample std is sigma / sqrt(2 * 2800) = 1.3 %, bound 5 %.
  double s2 = 0.0, c2 = 0.0;
  int count = 0;
  for (std::uint64_t seed = 1; seed <= 400; ++seed) {
    auto m = nominal;
    e.seed = seed;
    CHECK_TRUE(momenta::sil::apply_inertial_errors(e, m, &why));
    for (int i = 0; i < 7; ++i) {
      const double d = m.bodies[i].mass / nominal.bodies[i].mass - 1.0;
      s2 += d * d;
      c2 += (m.bodies[i].com - nominal.bodies[i].com).squaredNorm() / 3.0;
      ++count;
    }
  }
  const double s = std::sqrt(s2 / count), sc = std::sqrt(c2 / count);
  std::printf("\n  draws: sample sigma mass_rel %.4f (stated 0.1), com %.5f m (stated 0.01)", s, sc);
  CHECK_TRUE(std::abs(s / 0.1 - 1.0) < 0.05);
  CHECK_TRUE(std::abs(sc / 0.01 - 1.0) < 0.05);
}

TEST(RigidBodyModel, InvalidBodiesAreRejectedWithAReason) {
  using R = momenta::robots::panda;
  const auto nominal = RigidBodyModel<7>::from_robot<R>();
  std::string why;
  InertialErrors<7> e;
  e.body[2].mass_rel = -1.0;  // zero mass
  auto m = nominal;
  CHECK_FALSE(momenta::sil::apply_inertial_errors(e, m, &why));
  CHECK_TRUE(why.find("truth link 2") != std::string::npos && why.find("mass") != std::string::npos);
  CHECK_TRUE(m.bodies[2].mass == nominal.bodies[2].mass);  // untouched on failure
  e = InertialErrors<7>{};
  e.body[4].inertia_rel = {{-0.9, -0.9, 0.0}};  // J1 + J2 < J3
  CHECK_FALSE(momenta::sil::apply_inertial_errors(e, m, &why));
  CHECK_TRUE(why.find("triangle") != std::string::npos);
  e = InertialErrors<7>{};
  e.sigma_mass_rel = -0.1;
  CHECK_FALSE(momenta::sil::apply_inertial_errors(e, m, &why));
  CHECK_TRUE(why.find("sigma") != std::string::npos);
  // Huge sigma: invalid draws are redrawn, every resulting body is valid.
  e = InertialErrors<7>{};
  e.sigma_mass_rel = 0.6;
  e.sigma_inertia_rel = 0.6;
  e.seed = 5;
  int redraws = 0;
  CHECK_TRUE_TEXT(momenta::sil::apply_inertial_errors(e, m, &why, &redraws), why.c_str());
  CHECK_TRUE(redraws > 0);
  CHECK_TRUE_TEXT(m.validate(&why), why.c_str());
  for (int i = 0; i < 7; ++i) {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(m.bodies[i].inertia_com);
    const Eigen::Vector3d J = es.eigenvalues();
    CHECK_TRUE(m.bodies[i].mass > 0.0 && J(0) >= 0.0 && J(0) + J(1) >= J(2) * (1 - 1e-12));
  }
  std::printf("\n  sigma 0.6: %d rejected draws, all bodies valid", redraws);
}
