// momenta-firmware-compare: checks a firmware run against the host reference run of the
// same source on the same inputs (tools/firmware/README.md).
//
//   momenta-firmware-compare --reference HOST.txt --target TARGET.txt
//                            (--exact | --r-tol NM --v-tol RAD_S) [--velocity-given]
//
// Both files: the records of platform/cortex_m/firmware/firmware_main.cpp. Checks:
//  1. each file on its own (the physics of the scripted scenario, independent of the
//     other run): every stage kOk in every cycle except the scripted rejected samples the run
//     applied (R records, platform/cortex_m/firmware/scripted_rejects.h), which must be
//     rejected by the gating stage with the kind's fault bit, come after the first detection,
//     and hold the residual (bit for bit), the level, the contact mask and the isolated body
//     of the cycle before; no detection before the contact sample,
//     detection within kMaxDetectionDelay samples after it, the isolated body at the end
//     of the run = the body the force acts on (seed: "Momentum-based isolation"), |r| small
//     before the contact and r close to the generator's tau_K = J_K^T F (X record) at the end,
//     per joint within 0.05 Nm of the tracking reference below (the inputs header's);
//  2. target against reference:
//     --exact   every cycle record identical (statuses, faults, decisions, and every
//               residual and velocity bit for bit);
//     --r-tol / --v-tol  (a float target against the double reference) every residual
//               within NM and velocity within RAD_S, and the decisions (level, severity,
//               isolated body, contact mask) compared: each differing cycle is listed.
//     --bounds FILE  (the Cortex-M3 Q31.32 target against the double reference) per cycle and
//               joint |dr| <= E_r and |dv| <= E_v, the stated worst-case error of the Q31.32
//               cycle from momenta-firmware-budget (fixed_point_budget.cpp: a running error
//               analysis along the double run), and every cycle whose decisions differ must
//               have some joint with |r| within E_r of its contact or collision threshold
//               (listed; else the check fails).
// --velocity-given: the runs are of an image fed the scripted exact velocity instead of the
// observer's (e = 0): the tracking reference is then its lag term alone.
// Prints what it measured; exit 0 on success, 1 on a failed check, 2 on unreadable input
// (file, line and reason named) or a run of other inputs than the ones it was built with.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

constexpr int kMaxDetectionDelay = 50;  // samples (50 ms at 1 kHz)
// Residual before the contact: the model is exact, so only discretisation and the
// observer's lag remain (measured 3.8e-3 Nm); bound 0.05 Nm, 1/12 of the smallest contact
// threshold (0.6 Nm). A 2 % velocity error gives 0.21 Nm.
constexpr double kMaxResidualWithoutContact = 0.05;  // Nm
// At the end: r - tau_K (tau_K = J_K^T F of the last interval) per joint j within
// kMaxResidualWithoutContact of the predicted  lag_j + obs_j,  the inputs header's tracking
// reference (generate_inputs.cpp, where the derivation is): lag = the first-order filter
// K_I/(s+K_I) on the changing tau_K (~ -tau_K'/K_I, plus e^(-K_I 200 ms) of the step), obs
// = the observer's error under contact (M e ~ tau_K / k0) entering through p = M v and
// S^T(q,v) v (the leak into joints beyond the contact), both from a continuous-time
// reference on the exact scripted state with the image's gains (seed: "Monitoring
// collisions"; estimation/reduced_order_velocity_observer.h). Hence also |r - tau_K| <=
// |lag| + |obs| + that margin. The margin: what the reference leaves out is the image's
// sampling (encoder increments, held accelerations, quadrature), the kind of error bounded
// before the contact by the same 0.05 Nm. (Before: 10 % of max |tau_K|, a figure measured
// on the Panda's own output.)
#include "momenta_firmware_inputs.h"
#include "scripted_rejects.h"

namespace inputs = momenta_firmware_inputs;

struct Record {
  int sample = 0;
  int status[4] = {0, 0, 0, 0};
  std::string faults, mask;
  int level = 0, severity = 0, body = -1;
  std::vector<std::string> r_bits, v_bits;
  std::vector<double> r, v;
  std::string line;
};

struct Run {
  std::string path, robot, scalar;
  int dof = 0, samples = 0, contact_sample = 0, contact_body = -1;
  std::vector<Record> records;
  bool has_end = false;
  int end_failed = -1;
  std::vector<double> contact_torque_end;  // X record: the generator's tau_K, last interval
  std::vector<int> rejected;               // R records: the scripted rejected samples applied
};

