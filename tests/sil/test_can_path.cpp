// sensors.through_can (sim/runner can_path.h): the SIL sample goes through the catalogue's drive
// frames, so the pipeline sees the DBC's resolutions and ranges.
//   - decoded - true is within half a DBC step for q, q̇ and effort, classic and FD, and every
//     decoded value is a whole number of steps (a wrong factor in the codec fails one or both);
//   - a value outside its signal's DBC range, or NaN, is refused with the signal's name, and
//     the sample handed in is left as it was (no clamp);
//   (the loader's refusals of `true` and of sensors the catalogue does not carry: tests/sil/bad.)
// The steps and ranges below are typed in from protocol/momenta.dbc (SG_ ... (factor,0)
// [min|max]), not taken from the catalogue's constants, so they check the code against the DBC.
#include <momenta/sim/runner/can_path.h>
#include <momenta/sim/runner/scenario.h>

#include <Eigen/Core>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <string>

#include <CppUTest/TestHarness.h>

namespace {

using momenta::sil_runner::CanPathMode;
using Path = momenta::sil_runner::CanSensorPath<7>;
using Vec = Path::Vec;

// momenta.dbc: J*_q_rad (0.000001,0) [-8.388607|8.388607]; J*_qd_rad_s (0.0005,0)
// [-16.3835|16.3835]; classic JointState effort 15 bits (0.01,0) [-163.83|163.83], FD J*_effort
// 16 bits (0.01,0) [-327.67|327.67].
constexpr double kQStep = 0.000001, kQdStep = 0.0005, kEffortStep = 0.01;
constexpr double kQMax = 8.388607, kQdMax = 16.3835, kClassicEffortMax = 163.83, kFdEffortMax = 327.67;

// |decoded - true| <= step / 2 (round to nearest; 1e-9 relative slack for the double products)
// and decoded = whole number of steps.
void check_field(double truth, double decoded, double step, const char* what) {
  const double half = 0.5 * step * (1.0 + 1e-9) + 1e-12 * std::fabs(truth);
  if (!(std::fabs(decoded - truth) <= half)) {
    FAIL((std::string(what) + ": |decoded - true| = " + std::to_string(std::fabs(decoded - truth)) +
          " exceeds half a DBC step " + std::to_string(0.5 * step)).c_str());
  }
  const double counts = decoded / step;
  if (!(std::fabs(counts - std::round(counts)) < 1e-6)) {
    FAIL((std::string(what) + ": decoded " + std::to_string(decoded) + " is not a whole number of DBC steps").c_str());
  }
}

// Values off the grid by a spread of fractions of a step, over most of each range.
void sample(int i, Vec& q, Vec& qd, Vec& tau, double effort_max) {
  for (int j = 0; j < 7; ++j) {
    const double x = std::sin(0.37 * i + 1.3 * j);  // [-1, 1]
    q(j) = 0.98 * kQMax * x + 0.123457 * kQStep * (j + 1);
    qd(j) = 0.98 * kQdMax * std::cos(0.29 * i + j) + 0.3791 * kQdStep;
    tau(j) = 0.98 * effort_max * std::sin(0.53 * i - j) + 0.4617 * kEffortStep;
  }
}

void check_round_trip(CanPathMode mode, double effort_max) {
  Path path(mode);
  int moved = 0;
  for (int i = 0; i < 200; ++i) {
    Vec q, qd, tau;
    sample(i, q, qd, tau, effort_max);
    const Vec q0 = q, qd0 = qd, tau0 = tau;
    std::string why;
    CHECK_TEXT(path.pass(q, qd, tau, 1e-3 * i, why), why.c_str());
    for (int j = 0; j < 7; ++j) {
      check_field(q0(j), q(j), kQStep, "q_rad");
      check_field(qd0(j), qd(j), kQdStep, "qd_rad_s");
      check_field(tau0(j), tau(j), kEffortStep, "effort");
      moved += (q(j) != q0(j)) + (qd(j) != qd0(j)) + (tau(j) != tau0(j));
    }
  }
  // the inputs are off the grid: a pass-through would leave them all unchanged
  CHECK_EQUAL(200 * 7 * 3, moved);
  LONGS_EQUAL(mode == CanPathMode::kClassic ? 200 * 7 : 200, path.frames());
}

// Bit-for-bit the same (NaN included).
bool same(const Vec& a, const Vec& b) { return std::memcmp(a.data(), b.data(), sizeof(double) * 7) == 0; }

// One joint out of range: refused, the reason names the signal, the sample is untouched.
void check_refused(CanPathMode mode, int joint, double q, double qd, double tau, const char* signal) {
  Path path(mode);
  Vec vq = Vec::Constant(0.1), vqd = Vec::Constant(0.2), vtau = Vec::Constant(1.0);
  vq(joint) = q;
  vqd(joint) = qd;
  vtau(joint) = tau;
  const Vec q0 = vq, qd0 = vqd, tau0 = vtau;
  std::string why;
  CHECK_FALSE(path.pass(vq, vqd, vtau, 0.0, why));
  CHECK_TEXT(why.find(signal) != std::string::npos, why.c_str());
  CHECK(same(vq, q0));
  CHECK(same(vqd, qd0));
  CHECK(same(vtau, tau0));
}

}  // namespace

