// Payload identification on the Panda (static, identification/payload.h): an unknown
// point-mass payload on the last body makes the payload-free model trip the detector; ten
// static poses identify its mass and CoM; with the compensation as known torque the same
// motions no longer trip it. (The closed-loop part of the former test_payload.cpp; the
// checks are in test_payload_checks.cpp, the fixture in payload_test_fixture.h.)
#include "payload_test_fixture.h"

#include <momenta/residuals/momentum_residual.h>

#include <cmath>
#include <cstdint>

#include <CppUTest/TestHarness.h>

using momenta::CollisionDetector;
using momenta::FaultWord;
using momenta::MotionPhase;
using momenta::PayloadCompensation;
using momenta::PayloadEstimator;
using momenta::Status;
namespace fault = momenta::fault;
using namespace payload_test;

namespace {
// Plant: the Panda carrying a point mass (gravity AND inertia of the payload):
//   (M + m J_pᵀJ_p) q̈ = τ − c − g + m J_pᵀ (g₀ − J̇_p q̇),    RK4.
// Not RigidArmSim: its external torque cannot depend on q̈, and the payload's inertia must
// be in the plant to show honestly what the gravity-only compensation leaves.
class PayloadPlant {
 public:
  explicit PayloadPlant(const V& q0) : q_(q0), qd_(V::Zero()) {}
  void step(double dt, const V& tau) {
    V k1q = qd_, k1v, k2v, k3v, k4v;
    accel(q_, qd_, tau, k1v);
    const V k2q = qd_ + 0.5 * dt * k1v;
    accel(V(q_ + 0.5 * dt * k1q), k2q, tau, k2v);
    const V k3q = qd_ + 0.5 * dt * k2v;
    accel(V(q_ + 0.5 * dt * k2q), k3q, tau, k3v);
    const V k4q = qd_ + dt * k3v;
    accel(V(q_ + dt * k3q), k4q, tau, k4v);
    q_ += dt / 6.0 * (k1q + 2.0 * k2q + 2.0 * k3q + k4q);
    qd_ += dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
  }
  const V& q() const { return q_; }
  const V& qd() const { return qd_; }

