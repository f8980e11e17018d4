// momenta::trig::sincos against libm: the accuracy bounds stated in core/include/momenta/trig.h.
#include <momenta/trig.h>

#include <cfenv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>

#include <CppUTest/TestHarness.h>

namespace {

// Distance in units in the last place between two finite values of the same type.
template <class T, class I>
I ulp_distance(T a, T b) {
  I ia, ib;
  std::memcpy(&ia, &a, sizeof a);
  std::memcpy(&ib, &b, sizeof b);
  if ((ia < 0) != (ib < 0)) return (ia < 0 ? -ia : ia) + (ib < 0 ? -ib : ib);
  return ia > ib ? ia - ib : ib - ia;
}

template <class Draw>
std::int64_t worst_double(Draw draw, int n) {
  std::int64_t worst = 0;
  for (int i = 0; i < n; ++i) {
    const double x = draw(i);
    double s, c;
    momenta::trig::sincos(x, s, c);
    worst = std::max(worst, ulp_distance<double, std::int64_t>(s, std::sin(x)));
    worst = std::max(worst, ulp_distance<double, std::int64_t>(c, std::cos(x)));
  }
  return worst;
}

}  // namespace

TEST_GROUP(Trig){};

TEST(Trig, DoubleWithinTwoUlpOnJointRange) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> joint(-10.0, 10.0);
  LONGS_EQUAL(1, worst_double([&](int) { return joint(rng); }, 200000) <= 2);
}

TEST(Trig, DoubleWithinTwoUlpUpTo1e5AndNearQuadrantBoundaries) {
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> wide(-1e5, 1e5);
  std::uniform_int_distribution<int> k(-60000, 60000);
  std::uniform_real_distribution<double> tiny(-1e-9, 1e-9);
  // Near k*pi/2 the result is small and only a precise range reduction keeps 2 ulp.
  const std::int64_t near = worst_double([&](int) { return k(rng) * (M_PI / 2) + tiny(rng); }, 100000);
  const std::int64_t far = worst_double([&](int) { return wide(rng); }, 100000);
  CHECK_TRUE(near <= 2);
  CHECK_TRUE(far <= 2);
}

TEST(Trig, ExactAtZeroAndLibmBeyondRangeAndNaN) {
  double s, c;
  momenta::trig::sincos(0.0, s, c);
  DOUBLES_EQUAL(0.0, s, 0.0);
  DOUBLES_EQUAL(1.0, c, 0.0);
  momenta::trig::sincos(3e7, s, c);  // beyond 1e5: libm
  DOUBLES_EQUAL(std::sin(3e7), s, 0.0);
  DOUBLES_EQUAL(std::cos(3e7), c, 0.0);
  momenta::trig::sincos(std::nan(""), s, c);
  CHECK_TRUE(std::isnan(s) && std::isnan(c));
}

// A quiet NaN in, quiet NaNs out and no FE_INVALID (IEEE 754 6.2: operations on quiet NaNs
// signal nothing; only ordered comparisons do). The input is volatile so that the range
// test runs at run time at every optimisation level: with a constant NaN GCC -O1 folded
// the comparison away and only -O0 / the sanitizer build raised the flag (issue 13).
TEST(Trig, QuietNaNRaisesNoInvalidOperation) {
  volatile double nan_d = std::numeric_limits<double>::quiet_NaN();
  volatile float nan_f = std::numeric_limits<float>::quiet_NaN();
  double s = 0.0, c = 0.0;
  float sf = 0.0f, cf = 0.0f;
  std::feclearexcept(FE_ALL_EXCEPT);
  momenta::trig::sincos(static_cast<double>(nan_d), s, c);
  momenta::trig::sincos(static_cast<float>(nan_f), sf, cf);
  const bool invalid = std::fetestexcept(FE_INVALID) != 0;
  std::feclearexcept(FE_ALL_EXCEPT);
  CHECK_FALSE(invalid);
  CHECK_TRUE(std::isnan(s) && std::isnan(c) && std::isnan(sf) && std::isnan(cf));
}

