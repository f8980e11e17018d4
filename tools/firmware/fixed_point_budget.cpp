// momenta-firmware-budget: the worst-case error of the Q31.32 firmware cycle (the Cortex-M3
// image) against the double run, per cycle and joint, by a running error analysis along the
// double run's own trajectory (tools/firmware/README.md "Cortex-M3").
//
//   momenta-firmware-budget --urdf F --root A --tip B [--config C] [--lock J=V ...]
//                           --reference HOST_DOUBLE.txt --out BOUNDS.txt
//
// The model part is the generator's own expression graph, rebuilt here from the URDF exactly
// as codegen builds cycle_terms (same algorithms, same order: hash-consing gives the same
// nodes), followed by the triangular solve of forward_dynamics_from_terms. Per cycle k, at
// the double run's state (q_k, v_k, tau_k+1) with q and tau quantised (0.5 LSB, u = 2^-32),
// error_bounds() (codegen/src/fixed_point_bounds.h: 0.5 LSB per multiply / division, the
// operand errors propagated, 4 LSB per sin/cos; divisors through the SPD facts) gives the
// rounding injected into p, w = S^T qd - g and the acceleration a. The stages (core/:
// reduced_order_velocity_observer.h, momentum_residual.h), per joint:
//   observer  v_k = alpha v_k-1 + c_dq (q_k - q_k-1) + c_acc a_k-1
//   residual  r_k = a_r r_k-1 + c_r (p_k - p_k-1 - T tau_k - (T/2)(w_k + w_k-1))
// The Q31.32 run's velocity error dv obeys, to first order, dv_k = J_k dv_k-1 + eta_k with
// J_k = alpha I + c_acc da/dqd (central differences of the graph in double at the double
// state) and |eta_k| <= |d alpha| |v| + c_dq u + |d c_dq| |dq| + c_acc rho_a + |d c_acc| |a| +
// 3 (0.5u); so dv_k = sum_i A_k,i eta_i with A_k,i = J_k ... J_i+1, and |dv_k| <= sum_i
// |A_k,i| |eta_i| (the absolute value taken after the products: the observer's contraction
// is kept, which a per-step absolute bound loses: it diverges). The residual's error is
// linear in the dv_i as well (p = M qd: dp = M dv; dw = dS^Tqd/dqd dv), through R_k,i, plus
// the roundings of p, w, tau and of the residual's own arithmetic filtered by a_r:
//   E_r,k = sum_i |R_k,i| |eta_i| + [a_r E + |d a_r| |r| + c_r E_inc + |d c_r| |inc| + 2 (0.5u)]
//   E_inc = rho_p,k + rho_p,k-1 + T (0.5u) + |dT| |tau| + (T/2)(rho_w,k + rho_w,k-1) + (|dT|/2 + 0.5u) |w_k + w_k-1| + 3 (0.5u)
// Coefficient deviations: T rounded to Q31.32 (|dT| <= 0.5u), k T (+ 0.5u), exp in Q31.32 within
// 2 LSB + 1e-8 e^x (what tests/core/fixed_point asserts), (1 - alpha)/T, (1 - alpha)/k, 1/T and
// (1 - a)(1/T) 0.5u each; |a|, |inc|, |r|, |v| from the double run (its own recursions).
// Both runs start from the same sample at rest (v_0 = 0, r_0 = 0 exactly). The double run's
// own rounding is covered by a 1e-12 relative term. Limits: first order in dv (the
// remainder is O(|dv|^2 |d2a/dqd2|), ~1e-12 here, not bounded); the Jacobians are central
// differences in double (step 1e-5 rad/s), not enclosures.
// Output: one line per cycle "B <k> Er_0..Er_N-1 Ev_0..Ev_N-1" (decimal), read by
// momenta-firmware-compare --bounds. Exit 2 on unreadable input (named), nothing written.
#include "chain.h"
#include "dynamics_algorithms.h"
#include "fixed_point_bounds.h"
#include "robot_config.h"
#include "symbolic.h"

#include "momenta_firmware_inputs.h"
#include "output_file.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Dense>

