// momenta-firmware-inputs: writes the scripted inputs of the firmware image
// (platform/cortex_m/firmware) as a C++ header, deterministically (no randomness, no
// clock): a smooth joint trajectory of the default robot with the motor torques that
// realise it, and a contact force on one link from a given sample on.
//
//   momenta-firmware-inputs --out FILE [--samples N] [--dt S] [--contact-sample K]
//                           [--contact-body B] [--force FX,FY,FZ | --force auto]
//
// --force auto (any robot, tools/firmware/run_firmware.sh --urdf): F points along the
// translational Jacobian column of the contact body's own joint at the contact point, at the
// pose of the contact's first interval (the push that loads that joint most: tau_K,b =
// J_b^T F = |J_b| |F|), with |F| such that tau_K,b = 4 x the joint's 5 % isolation threshold
// there; the check below (>= 2 x over the whole contact) still applies. The joint motion is
// then at most 0.2 rad per joint (make_trajectory).
//
// Trajectory (starts at rest, so the observer may start with qd_hat = 0):
//   q_j(t) = c_j + A_j (1 - cos(w_j t)),  qd_j = A_j w_j sin(w_j t),  qdd_j = A_j w_j^2 cos(w_j t)
// Sample k is taken at t_k = k dt. Its torque is the one held over (t_{k-1}, t_k]
// (TorqueSampling::kHeldOverInterval): inverse dynamics at the interval midpoint (the
// residual integrates a held torque as dt tau, and the midpoint rule makes that exact to
// O(dt^3) per step), minus the contact's joint torque J_K^T F for every interval from
// `contact_sample` on: M qdd + c + g = tau + tau_K (seed: "Monitoring collisions"), so
// with the motion unchanged the motor torque is ID - tau_K and the residual sees tau_K.
// F acts in the root frame at a fixed point of the contact body (kContactPoint).
//
// The file is written to FILE.tmp and renamed: never a half-written header. Errors (bad
// arguments, a trajectory outside the joint limits, a contact that would not be
// isolable) name the argument or the joint and exit 2.
#include <momenta/fixed_point.h>  // first: core/ templates see the Fixed overloads

#include MOMENTA_DEFAULT_ROBOT_HEADER

#include <momenta/pipeline/collision_pipeline.h>

