// Every function in the headers' OpCounts is called. Compiled once per header tree (tools/generated_bits/compare.sh): evaluates every generated
// function of the shipped robots at one state into a flat array of doubles, under the name
// given by -DFN, so that two trees can be linked into one program and compared bit for bit.
// Both trees define the same inline functions (momenta::robots::panda::cycle_terms<double>,
// momenta::trig::sincos ...): linked into one program, the linker would keep one copy of each
// and the comparison would compare a tree with itself. So every momenta name is renamed per
// tree (-DMOMENTA_NS=momenta_old / momenta_new) before the project's headers are read.
#include <array>
#include <cfloat>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#define momenta MOMENTA_NS
#include <momenta/robots/panda.h>
#include <momenta/robots/ur5.h>
#include <momenta/robots/planar2r.h>
template <class R>
void eval(const double* in, std::vector<double>& out) {
  using V = typename R::template Vector<double>;
  constexpr int n = R::kDof;
  V q, qd, qdd, tau;
  for (int i = 0; i < n; ++i) { q(i) = in[i]; qd(i) = in[n + i]; qdd(i) = in[2 * n + i]; tau(i) = in[3 * n + i]; }
  auto push = [&](const auto& m) { for (int i = 0; i < m.size(); ++i) out.push_back(m.data()[i]); };
  typename R::template CycleTerms<double> w;
  R::cycle_terms(q, qd, w);
  push(w.p); push(w.g); push(w.STqd); push(w.h); push(w.d_inv); push(w.L);
  V p, g, s, x;
  R::residual_terms(q, qd, p, g, s); push(p); push(g); push(s);
  typename R::template Matrix<double> M; R::mass_matrix(q, M); push(M);
  R::christoffel_matrix(q, qd, M); push(M);
  R::gravity_rate_terms(q, qd, M, p, g); push(M); push(p); push(g);
  R::inverse_dynamics(q, qd, qdd, x); push(x);
  R::forward_dynamics(q, qd, tau, x); push(x);
  R::forward_dynamics_from_terms(w, tau, x); push(x);
  R::coriolis_torque(q, qd, x); push(x);
  R::christoffel_transpose_qd(q, qd, x); push(x);
  out.push_back(R::kinetic_energy(q, qd)); out.push_back(R::potential_energy(q));
  typename R::template Pose<double> T; typename R::template Jacobian<double> J;
  R::tip_pose_and_jacobian(q, T, J); push(T.R); push(T.p); push(J);
  typename R::template Vector6<double> a; R::tip_jacobian_dot_qd(q, qd, a); push(a);
  typename R::template Vector3<double> pt(in[4 * n], in[4 * n + 1], in[4 * n + 2]);
  for (int b = 0; b < n; ++b) { R::point_jacobian(b, pt, q, J); push(J); R::point_jacobian_dot_qd(b, pt, q, qd, a); push(a); }
  R::gravity_jacobian(q, M); push(M);
  R::gravity_torque(q, x); push(x);
  R::momentum(q, qd, x); push(x);
  typename R::template BodyPoses<double> poses;
  R::forward_kinematics(q, poses);
  for (const auto& pose : poses) { push(pose.R); push(pose.p); }
  R::tip_pose(q, T); push(T.R); push(T.p);
  R::tip_jacobian(q, J); push(J);
  // The per-cycle functions in float too: their float instantiation may have its own emission
  // order (emit_header.cpp, kScheduleRegistersFloat), which must give the same bits.
  using Vf = typename R::template Vector<float>;
  const Vf qf = q.template cast<float>(), qdf = qd.template cast<float>();
  typename R::template CycleTerms<float> wf;
  R::cycle_terms(qf, qdf, wf);
  auto pushf = [&](const auto& m) { for (int i = 0; i < m.size(); ++i) out.push_back(static_cast<double>(m.data()[i])); };
  pushf(wf.p); pushf(wf.g); pushf(wf.STqd); pushf(wf.h); pushf(wf.d_inv); pushf(wf.L);
  Vf pf, gf, sf;
  R::residual_terms(qf, qdf, pf, gf, sf); pushf(pf); pushf(gf); pushf(sf);
}
extern "C" void FN(int robot, const double* in, double* out, int* count) {
  std::vector<double> o;
  if (robot == 0) eval<MOMENTA_NS::robots::panda>(in, o);
  else if (robot == 1) eval<MOMENTA_NS::robots::ur5>(in, o);
  else eval<MOMENTA_NS::robots::planar2r>(in, o);
  for (std::size_t i = 0; i < o.size(); ++i) out[i] = o[i];
  *count = static_cast<int>(o.size());
}