[[noreturn]] void unreadable(const std::string& path, int line, const std::string& why) {
  std::fprintf(stderr, "momenta-firmware-compare: %s:%d: %s\n", path.c_str(), line, why.c_str());
  std::exit(2);
}

// One scalar of a C record: IEEE-754 bits (double: 16 digits, float: 8) or, for q31_32, the
// raw two's complement integer of Q31.32 (16 digits; value = raw * 2^-32, exact in double
// only up to 2^53 raw, i.e. |x| < 2^21: the residuals and velocities are far below).
double decode(const std::string& hex, const std::string& scalar, const std::string& path, int line) {
  const bool wide = scalar != "float";
  if (hex.size() != (wide ? 16u : 8u) || hex.find_first_not_of("0123456789abcdef") != std::string::npos)
    unreadable(path, line, "'" + hex + "' is not a " + (wide ? "16" : "8") + "-digit " +
                               (scalar == "q31_32" ? "Q31.32 raw integer" : "IEEE-754 bit pattern"));
  const unsigned long long bits = std::strtoull(hex.c_str(), nullptr, 16);
  if (scalar == "q31_32") {
    std::int64_t raw;
    const std::uint64_t b = bits;
    std::memcpy(&raw, &b, sizeof raw);
    return std::ldexp(static_cast<double>(raw), -32);
  }
  if (wide) {
    double d;
    const std::uint64_t b = bits;
    std::memcpy(&d, &b, sizeof d);
    return d;
  }
  float f;
  const std::uint32_t b = static_cast<std::uint32_t>(bits);
  std::memcpy(&f, &b, sizeof f);
  return static_cast<double>(f);
}

Run read_run(const std::string& path) {
  std::ifstream in(path);
  if (!in) unreadable(path, 0, "cannot open");
  Run run;
  run.path = path;
  std::string text;
  int n = 0;
  while (std::getline(in, text)) {
    ++n;
    if (text.empty()) continue;
    std::istringstream s(text);
    std::string tag;
    s >> tag;
    if (tag == "M") {
      if (!(s >> run.robot >> run.scalar >> run.dof >> run.samples >> run.contact_sample >> run.contact_body))
        unreadable(path, n, "malformed M record: " + text);
      if (run.scalar != "double" && run.scalar != "float" && run.scalar != "q31_32") unreadable(path, n, "unknown scalar '" + run.scalar + "'");
    } else if (tag == "C") {
      if (run.dof <= 0) unreadable(path, n, "C record before the M record");
      Record r;
      r.line = text;
      std::string word;
      if (!(s >> r.sample >> r.status[0] >> r.status[1] >> r.status[2] >> r.status[3] >> r.faults >> r.level >>
            r.severity >> r.body >> r.mask >> word) || word != "r")
        unreadable(path, n, "malformed C record: " + text);
      for (int j = 0; j < run.dof; ++j) {
        if (!(s >> word)) unreadable(path, n, "C record: too few residuals");
        r.r_bits.push_back(word);
        r.r.push_back(decode(word, run.scalar, path, n));
      }
      if (!(s >> word) || word != "v") unreadable(path, n, "C record: no 'v' after the residuals");
      for (int j = 0; j < run.dof; ++j) {
        if (!(s >> word)) unreadable(path, n, "C record: too few velocities");
        r.v_bits.push_back(word);
        r.v.push_back(decode(word, run.scalar, path, n));
      }
      if (s >> word) unreadable(path, n, "C record: trailing '" + word + "'");
      run.records.push_back(r);
    } else if (tag == "X") {
      std::string word;
      while (s >> word) run.contact_torque_end.push_back(decode(word, "double", path, n));
      if (static_cast<int>(run.contact_torque_end.size()) != run.dof)
        unreadable(path, n, "X record: expected " + std::to_string(run.dof) + " contact torques");
    } else if (tag == "R") {
      int sample = 0, kind = 0, joint = 0;
      if (!(s >> sample >> kind >> joint)) unreadable(path, n, "malformed R record: " + text);
      const int i = momenta::firmware::scripted_reject(sample);
      if (i < 0 || inputs::kRejectedKind[i] != kind || inputs::kRejectedJoint[i] != joint)
        unreadable(path, n, "R record: not a scripted rejected sample of this comparer's inputs: " + text);
      run.rejected.push_back(sample);
    } else if (tag == "T" || tag == "S") {
      continue;  // target ticks and stack peak: not part of the comparison
    } else if (tag == "E") {
      int cycles = 0;
      if (!(s >> cycles >> run.end_failed)) unreadable(path, n, "malformed E record: " + text);
      run.has_end = true;
    } else {
      unreadable(path, n, "unexpected output (the run failed?): " + text);
    }
  }
  if (run.dof <= 0) unreadable(path, n, "no M record (empty or truncated output)");
  if (!run.has_end) unreadable(path, n, "no E record: the run did not finish");
  if (run.contact_torque_end.empty()) unreadable(path, n, "no X record (the generator's contact torque)");
  // The tracking reference belongs to the inputs this comparer was built with: the run must
  // be of the same scenario (M record) and carry the same tau_K (X record, bit for bit).
  if (run.robot != inputs::kRobotName || run.dof != inputs::kDof || run.samples != inputs::kSamples ||
      run.contact_sample != inputs::kContactSample || run.contact_body != inputs::kContactBody)
    unreadable(path, 0, std::string("M record is not the scenario of this comparer's inputs (") + inputs::kRobotName +
                            ", " + std::to_string(inputs::kDof) + " joints, " + std::to_string(inputs::kSamples) +
                            " samples, contact at " + std::to_string(inputs::kContactSample) + " on body " +
                            std::to_string(inputs::kContactBody) + "): built for another robot or script");
  for (int j = 0; j < run.dof; ++j) {
    double d;
    std::memcpy(&d, &inputs::kContactTorqueEndBits[j], sizeof d);
    if (std::memcmp(&d, &run.contact_torque_end[static_cast<std::size_t>(j)], sizeof d) != 0)
      unreadable(path, 0, "X record: tau_K of joint " + std::to_string(j) + " is not this comparer's inputs'");
  }
  if (static_cast<int>(run.records.size()) != run.samples - 1)
    unreadable(path, n, "expected " + std::to_string(run.samples - 1) + " cycle records, found " +
                            std::to_string(run.records.size()));
  return run;
}