namespace cg = momenta::codegen;
namespace sym = momenta::codegen::sym;
namespace inputs = momenta_firmware_inputs;

namespace {

constexpr double kU = 1.0 / 4294967296.0;  // Q31.32 LSB
constexpr double kHalf = 0.5 * kU;

[[noreturn]] void fail(const std::string& why) {
  std::fprintf(stderr, "momenta-firmware-budget: error: %s\n", why.c_str());
  std::exit(2);
}

int joint_of(const std::string& name, const std::string& base) {
  if (name.compare(0, base.size() + 1, base + "(") != 0) return -1;
  return std::stoi(name.substr(base.size() + 1));
}

// The double run's C records: v (qd_hat) and r per cycle, decoded from their IEEE bits.
struct Reference {
  std::vector<std::vector<double>> v, r;  // index = cycle k (1..), [0] = sample 0 (zeros)
};

double bits_to_double(const std::string& hex, const std::string& path, int line) {
  if (hex.size() != 16 || hex.find_first_not_of("0123456789abcdef") != std::string::npos)
    fail(path + ":" + std::to_string(line) + ": '" + hex + "' is not a 16-digit IEEE-754 double");
  const std::uint64_t b = std::strtoull(hex.c_str(), nullptr, 16);
  double d;
  std::memcpy(&d, &b, sizeof d);
  return d;
}

Reference read_reference(const std::string& path, int dof) {
  std::ifstream in(path);
  if (!in) fail(path + ": cannot open");
  Reference ref;
  ref.v.push_back(std::vector<double>(static_cast<std::size_t>(dof), 0.0));
  ref.r.push_back(std::vector<double>(static_cast<std::size_t>(dof), 0.0));
  std::string text;
  int n = 0;
  bool double_run = false;
  while (std::getline(in, text)) {
    ++n;
    std::istringstream s(text);
    std::string tag;
    s >> tag;
    if (tag == "M") {
      std::string robot, scalar;
      s >> robot >> scalar;
      if (scalar != "double") fail(path + ":" + std::to_string(n) + ": the reference must be the double run (got '" + scalar + "')");
      double_run = true;
    }
    if (tag != "C") continue;
    int k = 0;
    s >> k;
    if (k != static_cast<int>(ref.v.size())) fail(path + ":" + std::to_string(n) + ": cycle " + std::to_string(k) + " out of order");
    std::string word;
    while (s >> word && word != "r") {}
    std::vector<double> r, v;
    for (int j = 0; j < dof && s >> word; ++j) r.push_back(bits_to_double(word, path, n));
    s >> word;
    if (word != "v") fail(path + ":" + std::to_string(n) + ": no 'v' field");
    for (int j = 0; j < dof && s >> word; ++j) v.push_back(bits_to_double(word, path, n));
    if (static_cast<int>(r.size()) != dof || static_cast<int>(v.size()) != dof)
      fail(path + ":" + std::to_string(n) + ": expected " + std::to_string(dof) + " values of r and of v");
    ref.r.push_back(r);
    ref.v.push_back(v);
  }
  if (!double_run) fail(path + ": no M record");
  if (static_cast<int>(ref.v.size()) != inputs::kSamples) fail(path + ": " + std::to_string(ref.v.size() - 1) + " cycles, the inputs have " + std::to_string(inputs::kSamples - 1));
  return ref;
}

// exp(x) in Q31.32 against the exact value: 2 LSB + 1e-8 e^x (tests/core/fixed_point).
double exp_error(double x) { return 2.0 * kU + 1e-8 * std::exp(x); }

}  // namespace

