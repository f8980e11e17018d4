// sil-plant-bench: wall-clock cost of Plant<panda>::advance(1 ms) at the default 10 kHz RK4
// (10 substeps x 4 stages), for the configurations scenarios use. Host tool, built -O2.
// Prints one line per configuration: median and 90th percentile over 20 batches of 200
// advances (µs per advance), so a loaded machine shows as spread rather than as a mean.
// Then the truth plant at the SIL's cycle settings (RK4 substep 1 ms and 0.25 ms per 1 ms
// cycle, with and without friction) as simulated seconds per wall second, and the cost of
// one forward-dynamics call and of a bare RK4 step of qdd = FD(q, qd, tau): the truth
// model's (rigid_body_model.h, what the plant integrates) next to the generated one's
// (what the plant integrated before the truth model; still the controller's model).
#include <Eigen/Dense>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include <momenta/robots/panda.h>
#include <momenta/sim/plant/sensors.h>

namespace {

using Robot = momenta::robots::panda;
using Plant = momenta::sil::Plant<Robot>;
using V3 = Eigen::Vector3d;

double measure(const char* name, Plant& plant) {
  Plant::Vec q0;
  q0 << 0.0, -0.4, 0.0, -2.0, 0.0, 1.6, 0.8;
  plant.reset(q0, Plant::Vec::Zero());
  Plant::Vec g;
  Robot::gravity_torque(q0, g);
  std::vector<double> batches;
  double sink = 0.0;
  for (int b = 0; b < 21; ++b) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < 200; ++k) {
      plant.set_command(g);
      plant.advance(1e-3);
      sink += plant.q()(0);
    }
    const auto t1 = std::chrono::steady_clock::now();
    if (b > 0) batches.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count() / 200.0);
  }
  std::sort(batches.begin(), batches.end());
  std::printf("%-44s median %7.1f us  p90 %7.1f us per advance(1 ms)%s\n", name,
              batches[batches.size() / 2], batches[batches.size() * 9 / 10],
              sink == 12345.0 ? " " : "");
  return batches[batches.size() / 2];
}

void truth_cycle(const char* name, double substep_s, bool friction) {
  Plant plant;
  Plant::Options o;
  o.integration_dt_s = substep_s;
  o.friction = friction;
  std::string err;
  if (!plant.init(o, &err)) std::printf("%s\n", err.c_str());
  const double us = measure(name, plant);
  std::printf("%-44s -> %.0f simulated s per wall s; 1 h scenario plant share %.1f s\n", "", 1e3 / us,
              3600.0 * 1e3 * us * 1e-6);
}

// ns per call of f(), median of 21 batches of 2000 calls.
template <class F>
double ns_per_call(F&& f) {
  std::vector<double> batches;
  for (int b = 0; b < 21; ++b) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < 2000; ++k) f();
    const auto t1 = std::chrono::steady_clock::now();
    batches.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / 2000.0);
  }
  std::sort(batches.begin(), batches.end());
  return batches[batches.size() / 2];
}

template <class FD>
double rk4_ns(FD&& fd) {
  Plant::Vec q, qd = Plant::Vec::Zero(), tau;
  q << 0.0, -0.4, 0.0, -2.0, 0.0, 1.6, 0.8;
  Robot::gravity_torque(q, tau);
  tau(0) += 1.0;
  const double h = 1e-3;
  return ns_per_call([&] {
    Plant::Vec k1, k2, k3, k4;
    fd(q, qd, tau, k1);
    fd(Plant::Vec(q + 0.5 * h * qd), Plant::Vec(qd + 0.5 * h * k1), tau, k2);
    fd(Plant::Vec(q + 0.5 * h * (qd + 0.5 * h * k1)), Plant::Vec(qd + 0.5 * h * k2), tau, k3);
    fd(Plant::Vec(q + h * (qd + 0.5 * h * k2)), Plant::Vec(qd + h * k3), tau, k4);
    q += h * qd + h * h / 6.0 * (k1 + k2 + k3);
    qd += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  });
}

}  // namespace