// Check 1 (header comment). Returns the number of failed checks.
int check_scenario(const Run& run, bool velocity_given) {
  int failures = 0;
  auto fail = [&](const std::string& why) {
    std::printf("  FAIL %s: %s\n", run.path.c_str(), why.c_str());
    ++failures;
  };
  int first_detection = -1;
  const bool applied = !run.rejected.empty();
  if (applied && static_cast<int>(run.rejected.size()) != inputs::kRejectedCount)
    fail(std::to_string(run.rejected.size()) + " of the inputs' " + std::to_string(inputs::kRejectedCount) +
         " scripted rejected samples applied");
  for (std::size_t c = 0; c < run.records.size(); ++c) {
    const Record& r = run.records[c];
    const auto st = [&](int i) { return static_cast<momenta::Status>(r.status[i]); };
    const std::uint32_t faults = static_cast<std::uint32_t>(std::strtoul(r.faults.c_str(), nullptr, 16));
    if (!momenta::firmware::as_scripted(r.sample, applied, velocity_given, st(0), st(1), st(2), st(3), faults)) {
      fail("cycle " + std::to_string(r.sample) + ": statuses " + std::to_string(r.status[0]) + " " +
           std::to_string(r.status[1]) + " " + std::to_string(r.status[2]) + " " + std::to_string(r.status[3]) +
           ", faults " + r.faults +
           (applied && momenta::firmware::scripted_reject(r.sample) >= 0 ? " (a scripted rejected sample: must be rejected)"
                                                                          : ""));
    }
    if (applied && momenta::firmware::scripted_reject(r.sample) >= 0) {
      // Rejected: nothing decided on it, the residual and the decisions of the cycle before held.
      const Record* before = c > 0 ? &run.records[c - 1] : nullptr;
      if (before == nullptr || r.r_bits != before->r_bits || r.level != before->level || r.mask != before->mask ||
          r.body != before->body)
        fail("cycle " + std::to_string(r.sample) + " (scripted rejected sample): residual, level, contact mask or "
             "isolated body not held from the cycle before");
      if (first_detection < 0)
        fail("cycle " + std::to_string(r.sample) + " (scripted rejected sample) comes before the first detection");
    }
    if (r.level != 0 && first_detection < 0) first_detection = r.sample;
  }
  if (applied) {
    std::printf("  %s: rejected as scripted: %zu cycles,", run.path.c_str(), run.rejected.size());
    for (int k : run.rejected)
      std::printf(" %d (%s)", k, inputs::kRejectedKind[momenta::firmware::scripted_reject(k)] == 0 ? "non-finite tau" : "position jump");
    std::printf(", each after the first detection, residual and decisions held\n");
  }
  if (run.end_failed != 0) fail("E record: " + std::to_string(run.end_failed) + " failed cycles");
  if (first_detection >= 0 && first_detection < run.contact_sample)
    fail("false alarm at cycle " + std::to_string(first_detection) + " (contact from " +
         std::to_string(run.contact_sample) + ")");
  if (first_detection < 0) fail("the contact was never detected");
  if (first_detection > run.contact_sample + kMaxDetectionDelay)
    fail("detected at cycle " + std::to_string(first_detection) + ", more than " +
         std::to_string(kMaxDetectionDelay) + " after the contact");
  const Record& last = run.records.back();
  if (last.body != run.contact_body)
    fail("isolated body " + std::to_string(last.body) + " at the end, the force acts on body " +
         std::to_string(run.contact_body));
  // Residual vs the generator's contact torque (an independent reference: r ~ tau_K
  // filtered by K_I/(s + K_I); seed: "Monitoring collisions").
  double pre_contact = 0.0;
  for (const Record& r : run.records)
    if (r.sample < run.contact_sample)
      for (double x : r.r) pre_contact = std::max(pre_contact, std::fabs(x));
  if (!(pre_contact <= kMaxResidualWithoutContact))
    fail("residual " + std::to_string(pre_contact) + " Nm before the contact (bound " +
         std::to_string(kMaxResidualWithoutContact) + " Nm)");
  double worst = 0.0;
  int worst_joint = 0;
  for (int j = 0; j < run.dof; ++j) {
    const std::size_t u = static_cast<std::size_t>(j);
    const double err = last.r[u] - run.contact_torque_end[u];
    const double observer = velocity_given ? 0.0 : inputs::kTrackingObserver[j];
    const double predicted = inputs::kTrackingLag[j] + observer;
    const double off = std::fabs(err - predicted);
    if (!(off <= kMaxResidualWithoutContact))
      fail("joint " + std::to_string(j) + ": r - tau_K at the end " + std::to_string(err) + " Nm, predicted " +
           std::to_string(predicted) + " (lag " + std::to_string(inputs::kTrackingLag[j]) + ", observer " +
           std::to_string(observer) + "), off by " + std::to_string(off) + " > " +
           std::to_string(kMaxResidualWithoutContact) + " Nm");
    if (!(off <= worst)) { worst = off; worst_joint = j; }
  }
  std::printf("  %s: max |r| before the contact %.3g Nm (bound %.3g); at the end (K_I %g/s, k0 %g/s), per joint "
              "r - tau_K vs the reference lag + observer = predicted (bound: predicted +- %.3g):\n",
              run.path.c_str(), pre_contact, kMaxResidualWithoutContact, inputs::kTrackingResidualGain[0],
              inputs::kTrackingObserverGain, kMaxResidualWithoutContact);
  for (int j = 0; j < run.dof; ++j) {
    const std::size_t u = static_cast<std::size_t>(j);
    const double observer = velocity_given ? 0.0 : inputs::kTrackingObserver[j];
    const double err = last.r[u] - run.contact_torque_end[u];
    std::printf("    joint %d: tau_K %9.4f  r - tau_K %8.4f  lag %8.4f + observer %8.4f = %8.4f  off %.2g\n", j,
                run.contact_torque_end[u], err, inputs::kTrackingLag[j], observer, inputs::kTrackingLag[j] + observer,
                std::fabs(err - inputs::kTrackingLag[j] - observer));
  }
  std::printf("  %s: worst joint %d, off the prediction by %.3g Nm (bound %.3g)\n", run.path.c_str(), worst_joint, worst,
              kMaxResidualWithoutContact);
  int max_level = 0;
  for (const Record& r : run.records) max_level = std::max(max_level, r.level);
  std::printf("  %s (%s): contact at cycle %d, detected at cycle %d (delay %d), max level %d, isolated body %d\n",
              run.path.c_str(), run.scalar.c_str(), run.contact_sample, first_detection,
              first_detection - run.contact_sample, max_level, last.body);
  return failures;
}

}  // namespace