int main(int argc, char** argv) {
  cg::ChainRequest req;
  std::string config_path, reference_path, out_path;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) fail(a + ": missing value");
    const std::string v = argv[++i];
    if (a == "--urdf") req.urdf_path = v;
    else if (a == "--root") req.root_link = v;
    else if (a == "--tip") req.tip_link = v;
    else if (a == "--config") config_path = v;
    else if (a == "--lock") {  // JOINT=VALUE, as momenta-codegen --lock
      const auto eq = v.find('=');
      char* end = nullptr;
      const double x = eq == std::string::npos ? 0.0 : std::strtod(v.c_str() + eq + 1, &end);
      if (eq == std::string::npos || eq == 0 || end == v.c_str() + eq + 1 || *end != '\0' || !std::isfinite(x))
        fail("--lock expects JOINT=VALUE (a finite number), got '" + v + "'");
      req.locked_joints[v.substr(0, eq)] = x;
    }
    else if (a == "--reference") reference_path = v;
    else if (a == "--out") out_path = v;
    else fail("unknown argument '" + a + "'");
  }
  if (req.urdf_path.empty() || req.root_link.empty() || req.tip_link.empty() || reference_path.empty() || out_path.empty())
    fail("usage: --urdf F --root A --tip B [--config C] [--lock J=V ...] --reference HOST_DOUBLE.txt --out BOUNDS.txt");
  cg::Chain chain;
  cg::InputError err;
  if (!cg::load_chain(req, chain, err)) fail(err.message());
  cg::RobotConfig config;
  if (!config_path.empty() && !cg::load_robot_config(config_path, chain, config, err)) fail(err.message());
  const int n = static_cast<int>(chain.joints.size());
  if (n != inputs::kDof) fail("the URDF chain has " + std::to_string(n) + " joints, the inputs " + std::to_string(inputs::kDof));
  const Reference ref = read_reference(reference_path, n);

  // The graph: cycle_terms' outputs at (q, qd), then a = M^-1 (tau - h) by the solve.
  sym::Graph g;
  std::vector<int> p_id, g_id, st_id, a_id;
  std::vector<cg::LdlFact> facts;
  {
    sym::GraphScope scope(g);
    std::vector<sym::Sym> q, qd, tau;
    for (int i = 0; i < n; ++i) q.push_back(sym::Sym::variable("q(" + std::to_string(i) + ")"));
    cg::ChainAlgorithms<sym::Sym> alg(chain, q);
    for (int i = 0; i < n; ++i) qd.push_back(sym::Sym::variable("qd(" + std::to_string(i) + ")"));
    const Eigen::Vector3d grav(config.gravity[0], config.gravity[1], config.gravity[2]);
    // the same passes as codegen's cycle_terms (ChainAlgorithms::cycle_quantities)
    const auto terms = alg.cycle_quantities(qd, grav);
    const std::vector<sym::Sym>& p = terms.p;
    const std::vector<sym::Sym>& st = terms.STqd;
    const std::vector<sym::Sym>& gv = terms.g;
    const std::vector<sym::Sym>& h = terms.h;
    const cg::SymbolicLdl f = cg::symbolic_ldlt(terms.M, &facts);
    for (int i = 0; i < n; ++i) tau.push_back(sym::Sym::variable("tau(" + std::to_string(i) + ")"));
    // forward_dynamics_from_terms, the same operation order (codegen emits it as text)
    const std::vector<sym::Sym> x = cg::symbolic_solve(f, tau, h);
    for (int i = 0; i < n; ++i) {
      p_id.push_back(p[static_cast<std::size_t>(i)].id());
      g_id.push_back(gv[static_cast<std::size_t>(i)].id());
      st_id.push_back(st[static_cast<std::size_t>(i)].id());
      a_id.push_back(x[static_cast<std::size_t>(i)].id());
    }
  }
  const cg::Refinement refine = cg::ldl_refinement(facts, cg::inertia_lambda_lower_bound(chain));

  // The Q31.32 coefficients' deviation from double (header comment).
  const double T = inputs::kDt, dT = kHalf;
  // The image's gains (default_params, as the inputs header records them): k0, K_I per joint.
  const double k0 = inputs::kTrackingObserverGain;
  const double alpha = std::exp(-k0 * T), d_alpha = alpha * (k0 * dT + kHalf) + exp_error(-k0 * T);
  const double c_dq = (1.0 - alpha) / T, d_c_dq = d_alpha / T + (1.0 - alpha) * dT / (T * T) + kHalf;
  const double c_acc = (1.0 - alpha) / k0, d_c_acc = d_alpha / k0 + kHalf;
  // per joint: a_r = exp(-K_I T), c_r = (1 - a_r) * (1/T) (the reciprocal's and the product's rounding)
  Eigen::VectorXd a_r(n), d_a_r(n), c_r(n), d_c_r(n);
  for (int j = 0; j < n; ++j) {
    const double ki = inputs::kTrackingResidualGain[j];
    a_r(j) = std::exp(-ki * T);
    d_a_r(j) = a_r(j) * (ki * dT + kHalf) + exp_error(-ki * T);
    c_r(j) = (1.0 - a_r(j)) / T;
    d_c_r(j) = d_a_r(j) / T + (1.0 - a_r(j)) * (dT / (T * T) + kHalf) + kHalf;
  }

  using Mat = Eigen::MatrixXd;  // host tool: dynamic sizes are fine here
  using Vec = Eigen::VectorXd;
  // The graph in double at a point (q, qd, tau): every node.
  const auto evaluate = [&](const double* q, const Vec& qd, const double* tau) {
    std::vector<double> val(static_cast<std::size_t>(g.size()));
    for (int id = 0; id < g.size(); ++id) {
      const sym::Node& nd = g.node(id);
      const double a = nd.a >= 0 ? val[static_cast<std::size_t>(nd.a)] : 0.0;
      const double bb = nd.b >= 0 ? val[static_cast<std::size_t>(nd.b)] : 0.0;
      double r = 0.0;
      switch (nd.op) {
        case sym::Op::kConst: r = nd.value; break;
        case sym::Op::kVar: {
          const std::string& name = g.variable_name(nd.var);
          int jj = joint_of(name, "qd");
          if (jj >= 0) { r = qd(jj); break; }
          jj = joint_of(name, "tau");
          if (jj >= 0) { r = tau[jj]; break; }
          r = q[joint_of(name, "q")];
          break;
        }
        case sym::Op::kAdd: r = a + bb; break;
        case sym::Op::kSub: r = a - bb; break;
        case sym::Op::kMul: r = a * bb; break;
        case sym::Op::kDiv: r = a / bb; break;
        case sym::Op::kNeg: r = -a; break;
        case sym::Op::kSin: r = std::sin(a); break;
        case sym::Op::kCos: r = std::cos(a); break;
      }
      val[static_cast<std::size_t>(id)] = r;
    }
    return val;
  };
  // d(outputs)/d qd at a point by central differences (the maps are smooth; p is linear in qd).
  const auto jacobian = [&](const double* q, const Vec& qd, const double* tau, const std::vector<int>& out_a,
                            const std::vector<int>* out_b, Mat& Ja, Mat& Jb) {
    Ja.setZero(n, n);
    Jb.setZero(n, n);
    for (int c = 0; c < n; ++c) {
      const double hstep = 1e-5;
      Vec lo = qd, hi = qd;
      lo(c) -= hstep;
      hi(c) += hstep;
      const std::vector<double> vl = evaluate(q, lo, tau), vh = evaluate(q, hi, tau);
      for (int r = 0; r < n; ++r) {
        Ja(r, c) = (vh[static_cast<std::size_t>(out_a[static_cast<std::size_t>(r)])] - vl[static_cast<std::size_t>(out_a[static_cast<std::size_t>(r)])]) / (2 * hstep);
        if (out_b)
          Jb(r, c) = (vh[static_cast<std::size_t>((*out_b)[static_cast<std::size_t>(r)])] - vl[static_cast<std::size_t>((*out_b)[static_cast<std::size_t>(r)])]) / (2 * hstep);
      }
    }
  };

  // Linear superposition of the injected errors (header comment): A[i] maps the observer's
  // injection at step i to dv_k, R[i] to dr_k.
  std::vector<Mat> A, R;
  std::vector<Vec> eta;            // |injection| into v at each step
  Vec Er_rho = Vec::Zero(n);       // r's error from the independent injections (filter of them)
  Vec rho_p_prev = Vec::Zero(n), rho_w_prev = Vec::Zero(n), w_prev = Vec::Zero(n);
  Mat P_prev = Mat::Zero(n, n), W_prev = Mat::Zero(n, n);
  Vec rho_a = Vec::Zero(n), acc_abs = Vec::Zero(n);
  Mat Ja_prev = Mat::Zero(n, n);   // d a / d qd at (q_k-1, v_k-1, tau_k)
  Vec Ev = Vec::Zero(n), Er = Vec::Zero(n);
  std::vector<std::string> lines;
  double worst_r = 0.0, worst_v = 0.0;
  for (int k = 0; k < inputs::kSamples; ++k) {
    Vec v(n);
    for (int j = 0; j < n; ++j) v(j) = ref.v[static_cast<std::size_t>(k)][static_cast<std::size_t>(j)];
    const int next = k + 1 < inputs::kSamples ? k + 1 : k;
    // rounding-only injections at (q_k, v_k, tau_k+1): exact velocity, quantised q and tau
    const auto var_interval = [&](const std::string& name) -> cg::Interval {
      int jj = joint_of(name, "qd");
      if (jj >= 0) return {v(jj), v(jj)};
      jj = joint_of(name, "tau");
      if (jj >= 0) return {inputs::kTau[next][jj] - kHalf, inputs::kTau[next][jj] + kHalf};
      jj = joint_of(name, "q");
      return {inputs::kQ[k][jj] - kHalf, inputs::kQ[k][jj] + kHalf};
    };
    const auto var_error = [&](const std::string& name) -> double { return joint_of(name, "qd") >= 0 ? 0.0 : kHalf; };
    const std::vector<cg::Interval> b = cg::interval_bounds(g, var_interval, refine);
    const std::vector<double> e = cg::error_bounds(g, b, kU, var_error);
    Vec rho_p(n), rho_w(n), w(n), rho_a_now(n);
    for (int j = 0; j < n; ++j) {
      const std::size_t J = static_cast<std::size_t>(j);
      rho_p(j) = e[static_cast<std::size_t>(p_id[J])] + 1e-12 * (b[static_cast<std::size_t>(p_id[J])].magnitude() + 1e-9);
      rho_w(j) = e[static_cast<std::size_t>(st_id[J])] + e[static_cast<std::size_t>(g_id[J])] +
                 1e-12 * (b[static_cast<std::size_t>(st_id[J])].magnitude() + b[static_cast<std::size_t>(g_id[J])].magnitude() + 1e-9);
      w(j) = b[static_cast<std::size_t>(st_id[J])].magnitude() + b[static_cast<std::size_t>(g_id[J])].magnitude();
      rho_a_now(j) = e[static_cast<std::size_t>(a_id[J])] + 1e-12 * (b[static_cast<std::size_t>(a_id[J])].magnitude() + 1e-9);
      if (!std::isfinite(rho_p(j)) || !std::isfinite(rho_w(j)) || !std::isfinite(rho_a_now(j)))
        fail("cycle " + std::to_string(k) + ", joint " + std::to_string(j) + ": no finite rounding bound");
    }
    // linearisation at this state: P = dp/dqd (= M), W = d(S^T qd - g)/dqd, Ja = da/dqd
    std::vector<int> w_ids = st_id;  // g does not depend on qd
    Mat P, W, Ja, unused;
    jacobian(inputs::kQ[k], v, inputs::kTau[next], p_id, &w_ids, P, W);
    jacobian(inputs::kQ[k], v, inputs::kTau[next], a_id, nullptr, Ja, unused);
    if (k >= 1) {
      Vec v_prev_vec(n);
      for (int j = 0; j < n; ++j) v_prev_vec(j) = ref.v[static_cast<std::size_t>(k - 1)][static_cast<std::size_t>(j)];
      // observer step: dv_k = J dv_k-1 + eta_k, J = alpha I + c_acc da/dqd at step k-1
      const Mat Jk = alpha * Mat::Identity(n, n) + c_acc * Ja_prev;
      Vec eta_k(n);
      for (int j = 0; j < n; ++j) {
        const double dq = std::fabs(inputs::kQ[k][j] - inputs::kQ[k - 1][j]);
        eta_k(j) = d_alpha * std::fabs(v_prev_vec(j)) + c_dq * 2.0 * kHalf + d_c_dq * dq + c_acc * rho_a(j) +
                   d_c_acc * acc_abs(j) + 3.0 * kHalf + 1e-12 * (std::fabs(v(j)) + 1e-9);
      }
      const std::vector<Mat> A_before = A;  // A_k-1,i
      for (Mat& a : A) a = Jk * a;
      A.push_back(Mat::Identity(n, n));
      eta.push_back(eta_k);
      // residual step: dr_k = a_r dr + c_r (P dv_k - P' dv_k-1 - T/2 (W dv_k + W' dv_k-1)) + independent part
      const std::size_t m = A.size();
      R.resize(m, Mat::Zero(n, n));
      for (std::size_t i = 0; i < m; ++i) {
        const Mat A_prev = i + 1 < m ? A_before[i] : Mat::Zero(n, n);  // A_k-1,i (zero for i = k)
        R[i] = a_r.asDiagonal() * R[i] + c_r.asDiagonal() * (P * A[i] - P_prev * A_prev - 0.5 * T * (W * A[i] + W_prev * A_prev));
      }
      for (int j = 0; j < n; ++j) {
        const double tau = std::fabs(inputs::kTau[k][j]);
        const double r_prev = ref.r[static_cast<std::size_t>(k - 1)][static_cast<std::size_t>(j)];
        const double inc = std::fabs(ref.r[static_cast<std::size_t>(k)][static_cast<std::size_t>(j)] - a_r(j) * r_prev) / c_r(j);
        const double E_inc = rho_p(j) + rho_p_prev(j) + T * kHalf + dT * tau + 0.5 * T * (rho_w(j) + rho_w_prev(j)) +
                             (0.5 * dT + kHalf) * (w(j) + w_prev(j)) + 3.0 * kHalf;
        Er_rho(j) = a_r(j) * Er_rho(j) + d_a_r(j) * std::fabs(r_prev) + c_r(j) * E_inc + d_c_r(j) * inc + 2.0 * kHalf +
                    1e-12 * (std::fabs(ref.r[static_cast<std::size_t>(k)][static_cast<std::size_t>(j)]) + 1e-9);
      }
      Ev.setZero();
      Er = Er_rho;
      for (std::size_t i = 0; i < m; ++i) {
        Ev += A[i].cwiseAbs() * eta[i];
        Er += R[i].cwiseAbs() * eta[i];
      }
      std::ostringstream line;
      line.precision(6);
      line << "B " << k;
      for (int j = 0; j < n; ++j) line << ' ' << Er(j);
      for (int j = 0; j < n; ++j) line << ' ' << Ev(j);
      lines.push_back(line.str());
      worst_r = std::fmax(worst_r, Er.maxCoeff());
      worst_v = std::fmax(worst_v, Ev.maxCoeff());
    }
    // the acceleration held over the next interval: its rounding and |a| (double run)
    rho_a = rho_a_now;
    for (int j = 0; j < n; ++j) acc_abs(j) = b[static_cast<std::size_t>(a_id[static_cast<std::size_t>(j)])].magnitude();
    Ja_prev = Ja;
    P_prev = P;
    W_prev = W;
    rho_p_prev = rho_p;
    rho_w_prev = rho_w;
    w_prev = w;
  }
  const std::string tmp = out_path + ".tmp";
  std::string why;
  std::FILE* out = momenta::firmware_tools::open_output(tmp, why);
  if (!out) fail(why);
  for (const std::string& l : lines) std::fprintf(out, "%s\n", l.c_str());
  if (!momenta::firmware_tools::commit_output(out, tmp, out_path, why)) fail(why);
  std::printf("  error budget (Q31.32 vs double): max over the run E_r %.3g Nm, E_v %.3g rad/s (per cycle in %s)\n",
              worst_r, worst_v, out_path.c_str());
  return 0;
}