#include "output_file.h"

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace {

using Robot = momenta::robots::MOMENTA_DEFAULT_ROBOT;
using Vector = Robot::Vector<double>;
constexpr int N = Robot::kDof;

[[noreturn]] void fail(const std::string& message) {
  std::fprintf(stderr, "momenta-firmware-inputs: error: %s\n", message.c_str());
  std::exit(2);
}

double parse_double(const char* option, const char* text) {
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (end == text || *end != '\0' || !std::isfinite(v)) fail(std::string(option) + ": not a finite number: '" + text + "'");
  return v;
}
long parse_int(const char* option, const char* text) {
  char* end = nullptr;
  const long v = std::strtol(text, &end, 10);
  if (end == text || *end != '\0') fail(std::string(option) + ": not an integer: '" + text + "'");
  return v;
}

// Rejected samples (issue 10 item 5: a rejected sample must take the cycle's usual count):
// one sample whose torque is not finite (a quiet NaN on joint kNonFiniteJoint) and one whose
// position jumps by kJumpRad on joint kJumpJoint, kNonFiniteAfterContact and
// kJumpAfterContact samples after the contact: after the first detection, which
// compare.cpp requires within 50 samples of the contact. 0.5 rad is beyond both plausibility
// limits a pipeline applies: the observer's max_joint_speed_rad_s * T (20 rad/s * 1 ms =
// 0.02 rad) and the residual's max_position_step (0.1 rad per update, the velocity-given
// image's). The tables hold the clean trajectory; the images apply these when they load the
// sample (platform/cortex_m/firmware/scripted_rejects.h), except the Q31.32 image (no NaN in
// the format; tools/firmware/README.md).
constexpr long kNonFiniteAfterContact = 60;
constexpr long kJumpAfterContact = 100;
constexpr int kNonFiniteJoint = 2;
constexpr int kJumpJoint = 1;
constexpr double kJumpRad = 0.5;

struct Trajectory {
  Vector centre, amplitude, omega;
  void at(double t, Vector& q, Vector& qd, Vector& qdd) const {
    for (int j = 0; j < N; ++j) {
      const double wt = omega(j) * t;
      q(j) = centre(j) + amplitude(j) * (1.0 - std::cos(wt));
      qd(j) = amplitude(j) * omega(j) * std::sin(wt);
      qdd(j) = amplitude(j) * omega(j) * omega(j) * std::cos(wt);
    }
  }
};

// Joint j: centre in the middle of its range, shifted down by the amplitude so the motion
// (c .. c + 2A) stays centred; amplitude 6-12 % of the range, 0.4-1.0 Hz. With
// `max_amplitude` (--force auto, any robot): at most that [rad|m], since a robot with +-2 pi
// joints would otherwise swing ~1 rad during the contact and turn the fixed contact force
// away from the joint it loads (and exceed its velocity limits).
// Quadrant crossings (issue 10 item 5: the same instruction count every cycle, also when a
// joint's sin/cos changes quadrant): then each revolute joint's centre is moved so that the
// odd multiple of pi/4 nearest to the middle of its sweep over the run (t in [0, t_end]) is
// crossed half way, where the whole motion c .. c + 2A stays inside the joint's limits
// (momenta::trig::sincos reduces by pi/2 to k = nearest integer of 2x/pi, which changes at
// x = (2m + 1) pi/4). A joint that cannot is left where it was.
Trajectory make_trajectory(double t_end, double max_amplitude = 1e300) {
  constexpr double kPi = 3.14159265358979323846;
  Trajectory tr;
  for (int j = 0; j < N; ++j) {
    const std::size_t u = static_cast<std::size_t>(j);
    const double lo = Robot::kPositionLower[u];
    const double hi = Robot::kPositionUpper[u];
    const double range = Robot::kHasPositionLimits[u] ? hi - lo : 2.0 * 3.14159265358979;
    const double mid = Robot::kHasPositionLimits[u] ? 0.5 * (lo + hi) : 0.0;
    tr.amplitude(j) = std::min(range * (0.06 + 0.01 * j), max_amplitude);
    tr.centre(j) = mid - tr.amplitude(j);
    tr.omega(j) = 2.0 * kPi * (0.4 + 0.1 * j);
    if (Robot::kJointTypes[u] != momenta::JointType::kRevolute) continue;
    const double sweep = tr.amplitude(j) * (1.0 - std::cos(tr.omega(j) * t_end));
    const double middle = tr.centre(j) + 0.5 * sweep;
    const double boundary = (2.0 * std::round((middle / (kPi / 4) - 1.0) / 2.0) + 1.0) * (kPi / 4);
    const double centre = boundary - 0.5 * sweep;
    const bool inside = !Robot::kHasPositionLimits[u] ||
                        (lo + 0.01 * range <= centre && centre + 2.0 * tr.amplitude(j) <= hi - 0.01 * range);
    if (inside) tr.centre(j) = centre;
  }
  return tr;
}

// The sincos quadrant of angle x (trig.h's reduction, in double): k mod 4.
int quadrant(double x) { return static_cast<int>(std::lround(x * (2.0 / 3.14159265358979323846))) & 3; }

void put_row(std::FILE* f, const Vector& v, bool as_float) {
  std::fputs("    {", f);
  for (int j = 0; j < N; ++j) {
    if (as_float) {
      std::fprintf(f, "%s%af", j ? ", " : "", static_cast<double>(static_cast<float>(v(j))));
    } else {
      std::fprintf(f, "%s%a", j ? ", " : "", v(j));
    }
  }
  std::fputs("},\n", f);
}

// One row as the raw integers of Q31.32 (the Cortex-M3 image reads them: no conversion from
// double on the target). Round to nearest (Fixed's own conversion); the values were checked
// to fit the format before the file was opened (main).
void put_row_q31(std::FILE* f, const Vector& v) {
  std::fputs("    {", f);
  for (int j = 0; j < N; ++j) {
    const momenta::Q31_32 x(v(j));
    std::fprintf(f, "%s%lldll", j ? ", " : "", static_cast<long long>(x.raw()));
  }
  std::fputs("},\n", f);
}

}  // namespace