TEST_GROUP(SilCanPath){};

TEST(SilCanPath, ClassicWithinHalfAStep) { check_round_trip(CanPathMode::kClassic, kClassicEffortMax); }

TEST(SilCanPath, FdWithinHalfAStep) { check_round_trip(CanPathMode::kFd, kFdEffortMax); }

TEST(SilCanPath, OffIsThePlantSample) {
  Path path(CanPathMode::kOff);
  Vec q = Vec::Constant(0.1234567891), qd = Vec::Constant(0.3), tau = Vec::Constant(2.345678);
  const Vec q0 = q;
  std::string why;
  CHECK(path.pass(q, qd, tau, 0.0, why));
  CHECK(q == q0);
}

TEST(SilCanPath, OutOfRangeIsRefusedNotClamped) {
  // just past each DBC range (one and a half steps beyond max rounds outside the raw range)
  check_refused(CanPathMode::kClassic, 3, kQMax + 1.5 * kQStep, 0.0, 0.0, "q_rad");
  check_refused(CanPathMode::kClassic, 0, 0.0, -(kQdMax + 1.5 * kQdStep), 0.0, "qd_rad_s");
  check_refused(CanPathMode::kClassic, 6, 0.0, 0.0, kClassicEffortMax + 1.5 * kEffortStep, "effort");
  check_refused(CanPathMode::kFd, 2, 0.0, 0.0, -(kFdEffortMax + 1.5 * kEffortStep), "effort");
  check_refused(CanPathMode::kFd, 5, -(kQMax + 1.5 * kQStep), 0.0, 0.0, "q_rad");
  check_refused(CanPathMode::kClassic, 1, std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0, "q_rad");
  // the classic effort field is narrower than the FD one: 200 Nm goes over FD only
  Path fd(CanPathMode::kFd);
  Vec q = Vec::Zero(), qd = Vec::Zero(), tau = Vec::Constant(200.0);
  std::string why;
  CHECK_TEXT(fd.pass(q, qd, tau, 0.0, why), why.c_str());
  check_refused(CanPathMode::kClassic, 4, 0.0, 0.0, 200.0, "effort");
  // at the range's edge the value is carried
  Path classic(CanPathMode::kClassic);
  q = Vec::Constant(kQMax);
  qd = Vec::Constant(-kQdMax);
  tau = Vec::Constant(kClassicEffortMax);
  CHECK_TEXT(classic.pass(q, qd, tau, 0.0, why), why.c_str());
  DOUBLES_EQUAL(kQMax, q(0), 0.5 * kQStep);
}