int main() {
  std::string err;
  {
    Plant plant;
    measure("panda rigid, no contacts", plant);
  }
  {
    Plant plant;
    Plant::Options o;
    o.friction = true;
    plant.init(o, &err);
    measure("panda rigid + friction", plant);
  }
  {
    Plant plant;
    Plant::Options o;
    o.friction = true;
    plant.init(o, &err);
    auto& c = plant.contacts();
    c.add_sphere_obstacle(V3(0.5, 0.0, 0.3), 0.1, {}, &err);
    c.add_box_obstacle(V3(0.4, 0.4, 0.2), Eigen::Matrix3d::Identity(), V3(0.1, 0.1, 0.1), {}, &err);
    c.add_plane_obstacle(V3(0, 0, -0.3), V3::UnitZ(), {}, &err);
    momenta::sil::DummyHead head;
    head.rest_position_m = V3(0.6, -0.3, 0.5);
    c.add_dummy_head(head, &err);
    momenta::sil::ScriptedForce f;
    f.link = "panda_link6";
    f.profile.magnitude_N = 10.0;
    c.add_scripted_force(f, &err);
    measure("panda rigid + friction + 4 obstacles + force", plant);
  }
  {
    Plant plant;
    Plant::Options o;
    o.friction = true;
    plant.init(o, &err);
    momenta::sil::Payload p;
    p.mass_kg = 1.0;
    plant.contacts().add_payload(p, &err);
    measure("panda rigid + friction + payload", plant);
  }
  {
    Plant plant;
    Plant::Options o;
    o.elastic = true;
    o.friction = true;
    o.stiffness_Nm_per_rad.setConstant(5000.0);
    o.damping_Nms_per_rad.setConstant(5.0);
    o.motor_inertia_kgm2.setConstant(0.3);
    if (!plant.init(o, &err)) std::printf("%s\n", err.c_str());
    measure("panda elastic + friction", plant);
  }
  std::printf("\ntruth plant at the SIL cycle (advance(1 ms), RK4):\n");
  truth_cycle("panda truth, 1 ms substep", 1e-3, false);
  truth_cycle("panda truth, 1 ms substep + friction", 1e-3, true);
  truth_cycle("panda truth, 0.25 ms substeps", 0.25e-3, false);
  truth_cycle("panda truth, 0.25 ms substeps + friction", 0.25e-3, true);
  {
    // the evaluator the plant keeps (parameters prepared once), not RigidBodyModel's
    // per-call convenience methods, which build one every call
    const momenta::sil::RigidBodyDynamics<7> truth(momenta::sil::RigidBodyModel<7>::from_robot<Robot>());
    Plant::Vec q, qd, tau, out;
    q << 0.1, -0.4, 0.2, -2.0, 0.3, 1.6, 0.8;
    qd << 0.3, -0.2, 0.5, 0.1, -0.4, 0.6, 0.2;
    tau.setConstant(1.0);
    double sink = 0.0;
    const double gen_fd = ns_per_call([&] {
      Robot::forward_dynamics(q, qd, tau, out);
      sink += out(0);
      q(0) += 1e-9;
    });
    const double truth_fd = ns_per_call([&] {
      truth.forward_dynamics(q, qd, tau, out);
      sink += out(0);
      q(0) += 1e-9;
    });
    const double truth_id = ns_per_call([&] {
      truth.inverse_dynamics(q, qd, tau, out);
      sink += out(0);
      q(0) += 1e-9;
    });
    Plant::Mat M;
    const double truth_m = ns_per_call([&] {
      truth.mass_matrix(q, M);
      sink += M(0, 0);
      q(0) += 1e-9;
    });
    std::printf("\nforward dynamics per call: generated %.0f ns, truth (RNEA + CRBA + Cholesky) %.0f ns "
                "(truth RNEA %.0f ns, CRBA %.0f ns)%s\n",
                gen_fd, truth_fd, truth_id, truth_m, sink == 12345.0 ? " " : "");
    const double gen_rk4 = rk4_ns([](const Plant::Vec& a, const Plant::Vec& b, const Plant::Vec& c,
                                     Plant::Vec& d) { Robot::forward_dynamics(a, b, c, d); });
    const double truth_rk4 = rk4_ns([&truth](const Plant::Vec& a, const Plant::Vec& b, const Plant::Vec& c,
                                             Plant::Vec& d) { truth.forward_dynamics(a, b, c, d); });
    std::printf("bare RK4 step of qdd = FD: generated %.2f us, truth %.2f us\n", gen_rk4 * 1e-3,
                truth_rk4 * 1e-3);
  }
  return 0;
}