int main(int argc, char** argv) {
  std::string out;
  long samples = 400;
  double dt = 0.001;
  long contact_sample = 200;
  long contact_body = 3;  // panda_link4 on the default robot
  Eigen::Vector3d force(0.0, 0.0, -60.0);
  bool auto_force = false;
  // Rejected samples (issue 10 item 5): sample numbers, -1 = after the contact by default
  // (kNonFiniteAfterContact, kJumpAfterContact), 0 = none.
  long reject_nonfinite = -1, reject_jump = -1;
  for (int i = 1; i < argc; ++i) {
    const char* a = argv[i];
    const bool has_value = i + 1 < argc;
    if (!has_value) fail(std::string(a) + ": missing value (usage: --out FILE [--samples N] [--dt S] "
                                          "[--contact-sample K] [--contact-body B] [--force FX,FY,FZ] "
                                          "[--reject-nonfinite K] [--reject-jump K])");
    const char* v = argv[++i];
    if (!std::strcmp(a, "--out")) out = v;
    else if (!std::strcmp(a, "--samples")) samples = parse_int(a, v);
    else if (!std::strcmp(a, "--dt")) dt = parse_double(a, v);
    else if (!std::strcmp(a, "--contact-sample")) contact_sample = parse_int(a, v);
    else if (!std::strcmp(a, "--contact-body")) contact_body = parse_int(a, v);
    else if (!std::strcmp(a, "--force") && !std::strcmp(v, "auto")) auto_force = true;
    else if (!std::strcmp(a, "--reject-nonfinite")) reject_nonfinite = parse_int(a, v);
    else if (!std::strcmp(a, "--reject-jump")) reject_jump = parse_int(a, v);
    else if (!std::strcmp(a, "--force")) {
      if (std::sscanf(v, "%lf,%lf,%lf", &force(0), &force(1), &force(2)) != 3 || !force.allFinite())
        fail(std::string("--force: expected FX,FY,FZ in N, got '") + v + "'");
    } else {
      fail(std::string("unknown option '") + a + "'");
    }
  }
  if (out.empty()) fail("--out FILE is required");
  if (samples < 2 || samples > 100000) fail("--samples: must be in 2..100000");
  if (!(dt > 0.0 && dt <= 0.1)) fail("--dt: must be in (0, 0.1] s");
  if (contact_sample < 1 || contact_sample >= samples) fail("--contact-sample: must be in 1..samples-1");
  if (contact_body < 0 || contact_body >= N) fail("--contact-body: must be a body index 0.." + std::to_string(N - 1));
  if (reject_nonfinite < 0) reject_nonfinite = contact_sample + kNonFiniteAfterContact;
  if (reject_jump < 0) reject_jump = contact_sample + kJumpAfterContact;
  // Each on its own cycle, not the initial sample (0), not the last one (the end checks read it).
  for (const long k : {reject_nonfinite, reject_jump}) {
    if (k != 0 && (k < 1 || k >= samples - 1))
      fail("--reject-nonfinite / --reject-jump: sample " + std::to_string(k) + " is not in 1.." +
           std::to_string(samples - 2) + " (0 = none; default: " + std::to_string(kNonFiniteAfterContact) + " and " +
           std::to_string(kJumpAfterContact) + " samples after the contact)");
  }
  if (reject_nonfinite != 0 && reject_nonfinite == reject_jump)
    fail("--reject-nonfinite and --reject-jump: the same sample " + std::to_string(reject_jump) + " (each on its own cycle)");

  const double t_end = static_cast<double>(samples - 1) * dt;
  const Trajectory tr = auto_force ? make_trajectory(t_end, 0.2) : make_trajectory(t_end);
  const Eigen::Vector3d contact_point(-0.04, 0.2, 0.0);  // in the contact body's frame [m]
  if (auto_force) {
    Vector qm, qdm, qddm;
    tr.at((static_cast<double>(contact_sample) - 0.5) * dt, qm, qdm, qddm);
    Robot::Jacobian<double> J;
    if (!Robot::point_jacobian(static_cast<int>(contact_body), contact_point, qm, J)) fail("point_jacobian failed");
    const Eigen::Vector3d column = J.topRows<3>().col(contact_body);
    const double threshold = 0.05 * Robot::kEffortLimit[static_cast<std::size_t>(contact_body)];
    if (!(column.norm() > 1e-3) || !(threshold > 0.0))
      fail("--force auto: the contact point does not load joint " + std::to_string(contact_body) +
           " (lever " + std::to_string(column.norm()) + " m) or its effort limit is not given: choose --contact-body");
    force = column.normalized() * (4.0 * threshold / column.norm());
  }
  std::vector<Vector> q_rows, qd_rows, tau_rows;
  double min_isolating_torque = 1e300;
  Vector last_contact_torque = Vector::Zero();  // J_K^T F over the last interval
  for (long k = 0; k < samples; ++k) {
    Vector q, qd, qdd, tau;
    tr.at(static_cast<double>(k) * dt, q, qd, qdd);
    for (int j = 0; j < N; ++j) {
      if (Robot::kHasPositionLimits[static_cast<std::size_t>(j)] &&
          (q(j) < Robot::kPositionLower[static_cast<std::size_t>(j)] || q(j) > Robot::kPositionUpper[static_cast<std::size_t>(j)]))
        fail("the trajectory leaves the limits of joint " + std::string(Robot::kJointNames[static_cast<std::size_t>(j)]) +
             " at sample " + std::to_string(k));
    }
    Vector qm, qdm, qddm;  // interval midpoint (sample 0 has no interval: at rest, t = 0)
    tr.at(k == 0 ? 0.0 : (static_cast<double>(k) - 0.5) * dt, qm, qdm, qddm);
    Robot::inverse_dynamics(qm, qdm, qddm, tau);
    if (k >= contact_sample) {
      Robot::Jacobian<double> J;
      if (!Robot::point_jacobian(static_cast<int>(contact_body), contact_point, qm, J)) fail("point_jacobian failed");
      const Vector tau_k = J.topRows<3>().transpose() * force;
      tau -= tau_k;
      last_contact_torque = tau_k;
      // Isolation needs |tau_K| on the contact body's joint well above its significance
      // threshold (5 % of the effort limit, momenta_cycle.h).
      const double threshold = 0.05 * Robot::kEffortLimit[static_cast<std::size_t>(contact_body)];
      min_isolating_torque = std::min(min_isolating_torque, std::fabs(tau_k(contact_body)) / threshold);
    }
    q_rows.push_back(q);
    qd_rows.push_back(qd);
    tau_rows.push_back(tau);
  }
  // Quadrant changes of each joint's sin/cos over the run (trig.h's k mod 4 of q), written
  // into the header for the firmware table.
  std::vector<int> crossings(static_cast<std::size_t>(N), 0);
  for (std::size_t k = 1; k < q_rows.size(); ++k)
    for (int j = 0; j < N; ++j) crossings[static_cast<std::size_t>(j)] += quadrant(q_rows[k](j)) != quadrant(q_rows[k - 1](j));
  if (min_isolating_torque < 2.0)
    fail("the contact force gives only " + std::to_string(min_isolating_torque) +
         " x the isolation threshold on joint " + std::to_string(contact_body) + ": choose another --force");

  // Tracking reference: what r - tau_K should be at the end of the script, from the
  // physics of an observer-fed momentum residual (tools/firmware/README.md, "checks";
  // compare.cpp checks the image against it). Continuous time, exact state of the
  // scripted trajectory, the image's gains (default_params at this period):
  //  observer (estimation/reduced_order_velocity_observer.h): truth M qdd + c(q,qd) + g =
  //    tau + tau_K, observer M vd = tau - c(q,v) - g + k0 M (qd - v), so e = qd - v obeys
  //    M e' = -k0 M e - (c(q,qd) - c(q,v)) + tau_K  (exact; c(q,qd) - c(q,v) =
  //    [S(q,qd) + S(q,v)] e by the Christoffel symmetry; it settles at M e ~ tau_K / k0);
  //  residual fed with v (residuals/momentum_residual.h): r = K_I [M v - int(tau +
  //    S^T(q,v) v - g + r) - p(0)]; with M v = p - M e and p' = tau + tau_K + S^T(q,qd) qd - g:
  //    r' = K_I (tau_K + dS - r) - K_I d/dt(M e),  dS = S^T(q,qd) qd - S^T(q,v) v.
  //  Written as r = sigma - K_I M e:  sigma' = -K_I sigma + K_I (tau_K + dS + K_I M e).
  // Two terms at the end T, per joint:
  //  lag  = (K_I/(s+K_I) tau_K)(T) - tau_K(T): the filter's lag on the changing tau_K
  //         (~ -tau_K'/K_I) plus what is left of the step (e^(-K_I (T - t_c)) tau_K(t_c));
  //  obs  = r(T) - (K_I/(s+K_I) tau_K)(T): the observer's error brought in through p = M v
  //         (~ -tau_K'/k0) and through S^T(q,v) v (the leak into joints beyond the contact).
  // tau_K is held over each interval as in the script (the image sees exactly that). The
  // image's remaining difference from this reference is its sampling (encoder increments,
  // held accelerations, quadrature), the same kind as before the contact (compare.cpp).
  const auto params = momenta::default_params<Robot, double>(dt);
  const double k0 = params.observer.gain_per_s;
  Vector k_i = params.residual.gain_per_s;
  Vector e = Vector::Zero(), sigma = Vector::Zero(), lagged = Vector::Zero(), tau_k_held = Vector::Zero();
  // Exponential Euler per sub-step, first order in it: on the Panda 100 and 400 sub-steps
  // differ by < 2e-5 Nm (1/2500 of compare.cpp's 0.05 Nm margin); 200 take ~0.25 s.
  constexpr int kSubsteps = 200;
  const double hs = dt / kSubsteps;
  for (long k = 1; k < samples; ++k) {
    if (k >= contact_sample) {
      Vector qm, qdm, qddm;
      tr.at((static_cast<double>(k) - 0.5) * dt, qm, qdm, qddm);
      Robot::Jacobian<double> J;
      if (!Robot::point_jacobian(static_cast<int>(contact_body), contact_point, qm, J)) fail("point_jacobian failed");
      tau_k_held = J.topRows<3>().transpose() * force;  // as in the script's interval k
    }
    for (int i = 0; i < kSubsteps; ++i) {
      Vector q, qd, qdd, v, c_true, c_obs, st_true, st_obs;
      tr.at((static_cast<double>(k - 1) + (i + 0.5) / kSubsteps) * dt, q, qd, qdd);  // sub-step midpoint
      v = qd - e;
      Robot::Matrix<double> M;
      Robot::mass_matrix(q, M);
      Robot::coriolis_torque(q, qd, c_true);
      Robot::coriolis_torque(q, v, c_obs);
      Robot::christoffel_transpose_qd(q, qd, st_true);
      Robot::christoffel_transpose_qd(q, v, st_obs);
      const Vector drive = M.ldlt().solve(tau_k_held - (c_true - c_obs));  // M^-1 (tau_K - [S + S] e)
      const double a = std::exp(-k0 * hs);
      const Vector input = tau_k_held + (st_true - st_obs) + (k_i.array() * (M * e).array()).matrix();
      for (int j = 0; j < N; ++j) {
        const double b = std::exp(-k_i(j) * hs);
        sigma(j) = b * sigma(j) + (1.0 - b) * input(j);
        lagged(j) = b * lagged(j) + (1.0 - b) * tau_k_held(j);
      }
      e = a * e + (1.0 - a) / k0 * drive;
    }
  }
  Vector q_end, qd_end, qdd_end;
  tr.at(static_cast<double>(samples - 1) * dt, q_end, qd_end, qdd_end);
  Robot::Matrix<double> M_end;
  Robot::mass_matrix(q_end, M_end);
  const Vector r_reference = sigma - (k_i.array() * (M_end * e).array()).matrix();
  const Vector lag_term = lagged - last_contact_torque;
  const Vector observer_term = r_reference - lagged;

  // Every Q31.32 table value must fit the format (|x| < 2^31): checked before anything is
  // written, so a failure leaves no file behind.
  momenta::fixed_point::clear_saturation();
  for (const auto* rows : {&q_rows, &tau_rows, &qd_rows}) {
    for (const Vector& row : *rows) {
      for (int j = 0; j < N; ++j) (void)momenta::Q31_32(row(j));
    }
  }
  (void)momenta::Q31_32(dt);
  if (momenta::fixed_point::saturation_occurred()) fail("a scripted q, qd, tau or dt does not fit Q31.32 (|x| < 2^31)");

  const std::string tmp = out + ".tmp";
  std::string why;
  std::FILE* f = momenta::firmware_tools::open_output(tmp, why);
  if (!f) fail(why);
  std::fprintf(f,
               "// Generated by momenta-firmware-inputs (tools/firmware/generate_inputs.cpp): do not edit.\n"
               "// %ld samples at dt = %g s of a smooth %s trajectory; contact force (%g, %g, %g) N on body %ld\n"
               "// (%s) at (%g, %g, %g) m from sample %ld on. kTau[k]: torque held over (t_{k-1}, t_k].\n"
               "#pragma once\n\nnamespace momenta_firmware_inputs {\n\n",
               samples, dt, Robot::kName, force(0), force(1), force(2), contact_body,
               Robot::kBodyLinkNames[static_cast<std::size_t>(contact_body)], contact_point(0), contact_point(1),
               contact_point(2), contact_sample);
  std::fprintf(f, "constexpr const char* kRobotName = \"%s\";\nconstexpr int kDof = %d;\nconstexpr int kSamples = %ld;\n",
               Robot::kName, N, samples);
  std::fprintf(f, "constexpr int kContactSample = %ld;\nconstexpr int kContactBody = %ld;\n", contact_sample, contact_body);
  {
    const long rejected[2] = {reject_nonfinite, reject_jump};
    const int kinds[2] = {0, 1};
    const int joints[2] = {std::min(kNonFiniteJoint, N - 1), std::min(kJumpJoint, N - 1)};
    int count = 0;
    std::string samples_text, kinds_text, joints_text;
    for (int i = 0; i < 2; ++i) {
      if (rejected[i] == 0) continue;
      const char* sep = count++ ? ", " : "";
      samples_text += sep + std::to_string(rejected[i]);
      kinds_text += sep + std::to_string(kinds[i]);
      joints_text += sep + std::to_string(joints[i]);
    }
    if (count == 0) samples_text = kinds_text = joints_text = "-1";
    std::fprintf(f,
                 "// Rejected samples, applied when an image loads sample kRejectedSample[i] (the tables hold the\n"
                 "// clean trajectory; platform/cortex_m/firmware/scripted_rejects.h): kind 0 = tau of joint\n"
                 "// kRejectedJoint[i] not finite (quiet NaN), kind 1 = q of that joint + kRejectedJumpRad.\n"
                 "constexpr int kRejectedCount = %d;\nconstexpr int kRejectedSample[%d] = {%s};\n"
                 "constexpr int kRejectedKind[%d] = {%s};\nconstexpr int kRejectedJoint[%d] = {%s};\n"
                 "constexpr double kRejectedJumpRad = %a;\n",
                 count, std::max(count, 1), samples_text.c_str(), std::max(count, 1), kinds_text.c_str(),
                 std::max(count, 1), joints_text.c_str(), kJumpRad);
    std::fputs("// Quadrant changes of each joint's sin/cos over the run (momenta::trig: k mod 4 of q).\n"
               "constexpr int kQuadrantCrossings[kDof] = {", f);
    for (int j = 0; j < N; ++j) std::fprintf(f, "%s%d", j ? ", " : "", crossings[static_cast<std::size_t>(j)]);
    std::fputs("};\n", f);
  }
  std::fprintf(f, "constexpr double kDt = %a;\nconstexpr float kDtFloat = %af;\n", dt,
               static_cast<double>(static_cast<float>(dt)));
  std::fprintf(f, "// dt and the kQ31 tables: raw Q31.32 integers (value = raw * 2^-32), round to nearest.\n"
               "constexpr long long kDtQ31 = %lldll;\n\n", static_cast<long long>(momenta::Q31_32(dt).raw()));
  // The contact torque of the last interval as IEEE-754 bits: the image prints them (X
  // record) without any floating-point operation, for the comparer's scenario check.
  std::fputs("// tau_K = J_K^T F over the last interval [Nm], as the bits of doubles.\n"
             "constexpr unsigned long long kContactTorqueEndBits[kDof] = {", f);
  for (int j = 0; j < N; ++j) {
    unsigned long long bits;
    std::memcpy(&bits, &last_contact_torque(j), sizeof bits);
    std::fprintf(f, "%s0x%016llxull", j ? ", " : "", bits);
  }
  std::fputs("};\n\n", f);
  std::fprintf(f,
               "// Tracking reference at the last sample (generate_inputs.cpp: continuous-time observer\n"
               "// error and v-fed residual on the exact trajectory; k0 = %g/s, K_I as below) [Nm]:\n"
               "// kTrackingLag = filtered tau_K - tau_K, kTrackingObserver = r - filtered tau_K.\n",
               k0);
  const Vector* terms[2] = {&lag_term, &observer_term};
  const char* term_names[2] = {"kTrackingLag", "kTrackingObserver"};
  for (int t = 0; t < 2; ++t) {
    std::fprintf(f, "constexpr double %s[kDof] = {", term_names[t]);
    for (int j = 0; j < N; ++j) std::fprintf(f, "%s%a", j ? ", " : "", (*terms[t])(j));
    std::fputs("};\n", f);
  }
  std::fprintf(f, "constexpr double kTrackingObserverGain = %a;\nconstexpr double kTrackingResidualGain[kDof] = {", k0);
  for (int j = 0; j < N; ++j) std::fprintf(f, "%s%a", j ? ", " : "", k_i(j));
  std::fputs("};\n\n", f);
  // The image's detector thresholds (default_params, cruising; the isolator's significance
  // is the contact threshold): the comparer lists decisions that differ between a fixed-point
  // and the double run only where |r| lies within the error budget of one of them.
  {
    const auto fw_params = momenta::default_params<Robot, double>(dt);
    const Vector* thr[2] = {&fw_params.detector.cruising.contact, &fw_params.detector.cruising.collision};
    const char* thr_names[2] = {"kContactThreshold", "kCollisionThreshold"};
    for (int t = 0; t < 2; ++t) {
      std::fprintf(f, "constexpr double %s[kDof] = {", thr_names[t]);
      for (int j = 0; j < N; ++j) std::fprintf(f, "%s%a", j ? ", " : "", (*thr[t])(j));
      std::fputs("};  // [Nm]\n", f);
    }
    std::fputs("\n", f);
  }
  // kQd: the exact joint velocity at t_k, for the velocity-given image (the pipeline's
  // step_with_velocity; tools/firmware/README.md "Velocity given").
  const char* names[6] = {"kQ", "kTau", "kQd", "kQFloat", "kTauFloat", "kQdFloat"};
  for (int table = 0; table < 6; ++table) {
    const bool as_float = table >= 3;
    std::fprintf(f, "constexpr %s %s[kSamples][kDof] = {\n", as_float ? "float" : "double", names[table]);
    const auto& rows = table % 3 == 0 ? q_rows : table % 3 == 1 ? tau_rows : qd_rows;
    for (const Vector& row : rows) put_row(f, row, as_float);
    std::fputs("};\n\n", f);
  }
  const char* q31_names[3] = {"kQQ31", "kTauQ31", "kQdQ31"};
  for (int table = 0; table < 3; ++table) {
    std::fprintf(f, "constexpr long long %s[kSamples][kDof] = {\n", q31_names[table]);
    const auto& rows = table == 0 ? q_rows : table == 1 ? tau_rows : qd_rows;
    for (const Vector& row : rows) put_row_q31(f, row);
    std::fputs("};\n\n", f);
  }
  std::fputs("}  // namespace momenta_firmware_inputs\n", f);
  if (!momenta::firmware_tools::commit_output(f, tmp, out, why)) fail(why);
  return 0;
}
