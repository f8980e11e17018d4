// codegen: interval analysis and Q-format rounding error of an expression graph
// (fixed_point_bounds.h states the rules and their sources).
#include "fixed_point_bounds.h"

#include <algorithm>
#include <memory>
#include <unordered_map>

#include <Eigen/Eigenvalues>

namespace momenta::codegen {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;

double down(double x) { return std::nextafter(x, -kInf); }
double up(double x) { return std::nextafter(x, kInf); }
// up() for a nonnegative result that may be an exact 0 (0 * x, 0 + 0 in the recursions below):
// 0 stays 0 rather than the smallest subnormal (which would also raise FE_UNDERFLOW)
double up0(double x) { return x == 0.0 ? 0.0 : up(x); }

Interval outward(double lo, double hi) {
  if (std::isnan(lo) || std::isnan(hi)) return {-kInf, kInf};
  return {down(lo), up(hi)};
}

Interval unbounded() { return {-kInf, kInf}; }

// Exact range of sin over [lo, hi] (then rounded outwards; sin itself is within 1 ulp).
Interval sin_range(Interval x) {
  if (!x.bounded()) return {-1.0, 1.0};
  if (x.hi - x.lo >= 2.0 * kPi) return {-1.0, 1.0};
  double lo = std::fmin(std::sin(x.lo), std::sin(x.hi));
  double hi = std::fmax(std::sin(x.lo), std::sin(x.hi));
  // maxima at pi/2 + 2 pi k, minima at -pi/2 + 2 pi k inside the interval; the test points
  // are widened by a few ulps so a critical point at an end is never missed
  const double k_max = std::ceil((x.lo - kPi / 2) / (2 * kPi) - 1e-12);
  if (kPi / 2 + 2 * kPi * k_max <= x.hi + 1e-12) hi = 1.0;
  const double k_min = std::ceil((x.lo + kPi / 2) / (2 * kPi) - 1e-12);
  if (-kPi / 2 + 2 * kPi * k_min <= x.hi + 1e-12) lo = -1.0;
  lo = std::fmax(-1.0, lo - 4e-16);
  hi = std::fmin(1.0, hi + 4e-16);
  return {lo, hi};
}

}  // namespace

std::vector<char> reachable_nodes(const sym::Graph& g, const std::vector<int>& outputs) {
  std::vector<char> seen(static_cast<std::size_t>(g.size()), 0);
  std::vector<int> stack(outputs.begin(), outputs.end());
  while (!stack.empty()) {
    const int id = stack.back();
    stack.pop_back();
    if (id < 0 || seen[static_cast<std::size_t>(id)]) continue;
    seen[static_cast<std::size_t>(id)] = 1;
    const sym::Node& n = g.node(id);
    if (n.a >= 0) stack.push_back(n.a);
    if (n.b >= 0) stack.push_back(n.b);
  }
  return seen;
}

std::vector<Interval> interval_bounds(const sym::Graph& g,
                                      const std::function<Interval(const std::string&)>& var_interval,
                                      const Refinement& refine) {
  std::vector<Interval> b(static_cast<std::size_t>(g.size()));
  for (int id = 0; id < g.size(); ++id) {
    const sym::Node& n = g.node(id);
    const Interval A = n.a >= 0 ? b[static_cast<std::size_t>(n.a)] : Interval{};
    const Interval B = n.b >= 0 ? b[static_cast<std::size_t>(n.b)] : Interval{};
    Interval r;
    switch (n.op) {
      case sym::Op::kConst: r = {n.value, n.value}; break;
      case sym::Op::kVar: r = var_interval(g.variable_name(n.var)); break;
      case sym::Op::kAdd: r = outward(A.lo + B.lo, A.hi + B.hi); break;
      case sym::Op::kSub: r = outward(A.lo - B.hi, A.hi - B.lo); break;
      case sym::Op::kNeg: r = {-A.hi, -A.lo}; break;
      case sym::Op::kMul: {
        if (!A.bounded() || !B.bounded()) {
          r = unbounded();
          break;
        }
        const double p[4] = {A.lo * B.lo, A.lo * B.hi, A.hi * B.lo, A.hi * B.hi};
        r = outward(*std::min_element(p, p + 4), *std::max_element(p, p + 4));
        break;
      }
      case sym::Op::kDiv: {
        if (!A.bounded() || !B.bounded() || (B.lo <= 0.0 && B.hi >= 0.0)) {
          r = unbounded();
          break;
        }
        const double p[4] = {A.lo / B.lo, A.lo / B.hi, A.hi / B.lo, A.hi / B.hi};
        r = outward(*std::min_element(p, p + 4), *std::max_element(p, p + 4));
        break;
      }
      case sym::Op::kSin: r = sin_range(A); break;
      case sym::Op::kCos: r = sin_range(A.bounded() ? Interval{A.lo + kPi / 2, A.hi + kPi / 2} : A); break;
    }
    b[static_cast<std::size_t>(id)] = r;
    if (refine) refine(id, b);
  }
  return b;
}

