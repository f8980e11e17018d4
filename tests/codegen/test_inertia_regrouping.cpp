// The regrouped inertial parameters (codegen/src/dynamics_algorithms.h regrouped_parameters)
// against independent facts:
//  - the dynamics do not change: M, tau = M qdd + c + g (RNEA), p = M qd, S^T qd, T and the
//    cycle terms of ChainAlgorithms in double with the regrouped parameters equal those with
//    the bodies' own (InertialParameters::kPhysical) at random states, to the rounding of the
//    few hundred operations each takes (1e-12 of the quantity's scale), on the Panda, the UR5,
//    the planar 2R and a hand-made chain with x / y / z / skew axes and a prismatic joint;
//  - the zeros the grouping promises: every body of a revolute joint about a coordinate axis
//    has mass 0, no first moment along the axis and one zero diagonal inertia entry; a body
//    of a skew-axis or prismatic joint keeps its own mass;
//  - on an arm whose joints all turn about coordinate axes (the Panda) every body's mass
//    ends on the root;
//  - the CRBA's M (composite inertias, rotated about coordinate axes in the double-angle form,
//    rotate_symmetric_about_axis) equals M column by column from the RNEA (M e_j = tau at
//    qd = 0, qdd = e_j, no gravity: no composite inertias, no rotation of a matrix), with
//    either parameter set.
#include "chain.h"
#include "dynamics_algorithms.h"

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <CppUTest/TestHarness.h>

namespace cg = momenta::codegen;

namespace {

cg::Chain load(const char* urdf, const char* root, const char* tip) {
  cg::ChainRequest req;
  req.urdf_path = urdf;
  req.root_link = root;
  req.tip_link = tip;
  cg::Chain chain;
  cg::InputError err;
  CHECK_TRUE_TEXT(cg::load_chain(req, chain, err), "the URDF must load");
  return chain;
}

// A chain with a z, an x, a skew (not a coordinate axis), a prismatic and a y joint, full
// inertias and centres of mass off every axis, frames rotated and offset.
cg::Chain mixed_chain() {
  cg::Chain c;
  const Eigen::Vector3d axes[5] = {Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX(), Eigen::Vector3d(1.0, 2.0, 2.0) / 3.0,
                                   Eigen::Vector3d::UnitY(), -Eigen::Vector3d::UnitY()};
  for (int i = 0; i < 5; ++i) {
    cg::ChainJoint j;
    j.name = "j" + std::to_string(i);
    j.child_link = "l" + std::to_string(i);
    j.type = i == 3 ? cg::ChainJointType::kPrismatic : cg::ChainJointType::kRevolute;
    j.axis = axes[i];
    j.origin.R = Eigen::AngleAxisd(0.3 + 0.4 * i, Eigen::Vector3d(1.0, -0.5 * i, 0.7).normalized()).toRotationMatrix();
    j.origin.p = Eigen::Vector3d(0.1 * i, -0.2, 0.15 + 0.05 * i);
    j.body.mass = 1.0 + 0.5 * i;
    j.body.com = Eigen::Vector3d(0.03 * (i + 1), -0.02 * i, 0.05);
    Eigen::Matrix3d I;
    I << 0.02 + 0.01 * i, 0.001, -0.002, 0.001, 0.03, 0.0015 * i, -0.002, 0.0015 * i, 0.025;
    j.body.inertia_com = I;
    c.joints.push_back(j);
  }
  return c;
}

double norm(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x * x;
  return std::sqrt(s);
}
double max_diff(const std::vector<double>& a, const std::vector<double>& b) {
  double m = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) m = std::fmax(m, std::fabs(a[i] - b[i]));
  return m;
}
std::vector<double> flat(const std::vector<std::vector<double>>& M) {
  std::vector<double> v;
  for (const auto& r : M) v.insert(v.end(), r.begin(), r.end());
  return v;
}

// Every quantity of both parameter sets at `states` random states; the largest difference
// relative to the quantity's norm (plus a floor of 1e-9, for quantities that vanish).
double worst_relative_difference(const cg::Chain& chain, int states) {
  const std::size_t n = chain.joints.size();
  const Eigen::Vector3d gravity(0.3, -1.1, -9.81);
  std::mt19937_64 rng(8128);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  double worst = 0.0;
  auto check = [&](const std::vector<double>& a, const std::vector<double>& b) {
    worst = std::fmax(worst, max_diff(a, b) / (norm(b) + 1e-9));
  };
  for (int k = 0; k < states; ++k) {
    std::vector<double> q(n), qd(n), qdd(n);
    for (std::size_t i = 0; i < n; ++i) {
      q[i] = u(rng);
      qd[i] = u(rng);
      qdd[i] = u(rng);
    }
    const cg::ChainAlgorithms<double> grouped(chain, q);
    const cg::ChainAlgorithms<double> physical(chain, q, cg::InertialParameters::kPhysical);
    check(flat(grouped.mass_matrix()), flat(physical.mass_matrix()));
    check(grouped.inverse_dynamics(qd, qdd, gravity), physical.inverse_dynamics(qd, qdd, gravity));
    check(grouped.momentum(qd), physical.momentum(qd));
    check({grouped.kinetic_energy(qd)}, {physical.kinetic_energy(qd)});
    std::vector<double> p1, s1, p2, s2;
    grouped.momentum_and_christoffel_transpose_qd(qd, p1, s1);
    physical.momentum_and_christoffel_transpose_qd(qd, p2, s2);
    check(p1, p2);
    check(s1, s2);
    const auto a = grouped.cycle_quantities(qd, gravity);
    const auto b = physical.cycle_quantities(qd, gravity);
    check(a.g, b.g);
    check(a.h, b.h);
    check(flat(a.M), flat(b.M));
    // potential_energy is the absolute U of the bodies' own parameters either way
    CHECK_EQUAL(physical.potential_energy(gravity), grouped.potential_energy(gravity));
  }
  return worst;
}

}  // namespace

