// Test-only elastic-joint plant (link + motor, RK4), used by tests/core/control and
// tests/core/reaction until the SIL plant replaces it:
//   M(q)q̈ + c(q, q̇) + g(q) = K(θ − q) + τ_ext,   B θ̈ + K(θ − q) = τ_m    (seed: "Control of
//   DLR LWR-III robot, elastic joint case"; no joint damping, no friction).
#pragma once

#include <Eigen/Dense>

namespace momenta_test {

template <class Robot>
struct ElasticPlant {
  using V = typename Robot::template Vector<double>;
  V q = V::Zero(), qd = V::Zero(), theta = V::Zero(), theta_dot = V::Zero();
  V K = V::Ones(), B = V::Ones();

  V joint_torque() const { return K.cwiseProduct(theta - q); }

  void step(double dt, const V& tau_m, const V& tau_ext = V::Zero()) {
    auto f = [&](const V& q_, const V& qd_, const V& th, V& qdd, V& thdd) {
      const V tau_J = K.cwiseProduct(th - q_);
      Robot::forward_dynamics(q_, qd_, V(tau_J + tau_ext), qdd);
      thdd = (tau_m - tau_J).cwiseQuotient(B);
    };
    V a1, b1, a2, b2, a3, b3, a4, b4;
    f(q, qd, theta, a1, b1);
    const V qd2 = qd + 0.5 * dt * a1, thd2 = theta_dot + 0.5 * dt * b1;
    f(q + 0.5 * dt * qd, qd2, theta + 0.5 * dt * theta_dot, a2, b2);
    const V qd3 = qd + 0.5 * dt * a2, thd3 = theta_dot + 0.5 * dt * b2;
    f(q + 0.5 * dt * qd2, qd3, theta + 0.5 * dt * thd2, a3, b3);
    const V qd4 = qd + dt * a3, thd4 = theta_dot + dt * b3;
    f(q + dt * qd3, qd4, theta + dt * thd3, a4, b4);
    q += dt / 6 * (qd + 2 * qd2 + 2 * qd3 + qd4);
    theta += dt / 6 * (theta_dot + 2 * thd2 + 2 * thd3 + thd4);
    qd += dt / 6 * (a1 + 2 * a2 + 2 * a3 + a4);
    theta_dot += dt / 6 * (b1 + 2 * b2 + 2 * b3 + b4);
  }
};

}  // namespace momenta_test
