// The two header trees' functions (eval_robots.cpp built as eval_old / eval_new) on the same
// random states: every output compared bit for bit (memcmp, so -0 vs +0 and NaN payloads
// count as differences). States: q, qd, qdd, tau and a body point uniform in +-3, +-7 or
// +-100 (every 3rd / 7th state), every 11th state with every third input exactly 0 (the
// signed-zero paths of the constant-sign rewriting in the emitter). Exit 1 on any difference.
#include <cstdio>
#include <cstring>
#include <random>
extern "C" void eval_old(int, const double*, double*, int*);
extern "C" void eval_new(int, const double*, double*, int*);
int main() {
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  static double in[64], a[20000], b[20000];
  long total = 0, differ = 0;
  for (int robot = 0; robot < 3; ++robot)
    for (int k = 0; k < 20000; ++k) {
      for (int i = 0; i < 64; ++i) in[i] = u(rng) * (k % 7 == 0 ? 100.0 : (k % 3 == 0 ? 7.0 : 3.0));
      if (k % 11 == 0) for (int i = 0; i < 64; i += 3) in[i] = 0.0;  // exact zeros: signed-zero paths
      int na = 0, nb = 0;
      eval_old(robot, in, a, &na);
      eval_new(robot, in, b, &nb);
      if (na != nb) { std::printf("count differs %d %d\n", na, nb); return 1; }
      for (int i = 0; i < na; ++i) { ++total; if (std::memcmp(&a[i], &b[i], 8) != 0) { if (differ < 5) std::printf("robot %d state %d out %d: %.17g vs %.17g\n", robot, k, i, a[i], b[i]); ++differ; } }
    }
  std::printf("%ld values compared bit for bit (3 robots x 20000 states), %ld differ\n", total, differ);
  return differ != 0;
}