std::vector<double> leading_lambda_lower_bounds(const Chain& chain) {
  const std::size_t n = chain.joints.size();
  std::vector<double> none(n, 0.0), mu(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const ChainJoint& j = chain.joints[i];
    if (j.type != ChainJointType::kRevolute) return none;
    const Eigen::Matrix3d& I = j.body.inertia_com;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(I, Eigen::EigenvaluesOnly);
    if (es.info() != Eigen::Success) return none;
    const double lo = es.eigenvalues()(0) - 1e-9 * std::fabs(I.trace());
    if (!(lo > 0.0)) return none;
    mu[i] = lo;
  }
  std::vector<double> lambdas(n, 0.0);
  for (std::size_t j = 0; j < n; ++j) {
    // block 0..j with the bodies beyond j locked to body j: mu~ (header)
    const Eigen::Index m = static_cast<Eigen::Index>(j + 1);
    Eigen::VectorXd w(m);  // host tool: dynamic sizes are fine here
    for (Eigen::Index i = 0; i < m; ++i) w(i) = mu[static_cast<std::size_t>(i)];
    for (std::size_t k = j + 1; k < n; ++k) w(m - 1) += mu[k];
    Eigen::MatrixXd S = Eigen::MatrixXd::Zero(m, m);
    for (Eigen::Index i = 0; i < m; ++i) {
      S(i, i) = (i + 1 < m ? 2.0 : 1.0) / w(i);
      if (i + 1 < m) S(i, i + 1) = S(i + 1, i) = -1.0 / std::sqrt(w(i) * w(i + 1));
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(S, Eigen::EigenvaluesOnly);
    if (es.info() != Eigen::Success) return none;
    const double c = es.eigenvalues()(m - 1) + 1e-9 * S.norm();
    if (!(c > 0.0) || !std::isfinite(c)) return none;
    lambdas[j] = down(1.0 / c);
  }
  // interlacing: lambda_min(M_0..j) is nonincreasing in j, so a later block's bound also
  // holds for the earlier ones (keeps the sequence monotone whatever the rounding did)
  for (std::size_t j = n; j-- > 1;) lambdas[j - 1] = std::fmax(lambdas[j - 1], lambdas[j]);
  return lambdas;
}

double inertia_lambda_lower_bound(const Chain& chain) {
  const std::vector<double> l = leading_lambda_lower_bounds(chain);
  return l.empty() ? 0.0 : l.back();
}

std::vector<double> bias_norm_bounds(const Chain& chain, const Eigen::Vector3d& gravity) {
  const std::size_t n = chain.joints.size();
  std::vector<double> none(n, kInf);
  for (const ChainJoint& j : chain.joints)
    if (j.type != ChainJointType::kRevolute || !(j.velocity_limit > 0.0)) return none;
  // every step rounded upwards (up0()): the result is an upper bound of the exact recursion
  std::vector<double> W(n), Wd(n), Ac(n), Nc(n);
  double w = 0.0, wd = 0.0, a = up0(gravity.norm());
  for (std::size_t i = 0; i < n; ++i) {
    const ChainJoint& j = chain.joints[i];
    const double p = up0(j.origin.p.norm());
    a = up0(a + up0(up0(wd + up0(w * w)) * p));
    wd = up0(wd + up0(w * j.velocity_limit));
    w = up0(w + j.velocity_limit);
    W[i] = w;
    Wd[i] = wd;
    const double c = up0(j.body.com.norm());
    Ac[i] = up0(a + up0(up0(wd + up0(w * w)) * c));
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(j.body.inertia_com, Eigen::EigenvaluesOnly);
    if (es.info() != Eigen::Success) return none;
    const double slack = 1e-9 * std::fabs(j.body.inertia_com.trace());
    const double lmax = up0(es.eigenvalues()(2) + slack), lmin = es.eigenvalues()(0) - slack;
    Nc[i] = up0(up0(lmax * wd) + up0(up0(0.5 * up0(lmax - lmin)) * up0(w * w)));
  }
  std::vector<double> h(n);
  double f = 0.0, nm = 0.0;  // |f_i+1|, |n_i+1| bounds
  for (std::size_t i = n; i-- > 0;) {
    const ChainJoint& j = chain.joints[i];
    const double p_next = i + 1 < n ? up0(chain.joints[i + 1].origin.p.norm()) : 0.0;
    const double F = up0(j.body.mass * Ac[i]);
    const double c = up0(j.body.com.norm());
    nm = up0(up0(Nc[i] + up0(c * F)) + up0(nm + up0(p_next * f)));
    f = up0(F + f);
    h[i] = nm;
  }
  return h;
}

Refinement ldl_refinement(std::vector<LdlFact> facts, double lambda) {
  std::size_t n = 0;
  for (const LdlFact& f : facts) n = std::max(n, static_cast<std::size_t>(f.pivot) + 1);
  return ldl_refinement(std::move(facts), std::vector<double>(n, lambda));
}

namespace {
// An interval that bounds quantity = coefficient * node turned into the node's own.
Interval through(Interval quantity, double coefficient) {
  if (coefficient == 1.0) return quantity;
  const double a = quantity.lo / coefficient, b = quantity.hi / coefficient;
  return outward(std::fmin(a, b), std::fmax(a, b));
}
void narrow(Interval& r, Interval fact) {
  const Interval cut{std::fmax(r.lo, fact.lo), std::fmin(r.hi, fact.hi)};
  if (cut.lo <= cut.hi) r = cut;  // an intersection: never widens
}
}  // namespace

Refinement ldl_refinement(std::vector<LdlFact> facts, std::vector<double> lambdas) {
  for (const LdlFact& f : facts)
    if (f.pivot < 0 || static_cast<std::size_t>(f.pivot) >= lambdas.size()) return nullptr;
  for (double l : lambdas)
    if (!(l > 0.0)) return nullptr;
  auto by_node = std::make_shared<std::unordered_multimap<int, LdlFact>>();
  for (const LdlFact& f : facts) by_node->emplace(f.node, f);
  return [by_node, lambdas](int id, std::vector<Interval>& b) {
    const auto range = by_node->equal_range(id);
    for (auto it = range.first; it != range.second; ++it) {
      const LdlFact& f = it->second;
      const double lambda = lambdas[static_cast<std::size_t>(f.pivot)];
      const double mi = b[static_cast<std::size_t>(f.m_ii)].hi, mj = b[static_cast<std::size_t>(f.m_jj)].hi;
      if (!(mi > 0.0) || !(mj > 0.0) || !std::isfinite(mi) || !std::isfinite(mj)) continue;  // no fact without M's bound
      const double geo = up(std::sqrt(up(mi * mj)));
      Interval fact;
      switch (f.kind) {
        case LdlFact::Kind::kPivotPartial: fact = {lambda, mj}; break;
        case LdlFact::Kind::kPivotInverse: fact = {down(1.0 / mj), up(1.0 / lambda)}; break;
        case LdlFact::Kind::kOffPartial: fact = {-geo, geo}; break;
        case LdlFact::Kind::kL: {
          const double l = up(std::sqrt(up(mi / lambda)));
          fact = {-l, l};
          break;
        }
        case LdlFact::Kind::kLLD: fact = {-geo, geo}; break;
      }
      narrow(b[static_cast<std::size_t>(id)], through(fact, f.coefficient));
    }
  };
}

std::vector<double> error_bounds(const sym::Graph& g, const std::vector<Interval>& bounds, double lsb,
                                 const std::function<double(const std::string&)>& var_error) {
  std::vector<double> e(static_cast<std::size_t>(g.size()), 0.0);
  const double half = 0.5 * lsb;
  for (int id = 0; id < g.size(); ++id) {
    const sym::Node& n = g.node(id);
    const double ea = n.a >= 0 ? e[static_cast<std::size_t>(n.a)] : 0.0;
    const double eb = n.b >= 0 ? e[static_cast<std::size_t>(n.b)] : 0.0;
    const double A = n.a >= 0 ? bounds[static_cast<std::size_t>(n.a)].magnitude() : 0.0;
    const double B = n.b >= 0 ? bounds[static_cast<std::size_t>(n.b)].magnitude() : 0.0;
    double r = 0.0;
    switch (n.op) {
      // 0 and +-1 are exact in every Q format with an integer bit; others round
      case sym::Op::kConst: r = (n.value == 0.0 || n.value == 1.0 || n.value == -1.0) ? 0.0 : half; break;
      case sym::Op::kVar: r = var_error(g.variable_name(n.var)); break;
      case sym::Op::kAdd:
      case sym::Op::kSub: r = ea + eb; break;
      case sym::Op::kNeg: r = ea; break;
      case sym::Op::kMul: r = (A + ea) * eb + B * ea + half; break;
      case sym::Op::kDiv: {
        const Interval d = bounds[static_cast<std::size_t>(n.b)];
        const double dmin = (d.lo > 0.0) ? d.lo : (d.hi < 0.0 ? -d.hi : 0.0);
        r = dmin > eb ? (ea * B + A * eb) / (dmin * (dmin - eb)) + half : kInf;
        break;
      }
      case sym::Op::kSin:
      case sym::Op::kCos: r = ea + 8.0 * half; break;
    }
    // the analysis' own double rounding: a relative ulp of the bound, outwards
    const bool finite = std::isfinite(r) && bounds[static_cast<std::size_t>(id)].bounded();
    e[static_cast<std::size_t>(id)] = !finite ? kInf : r > 0.0 ? up(r * (1.0 + 1e-15)) : 0.0;
  }
  return e;
}

Refinement solve_refinement(std::vector<SolveFact> facts, SolveContext ctx) {
  const std::size_t n = ctx.h.size();
  if (ctx.m_diag.size() != n || ctx.tau_max.size() != n || ctx.lambdas.size() != n) return nullptr;
  for (double l : ctx.lambdas)
    if (!(l > 0.0)) return nullptr;
  for (double t : ctx.tau_max)
    if (!(t > 0.0)) return nullptr;  // no effort limit: |b| has no bound
  if (ctx.h_max.size() != n) ctx.h_max.assign(n, kInf);
  auto by_node = std::make_shared<std::unordered_multimap<int, SolveFact>>();
  for (const SolveFact& f : facts) by_node->emplace(f.node, f);
  auto h_node = std::make_shared<std::unordered_map<int, double>>();
  for (std::size_t j = 0; j < n; ++j) {
    if (!std::isfinite(ctx.h_max[j])) continue;
    const auto found = h_node->find(ctx.h[j]);
    if (found == h_node->end()) h_node->emplace(ctx.h[j], ctx.h_max[j]);
    else found->second = std::fmin(found->second, ctx.h_max[j]);  // one node for two joints
  }
  return [by_node, h_node, ctx, n](int id, std::vector<Interval>& b) {
    const auto hit = h_node->find(id);
    if (hit != h_node->end()) narrow(b[static_cast<std::size_t>(id)], {-hit->second, hit->second});
    const auto range = by_node->equal_range(id);
    if (range.first == range.second) return;
    // beta_k >= |b_0..k|_2 (b = tau - h) from the (earlier) enclosures of h, M_ii
    std::vector<double> beta(n), m(n);
    double b2 = 0.0;
    for (std::size_t j = 0; j < n; ++j) {
      const Interval& hj = b[static_cast<std::size_t>(ctx.h[j])];
      const Interval& mj = b[static_cast<std::size_t>(ctx.m_diag[j])];
      if (!hj.bounded() || !mj.bounded() || !(mj.hi > 0.0)) return;
      const double bj = up(ctx.tau_max[j] + hj.magnitude());
      b2 = up(b2 + up(bj * bj));
      beta[j] = up(std::sqrt(b2));
      m[j] = mj.hi;
    }
    const auto& lam = ctx.lambdas;
    const double B = beta[n - 1], lambda = lam[n - 1];
    const double x_max = up(B / lambda);
    for (auto it = range.first; it != range.second; ++it) {
      const SolveFact& f = it->second;
      const std::size_t i = static_cast<std::size_t>(f.i), k = static_cast<std::size_t>(f.k);
      if (i >= n || (f.kind != SolveFact::Kind::kForward && k >= n)) continue;
      double lim = kInf;
      switch (f.kind) {
        case SolveFact::Kind::kX: lim = x_max; break;
        case SolveFact::Kind::kYD: lim = up(beta[i] / lam[i]); break;
        case SolveFact::Kind::kY: lim = up(std::sqrt(up(m[i] / lam[i])) * beta[i]); break;
        case SolveFact::Kind::kLY: lim = up(std::sqrt(up(m[i] / lam[k])) * beta[k]); break;
        case SolveFact::Kind::kForward: {
          const double bi = up(ctx.tau_max[i] + b[static_cast<std::size_t>(ctx.h[i])].magnitude());
          lim = k == 0 ? bi : up(bi + up(std::sqrt(up(m[i] / lam[k - 1])) * beta[k - 1]));
          break;
        }
        case SolveFact::Kind::kLX: lim = up(std::sqrt(up(m[k] / lam[i])) * x_max); break;
        case SolveFact::Kind::kBackward: {
          double rest = 0.0, done = 0.0;  // sums of M_ll over l > m and over i < l <= m
          for (std::size_t l = i + 1; l < n; ++l) {
            if (l > k) rest = up(rest + m[l]);
            else done = up(done + m[l]);
          }
          const double cs = up(std::sqrt(up(1.0 + up0(rest / lam[i]))) * x_max);
          const double split = up(up(beta[i] / lam[i]) + up0(std::sqrt(up0(done / lam[i])) * x_max));
          lim = std::fmin(cs, split);
          break;
        }
      }
      lim = up(lim * (1.0 + 1e-12));
      narrow(b[static_cast<std::size_t>(id)], through({-lim, lim}, f.coefficient));
    }
  };
}

Refinement both(Refinement a, Refinement b) {
  if (!a) return b;
  if (!b) return a;
  return [a, b](int id, std::vector<Interval>& v) {
    a(id, v);
    b(id, v);
  };
}

}  // namespace momenta::codegen