int main(int argc, char** argv) {
  std::string reference_path, target_path;
  bool exact = false, velocity_given = false;
  double r_tol = -1.0, v_tol = -1.0;
  std::string bounds_path;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) unreadable("(command line)", 0, a + ": missing value");
      return argv[++i];
    };
    if (a == "--reference") reference_path = value();
    else if (a == "--target") target_path = value();
    else if (a == "--exact") exact = true;
    else if (a == "--velocity-given") velocity_given = true;
    else if (a == "--r-tol") r_tol = std::atof(value().c_str());
    else if (a == "--bounds") bounds_path = value();
    else if (a == "--v-tol") v_tol = std::atof(value().c_str());
    else unreadable("(command line)", 0, "unknown option '" + a + "'");
  }
  // --bounds: per cycle "B k E_r,0..E_r,N-1 E_v,0..E_v,N-1" (momenta-firmware-budget)
  std::vector<std::vector<double>> bound_r, bound_v;  // index: cycle k
  if (!bounds_path.empty()) {
    std::ifstream in(bounds_path);
    if (!in) unreadable(bounds_path, 0, "cannot open");
    std::string text;
    int line = 0;
    while (std::getline(in, text)) {
      ++line;
      std::istringstream ls(text);
      std::string tag;
      int k = -1;
      if (!(ls >> tag >> k) || tag != "B" || k != static_cast<int>(bound_r.size()) + 1)
        unreadable(bounds_path, line, "expected 'B " + std::to_string(bound_r.size() + 1) + " ...'");
      std::vector<double> vals;
      double x;
      while (ls >> x) {
        if (!(x >= 0.0) || !std::isfinite(x)) unreadable(bounds_path, line, "a bound is negative or not finite");
        vals.push_back(x);
      }
      if (vals.size() != 2u * static_cast<std::size_t>(inputs::kDof)) unreadable(bounds_path, line, "expected 2 x dof bounds");
      bound_r.emplace_back(vals.begin(), vals.begin() + inputs::kDof);
      bound_v.emplace_back(vals.begin() + inputs::kDof, vals.end());
    }
    if (static_cast<int>(bound_r.size()) != inputs::kSamples - 1)
      unreadable(bounds_path, line, "bounds for " + std::to_string(bound_r.size()) + " cycles, the run has " + std::to_string(inputs::kSamples - 1));
    r_tol = v_tol = 1.0;  // per cycle below
  }
  const bool per_cycle = !bound_r.empty();
  if (reference_path.empty() || target_path.empty() || (!exact && (r_tol <= 0.0 || v_tol <= 0.0)))
    unreadable("(command line)", 0,
               "usage: --reference HOST.txt --target TARGET.txt (--exact | --r-tol NM --v-tol RAD_S | --bounds FILE) [--velocity-given]");
  const Run ref = read_run(reference_path);
  const Run tgt = read_run(target_path);
  if (ref.robot != tgt.robot || ref.dof != tgt.dof || ref.samples != tgt.samples ||
      ref.contact_sample != tgt.contact_sample || ref.contact_body != tgt.contact_body) {
    std::printf("FAIL: the two runs are of different scenarios (M records differ)\n");
    return 1;
  }
  if (exact && ref.scalar != tgt.scalar) {
    std::printf("FAIL: --exact needs the same scalar (reference %s, target %s)\n", ref.scalar.c_str(), tgt.scalar.c_str());
    return 1;
  }
  int failures = check_scenario(ref, velocity_given) + check_scenario(tgt, velocity_given);

  double max_dr = 0.0, max_dv = 0.0, max_r = 0.0;
  int max_dr_sample = -1, max_dv_sample = -1, differing = 0, decision_differences = 0, unexplained = 0, outside = 0;
  double max_bound_r = 0.0, max_bound_v = 0.0, worst_ratio_r = 0.0, worst_ratio_v = 0.0;
  for (std::size_t k = 0; k < ref.records.size(); ++k) {
    const Record& a = ref.records[k];
    const Record& b = tgt.records[k];
    if (exact) {
      if (a.line != b.line) {
        if (differing < 5) std::printf("  differs at cycle %d:\n    host   %s\n    target %s\n", a.sample, a.line.c_str(), b.line.c_str());
        ++differing;
      }
      continue;
    }
    for (int j = 0; j < ref.dof; ++j) {
      const double dr = std::fabs(a.r[static_cast<std::size_t>(j)] - b.r[static_cast<std::size_t>(j)]);
      const double dv = std::fabs(a.v[static_cast<std::size_t>(j)] - b.v[static_cast<std::size_t>(j)]);
      max_r = std::max(max_r, std::fabs(a.r[static_cast<std::size_t>(j)]));
      if (!(dr <= max_dr)) { max_dr = dr; max_dr_sample = a.sample; }
      if (!(dv <= max_dv)) { max_dv = dv; max_dv_sample = a.sample; }
      if (per_cycle) {
        const std::size_t c = static_cast<std::size_t>(a.sample - 1);
        const double er = bound_r[c][static_cast<std::size_t>(j)], ev = bound_v[c][static_cast<std::size_t>(j)];
        max_bound_r = std::max(max_bound_r, er);
        max_bound_v = std::max(max_bound_v, ev);
        worst_ratio_r = std::max(worst_ratio_r, dr / er);
        worst_ratio_v = std::max(worst_ratio_v, dv / ev);
        if (!(dr <= er) || !(dv <= ev)) {
          if (outside < 10)
            std::printf("  cycle %d joint %d: |dr| %.3g Nm (bound %.3g), |dv| %.3g rad/s (bound %.3g): OUTSIDE the error budget\n",
                        a.sample, j, dr, er, dv, ev);
          ++outside;
        }
      }
    }
    if (a.level != b.level || a.severity != b.severity || a.body != b.body || a.mask != b.mask) {
      // near a threshold: some joint's |r| within r_tol of its contact or collision threshold
      bool near = false;
      for (int j = 0; j < ref.dof && j < inputs::kDof; ++j) {
        const double m = std::fabs(a.r[static_cast<std::size_t>(j)]);
        const double tol = per_cycle ? bound_r[static_cast<std::size_t>(a.sample - 1)][static_cast<std::size_t>(j)] : r_tol;
        near = near || std::fabs(m - inputs::kContactThreshold[j]) <= tol ||
               std::fabs(m - inputs::kCollisionThreshold[j]) <= tol;
      }
      if (decision_differences < 10 || per_cycle)
        std::printf("  decisions differ at cycle %d: level %d/%d severity %d/%d body %d/%d mask %s/%s (host/target)%s\n",
                    a.sample, a.level, b.level, a.severity, b.severity, a.body, b.body, a.mask.c_str(), b.mask.c_str(),
                    near ? ", |r| within the tolerance of a threshold" : ", NOT near a threshold");
      ++decision_differences;
      if (!near) ++unexplained;
    }
  }
  if (exact) {
    std::printf("  exact comparison: %zu cycle records, %d differ\n", ref.records.size(), differing);
    if (differing) ++failures;
  } else {
    if (per_cycle) {
      std::printf("  error-budget comparison (%s target vs %s reference): max |dr| = %.3g Nm (cycle %d; stated bound up to %.3g, "
                  "worst |dr|/bound %.3g), max |dv| = %.3g rad/s (cycle %d; stated bound up to %.3g, worst |dv|/bound %.3g), "
                  "%d cycle-joints outside the budget, %d cycles with different decisions\n",
                  tgt.scalar.c_str(), ref.scalar.c_str(), max_dr, max_dr_sample, max_bound_r, worst_ratio_r, max_dv,
                  max_dv_sample, max_bound_v, worst_ratio_v, outside, decision_differences);
      if (outside > 0) ++failures;
    } else {
      std::printf("  bounded comparison (%s target vs %s reference): max |dr| = %.3g Nm (cycle %d; bound %.3g, max |r| %.3g), "
                  "max |dv| = %.3g rad/s (cycle %d; bound %.3g), %d cycles with different decisions\n",
                  tgt.scalar.c_str(), ref.scalar.c_str(), max_dr, max_dr_sample, r_tol, max_r, max_dv, max_dv_sample, v_tol,
                  decision_differences);
      if (!(max_dr <= r_tol) || !(max_dv <= v_tol)) ++failures;
    }
    if (per_cycle && unexplained > 0) {
      std::printf("  %d cycles decide differently without |r| near a threshold\n", unexplained);
      ++failures;
    }
  }
  std::printf("%s\n", failures == 0 ? "PASS" : "FAIL");
  return failures == 0 ? 0 : 1;
}