TEST(Trig, FloatWithinTwoUlpOfCorrectlyRounded) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> joint(-1e4f, 1e4f);
  std::int32_t worst = 0;
  for (int i = 0; i < 200000; ++i) {
    const float x = i % 2 ? joint(rng) : joint(rng) * 1e-3f;
    float s, c;
    momenta::trig::sincos(x, s, c);
    const float rs = static_cast<float>(std::sin(static_cast<double>(x)));
    const float rc = static_cast<float>(std::cos(static_cast<double>(x)));
    // Values far below 1 are compared in absolute terms (1 float ulp at 1.0 = 1.2e-7).
    if (std::fabs(rs) > 1e-3f) worst = std::max(worst, ulp_distance<float, std::int32_t>(s, rs));
    else CHECK_TRUE(std::fabs(s - rs) <= 1.2e-7f);
    if (std::fabs(rc) > 1e-3f) worst = std::max(worst, ulp_distance<float, std::int32_t>(c, rc));
    else CHECK_TRUE(std::fabs(c - rc) <= 1.2e-7f);
  }
  CHECK_TRUE(worst <= 2);
}

namespace {

// The quadrant selection as it was before it became a table read (a switch on k mod 4),
// applied to the same reduction and kernel: the table must give the same bits in every
// quadrant, for negative k too (two's complement k & 3).
template <class T>
void sincos_by_switch(T x, T& s, T& c) {
  using R = momenta::trig::detail::Reduction<T>;
  const T shifted = x * R::kTwoOverPi + R::kShift;
  const T k = shifted - R::kShift;
  const T r = ((x - k * R::kP1) - k * R::kP2) - k * R::kP3;
  T sr, cr;
  momenta::trig::detail::sincos_kernel(r, sr, cr);
  switch (static_cast<int>(k) & 3) {
    case 0: s = sr; c = cr; break;
    case 1: s = cr; c = -sr; break;
    case 2: s = -sr; c = -cr; break;
    default: s = -cr; c = sr; break;
  }
}

template <class T, class Bits>
bool same_bits(T a, T b) {
  Bits ia, ib;
  std::memcpy(&ia, &a, sizeof a);
  std::memcpy(&ib, &b, sizeof b);
  return ia == ib;
}

// Angles in every quadrant: uniform over +-4 pi (k = -8..8, every residue mod 4, both
// signs) and within 1e-6 rad of each quadrant boundary (odd multiples of pi/4, where k
// changes), for double and float. Returns the number of angles checked per quadrant.
template <class T, class Bits>
void check_table_equals_switch(std::uint64_t seed, int (&per_quadrant)[4], int& differing) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> wide(-4.0 * M_PI, 4.0 * M_PI);
  std::uniform_int_distribution<int> boundary(-16, 15);
  std::uniform_real_distribution<double> near(-1e-6, 1e-6);
  for (int i = 0; i < 200000; ++i) {
    const double xd = i % 2 ? wide(rng) : (2 * boundary(rng) + 1) * (M_PI / 4) + near(rng);
    const T x = static_cast<T>(xd);
    T s, c, s_ref, c_ref;
    momenta::trig::sincos(x, s, c);
    sincos_by_switch(x, s_ref, c_ref);
    if (!same_bits<T, Bits>(s, s_ref) || !same_bits<T, Bits>(c, c_ref)) ++differing;
    using R = momenta::trig::detail::Reduction<T>;
    const int k = static_cast<int>((x * R::kTwoOverPi + R::kShift) - R::kShift);
    ++per_quadrant[static_cast<unsigned>(k) & 3u];
  }
}

}  // namespace

TEST(Trig, QuadrantTableGivesTheBitsOfTheFormerSwitchInEveryQuadrant) {
  int per_quadrant_d[4] = {0, 0, 0, 0}, per_quadrant_f[4] = {0, 0, 0, 0};
  int differing_d = 0, differing_f = 0;
  check_table_equals_switch<double, std::uint64_t>(11, per_quadrant_d, differing_d);
  check_table_equals_switch<float, std::uint32_t>(12, per_quadrant_f, differing_f);
  LONGS_EQUAL(0, differing_d);
  LONGS_EQUAL(0, differing_f);
  // every quadrant was exercised (about a quarter of the 200000 angles each)
  for (int q = 0; q < 4; ++q) {
    CHECK_TRUE(per_quadrant_d[q] > 40000);
    CHECK_TRUE(per_quadrant_f[q] > 40000);
  }
}