TEST_GROUP(InertiaRegrouping){};

// Bound: 1e-12 relative. Each quantity is a few hundred double operations (rounding 1.1e-16
// each) on terms up to ~100x the result (the Panda's M_00 sums composite terms of ~1 kg m^2
// into ~0.1-1); a wrong grouping (a part that feels its joint, a wrong frame) changes M by the
// moved inertia itself, >= 1e-4 of M here.
constexpr double kRelative = 1e-12;

TEST(InertiaRegrouping, PandaDynamicsUnchanged) {
  CHECK_TRUE(worst_relative_difference(load(MOMENTA_PANDA_URDF, "panda_link0", "panda_link8"), 200) < kRelative);
}

TEST(InertiaRegrouping, Ur5DynamicsUnchanged) {
  CHECK_TRUE(worst_relative_difference(load(MOMENTA_UR5_URDF, "base", "tool0"), 200) < kRelative);
}

TEST(InertiaRegrouping, Planar2rDynamicsUnchanged) {
  CHECK_TRUE(worst_relative_difference(load(MOMENTA_PLANAR2R_URDF, "base", "tip"), 200) < kRelative);
}

TEST(InertiaRegrouping, MixedAxesAndPrismaticDynamicsUnchanged) {
  CHECK_TRUE(worst_relative_difference(mixed_chain(), 300) < kRelative);
}

TEST(InertiaRegrouping, TheZerosItPromises) {
  const cg::Chain c = mixed_chain();
  const std::vector<cg::InertiaParameters> p = cg::regrouped_parameters(c);
  // joints 0 (z), 1 (x), 4 (-y) revolute about coordinate axes: k = 2, 0, 1, l = k + 2 mod 3
  const int k_of[5] = {2, 0, -1, -1, 1};
  for (int i = 0; i < 5; ++i) {
    const cg::InertiaParameters& b = p[static_cast<std::size_t>(i)];
    const int k = k_of[i];
    if (k < 0) {
      CHECK_TRUE(b.mass > 0.0);  // skew axis (2) and prismatic (3): kept, and received the next body's part
      continue;
    }
    CHECK_EQUAL(0.0, b.mass);
    CHECK_EQUAL(0.0, b.h[k]);
    CHECK_EQUAL(0.0, b.I_o((k + 2) % 3, (k + 2) % 3));
  }
  // body 3 (prismatic) holds body 4's mass as well as its own; body 2 (skew) its own only
  CHECK_EQUAL(c.joints[3].body.mass + c.joints[4].body.mass, p[3].mass);
  CHECK_EQUAL(c.joints[2].body.mass, p[2].mass);
}

TEST(InertiaRegrouping, EveryMassLeavesAnAllCoordinateAxisArm) {
  const cg::Chain chain = load(MOMENTA_PANDA_URDF, "panda_link0", "panda_link8");
  const std::vector<cg::InertiaParameters> p = cg::regrouped_parameters(chain);
  for (const cg::InertiaParameters& b : p) CHECK_EQUAL(0.0, b.mass);
}

TEST(InertiaRegrouping, CompositeMassMatrixEqualsRneaColumns) {
  const cg::Chain chains[3] = {mixed_chain(), load(MOMENTA_PANDA_URDF, "panda_link0", "panda_link8"),
                               load(MOMENTA_UR5_URDF, "base", "tool0")};
  std::mt19937_64 rng(4711);
  std::uniform_real_distribution<double> u(-2.5, 2.5);
  for (const cg::Chain& chain : chains) {
    const std::size_t n = chain.joints.size();
    for (int k = 0; k < 100; ++k) {
      std::vector<double> q(n);
      for (double& x : q) x = u(rng);
      for (cg::InertialParameters which : {cg::InertialParameters::kRegrouped, cg::InertialParameters::kPhysical}) {
        const cg::ChainAlgorithms<double> alg(chain, q, which);
        const std::vector<std::vector<double>> M = alg.mass_matrix();
        std::vector<double> crba, rnea;
        for (std::size_t j = 0; j < n; ++j) {
          std::vector<double> e(n, 0.0);
          e[j] = 1.0;
          const std::vector<double> col = alg.inverse_dynamics(std::vector<double>(n, 0.0), e, Eigen::Vector3d::Zero());
          for (std::size_t i = 0; i < n; ++i) {
            crba.push_back(M[i][j]);
            rnea.push_back(col[i]);
          }
        }
        CHECK_TRUE(max_diff(crba, rnea) <= kRelative * norm(rnea));
      }
    }
  }
}
