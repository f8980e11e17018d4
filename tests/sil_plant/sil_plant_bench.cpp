// sil-plant-bench: wall-clock cost of Plant<panda>::advance(1 ms) at the default 10 kHz RK4
// (10 substeps x 4 stages), for the configurations scenarios use. Host tool, built -O2.
// Prints one line per configuration: median and 90th percentile over 20 batches of 200
// advances (µs per advance), so a loaded machine shows as spread rather than as a mean.
#include <Eigen/Dense>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include <momenta/robots/panda.h>
#include <momenta/sil/sensors.h>

namespace {

using Robot = momenta::robots::panda;
using Plant = momenta::sil::Plant<Robot>;
using V3 = Eigen::Vector3d;

void measure(const char* name, Plant& plant) {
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
  return 0;
}