 private:
  static void accel(const V& q, const V& qd, const V& tau, V& qdd) {
    M7 M;
    V c, g;
    Panda::mass_matrix(q, M);
    Panda::coriolis_torque(q, qd, c);
    Panda::gravity_torque(q, g);
    Panda::Jacobian<double> J;
    Panda::Vector6<double> Jdqd;
    Panda::point_jacobian(kBody, kCom, q, J);
    Panda::point_jacobian_dot_qd(kBody, kCom, q, qd, Jdqd);
    const Eigen::Matrix<double, 3, 7> Jp = J.topRows<3>();
    const Eigen::Vector3d g0(Panda::kGravity[0], Panda::kGravity[1], Panda::kGravity[2]);
    const M7 Ma = M + kMass * Jp.transpose() * Jp;
    const V rhs = tau - c - g + kMass * Jp.transpose() * (g0 - Jdqd.head<3>());
    qdd = Ma.ldlt().solve(rhs);
  }
  V q_, qd_;
};

struct RunStats {
  std::int64_t false_detections = 0;  // samples with detected == true (there is no collision)
  double worst_ratio = 0.0;           // max_j |r_j| / γ_contact,j over the run
  int samples_added = 0;
};

// Visits the ten poses: 1.5 s cosine-blended move, 1.0 s dwell; at the end of each dwell
// the residual is offered to the estimator (if given). `comp` (if given) provides the
// known torque for the residual. Controller: PD + the payload-free model's gravity
// (+ the compensation's holding torque when comp is given).
RunStats visit_poses(PayloadEstimator<Panda, double>* estimator, const PayloadCompensation<Panda, double>* comp) {
  constexpr double dt = 1e-3;
  const V kp = (V() << 600, 600, 600, 600, 250, 150, 50).finished();
  const V kd = (V() << 50, 50, 50, 40, 20, 15, 5).finished();
  PayloadPlant plant(ready_pose());
  momenta::MomentumResidual<Panda, double> residual(momenta::MomentumResidual<Panda, double>::Params::uniform(50.0));
  Detector detector(detector_params());
  RunStats stats;
  V tau_prev = V::Zero(), known_prev = V::Zero();
  std::uint64_t noise_state = 12345u;
  auto noise = [&noise_state]() {  // uniform in [-0.03, 0.03] Nm: motor-current noise
    noise_state = noise_state * 6364136223846793005ull + 1442695040888963407ull;
    return 0.06 * (static_cast<double>(noise_state >> 11) / 9007199254740992.0 - 0.5);
  };
  V from = ready_pose();
  for (int i = 0; i < 10; ++i) {
    const V to = pose(i);
    const int n_move = 1500, n_dwell = 1000;
    for (int k = 0; k < n_move + n_dwell; ++k) {
      const double s = k < n_move ? 0.5 - 0.5 * std::cos(M_PI * k / n_move) : 1.0;
      const double sd = k < n_move ? 0.5 * M_PI / (n_move * dt) * std::sin(M_PI * k / n_move) : 0.0;
      const V q_des = from + s * (to - from);
      const V qd_des = sd * (to - from);
      V tau_measured = tau_prev;
      for (int j = 0; j < 7; ++j) tau_measured(j) += noise();
      FaultWord f;
      {
        momenta_test::NoHeapScope no_heap;
        CHECK(residual.update(plant.q(), plant.qd(), tau_measured, known_prev, dt, f) == Status::kOk);
        CHECK(detector.update(residual.residual(), MotionPhase::kCruising, f) == Status::kOk);
      }
      CHECK_FALSE(f.any());
      if (detector.output().detected) ++stats.false_detections;
      if (i > 0 || k > 100) {  // after the residual's start (it anchors at rest at q0)
        for (int j = 0; j < 7; ++j) {
          stats.worst_ratio = std::fmax(stats.worst_ratio, std::fabs(residual.residual()(j)) /
                                                               detector.params().cruising.contact(j));
        }
      }
      if (estimator != nullptr && k == n_move + n_dwell - 1) {
        FaultWord e;
        if (estimator->add_residual_sample(plant.q(), plant.qd(), residual.residual(), e) == Status::kOk) {
          ++stats.samples_added;
        }
      }
      V g;
      Panda::gravity_torque(plant.q(), g);
      V tau = g + kp.cwiseProduct(q_des - plant.q()) + kd.cwiseProduct(qd_des - plant.qd());
      V known = V::Zero();
      if (comp != nullptr) {
        V hold;
        comp->holding_torque(plant.q(), hold);
        tau += hold;
        comp->known_torque(plant.q(), known);
      }
      plant.step(dt, tau);
      tau_prev = tau;
      known_prev = known;
    }
    from = to;
  }
  return stats;
}
}  // namespace

TEST_GROUP(Payload){};

// Measured (this plant, ±0.03 Nm uniform torque noise, one residual sample per pose):
// mass error 1.7e-4 kg, CoM error 0.12 mm, fit RMS 2.7e-3 Nm, excitation 0.07; before:
// 24980 of 25000 samples falsely "detected", worst |r_j|/γ_j = 3.4; after compensation:
// none, worst 0.36. Stated bounds: 0.01 kg (< 1 %), 1 mm, 0 detections, ratio < 0.5.
TEST(Payload, UnknownPayloadTripsTheDetectorIsIdentifiedAndThenCompensated) {
  PayloadEstimator<Panda, double> estimator;
  const RunStats before = visit_poses(&estimator, nullptr);
  CHECK(before.false_detections > 1000);  // the payload alone is taken for a collision
  CHECK(before.worst_ratio > 1.5);
  CHECK_EQUAL(10, before.samples_added);

  FaultWord f;
  CHECK(estimator.estimate(f) == Status::kOk);
  CHECK_FALSE(f.any());
  const auto& e = estimator.last_estimate();
  CHECK(e.accepted);
  DOUBLES_EQUAL(kMass, e.mass, 0.01);
  CHECK((e.com - kCom).norm() < 1e-3);
  CHECK(e.fit_rms < 0.05);

  PayloadCompensation<Panda, double> comp;
  CHECK(comp.set(e, kBody, f) == Status::kOk);
  const RunStats after = visit_poses(nullptr, &comp);
  CHECK_EQUAL(0, after.false_detections);
  // what is left is the payload's inertia during the moves (neglected) and the noise:
  // under half of the contact thresholds on this trajectory
  CHECK(after.worst_ratio < 0.5);
}
