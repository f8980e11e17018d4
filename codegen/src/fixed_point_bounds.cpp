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

double inertia_lambda_lower_bound(const Chain& chain) {
  double mu = kInf;
  for (const ChainJoint& j : chain.joints) {
    if (j.type != ChainJointType::kRevolute) return 0.0;
    const Eigen::Matrix3d& I = j.body.inertia_com;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(I, Eigen::EigenvaluesOnly);
    if (es.info() != Eigen::Success) return 0.0;
    const double lo = es.eigenvalues()(0) - 1e-9 * std::fabs(I.trace());
    if (!(lo > 0.0)) return 0.0;
    mu = std::fmin(mu, lo);
  }
  return std::isfinite(mu) ? down(mu / 4.0) : 0.0;
}

Refinement ldl_refinement(std::vector<LdlFact> facts, double lambda_lo) {
  if (!(lambda_lo > 0.0)) return nullptr;
  auto by_node = std::make_shared<std::unordered_multimap<int, LdlFact>>();
  for (const LdlFact& f : facts) by_node->emplace(f.node, f);
  return [by_node, lambda_lo](int id, std::vector<Interval>& b) {
    const auto range = by_node->equal_range(id);
    for (auto it = range.first; it != range.second; ++it) {
      const LdlFact& f = it->second;
      const double mi = b[static_cast<std::size_t>(f.m_ii)].hi, mj = b[static_cast<std::size_t>(f.m_jj)].hi;
      if (!(mi > 0.0) || !(mj > 0.0) || !std::isfinite(mi) || !std::isfinite(mj)) continue;  // no fact without M's bound
      const double geo = up(std::sqrt(up(mi * mj)));
      Interval fact;
      switch (f.kind) {
        case LdlFact::Kind::kPivotPartial: fact = {lambda_lo, mj}; break;
        case LdlFact::Kind::kPivotInverse: fact = {down(1.0 / mj), up(1.0 / lambda_lo)}; break;
        case LdlFact::Kind::kOffPartial: fact = {-geo, geo}; break;
        case LdlFact::Kind::kL: {
          const double l = up(std::sqrt(up(mi / lambda_lo)));
          fact = {-l, l};
          break;
        }
        case LdlFact::Kind::kLL: {
          const double l = up(geo / lambda_lo);
          fact = {-l, l};
          break;
        }
        case LdlFact::Kind::kLLD: fact = {-geo, geo}; break;
      }
      Interval& r = b[static_cast<std::size_t>(id)];
      const Interval cut{std::fmax(r.lo, fact.lo), std::fmin(r.hi, fact.hi)};
      if (cut.lo <= cut.hi) r = cut;  // an intersection: never widens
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

Refinement solve_refinement(std::vector<SolveFact> facts, SolveContext ctx, double lambda_lo) {
  if (!(lambda_lo > 0.0)) return nullptr;
  for (double t : ctx.tau_max)
    if (!(t > 0.0)) return nullptr;  // no effort limit: |b| has no bound
  auto by_node = std::make_shared<std::unordered_multimap<int, SolveFact>>();
  for (const SolveFact& f : facts) by_node->emplace(f.node, f);
  return [by_node, ctx, lambda_lo](int id, std::vector<Interval>& b) {
    const auto range = by_node->equal_range(id);
    if (range.first == range.second) return;
    // B = |tau - h|_2 upper bound and tr M from the (earlier) enclosures of h and M_ii
    double b2 = 0.0, tr = 0.0;
    for (std::size_t j = 0; j < ctx.h.size(); ++j) {
      const Interval& hj = b[static_cast<std::size_t>(ctx.h[j])];
      const Interval& mj = b[static_cast<std::size_t>(ctx.m_diag[j])];
      if (!hj.bounded() || !mj.bounded() || !(mj.hi > 0.0)) return;
      const double bj = up(ctx.tau_max[j] + hj.magnitude());
      b2 = up(b2 + up(bj * bj));
      tr = up(tr + mj.hi);
    }
    const double B = up(std::sqrt(b2));
    const auto m = [&](int j) { return b[static_cast<std::size_t>(ctx.m_diag[static_cast<std::size_t>(j)])].hi; };
    const auto hmag = [&](int j) { return b[static_cast<std::size_t>(ctx.h[static_cast<std::size_t>(j)])].magnitude(); };
    for (auto it = range.first; it != range.second; ++it) {
      const SolveFact& f = it->second;
      double lim = kInf;
      switch (f.kind) {
        case SolveFact::Kind::kX:
        case SolveFact::Kind::kYD: lim = B / lambda_lo; break;
        case SolveFact::Kind::kY: lim = std::sqrt(m(f.i) / lambda_lo) * B; break;
        case SolveFact::Kind::kLY: lim = std::sqrt(m(f.i) * m(f.k)) / lambda_lo * B; break;
        case SolveFact::Kind::kForward:
          lim = ctx.tau_max[static_cast<std::size_t>(f.i)] + hmag(f.i) + std::sqrt(m(f.i) * tr) / lambda_lo * B;
          break;
        case SolveFact::Kind::kLX: lim = std::sqrt(m(f.k) / lambda_lo) * B / lambda_lo; break;
        case SolveFact::Kind::kBackward: lim = std::sqrt(tr / lambda_lo) * B / lambda_lo; break;
      }
      lim = up(lim * (1.0 + 1e-12));
      Interval& r = b[static_cast<std::size_t>(id)];
      const Interval cut{std::fmax(r.lo, -lim), std::fmin(r.hi, lim)};
      if (cut.lo <= cut.hi) r = cut;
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
