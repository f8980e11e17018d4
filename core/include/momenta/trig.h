// Momenta — sin and cos of one angle together, for the generated robot models.
//
// Every generated function starts with the sine and cosine of each joint angle it needs
// (codegen emits one momenta::trig::sincos call per joint). For double and float this is a
// short kernel (Cody-Waite range reduction by pi/2, then Taylor polynomials on [-pi/4, pi/4],
// the quadrant by a table read: no branch for |x| within the reduction's range) that is
// several times cheaper than two libm calls and keeps no state;
// any other scalar type (e.g. a fixed-point type) falls back to its own sin/cos found by
// argument-dependent lookup.
//
// Accuracy (tests/core/trig/test_trig.cpp): double within 2 ulp of std::sin/std::cos on
// |x| <= 1e5 rad (the polynomial truncation error is below 1e-18, the reduction keeps
// ~2^-100 of pi/2 for |k| < 2^20); beyond 1e5 rad it calls std::sin/std::cos. float
// within 2 ulp of the correctly rounded value on |x| <= 1e4, libm beyond.
#pragma once

#include <cfloat>
#include <cmath>

namespace momenta {
namespace trig {

// The round-to-nearest shift below needs every operation rounded to its own type.
static_assert(FLT_EVAL_METHOD == 0, "momenta::trig needs FLT_EVAL_METHOD == 0 (no excess precision)");

namespace detail {
// sin(r), cos(r) for |r| <= pi/4 from Taylor series: the first omitted terms are
// r^19/19! < 1.3e-19 (sin) and r^18/18! < 2.1e-18 (cos).
inline void sincos_kernel(double r, double& s, double& c) {
  const double r2 = r * r;
  s = r + r * r2 * (-1.0 / 6 + r2 * (1.0 / 120 + r2 * (-1.0 / 5040 + r2 * (1.0 / 362880 +
      r2 * (-1.0 / 39916800 + r2 * (1.0 / 6227020800 + r2 * (-1.0 / 1307674368000 +
      r2 * (1.0 / 355687428096000))))))));
  c = 1.0 + r2 * (-0.5 + r2 * (1.0 / 24 + r2 * (-1.0 / 720 + r2 * (1.0 / 40320 +
      r2 * (-1.0 / 3628800 + r2 * (1.0 / 479001600 + r2 * (-1.0 / 87178291200 +
      r2 * (1.0 / 20922789888000))))))));
}
inline void sincos_kernel(float r, float& s, float& c) {
  const float r2 = r * r;  // omitted terms: r^11/11! < 1.8e-9, r^10/10! < 2.5e-8 * r^0 ... below float eps
  s = r + r * r2 * (-1.0f / 6 + r2 * (1.0f / 120 + r2 * (-1.0f / 5040 + r2 * (1.0f / 362880))));
  c = 1.0f + r2 * (-0.5f + r2 * (1.0f / 24 + r2 * (-1.0f / 720 + r2 * (1.0f / 40320 +
      r2 * (-1.0f / 3628800)))));
}
// Rotate (sin r, cos r) by quadrant q * pi/2: sin(r + q pi/2) and cos(r + q pi/2) are
// sr, cr, -sr, -cr read cyclically, sin from index q mod 4 and cos one step on
// (cos(x) = sin(x + pi/2)). A table read, not a branch: the same instructions in every
// quadrant (constant time, issue 10 item 5: a joint crossing a multiple of pi/4 does not
// change the cycle's count). The values are the kernel's own or their exact negations, so
// the bits are those of the former switch (tests/core/trig: every quadrant, against it).
template <class T>
inline void by_quadrant(int q, T sr, T cr, T& s, T& c) {
  const T cyclic[4] = {sr, cr, -sr, -cr};
  const unsigned i = static_cast<unsigned>(q) & 3u;  // two's complement: q mod 4 also for q < 0
  s = cyclic[i];
  c = cyclic[(i + 1u) & 3u];
}
}  // namespace detail

namespace detail {
// Cody–Waite reduction constants per type: beyond kLimit (and for NaN/Inf) libm is used;
// adding and subtracting kShift = 1.5 * 2^(mantissa bits) rounds to the nearest integer;
// pi/2 = kP1 + kP2 + kP3, split so that the leading products k * kP are exact.
template <class T>
struct Reduction;
// double: the shift is exact for |k| < 2^51; kP1 and kP2 have trailing zero bits, so k*kP1
// and k*kP2 are exact for |k| < 2^20.
template <>
struct Reduction<double> {
  static constexpr double kLimit = 1e5;
  static constexpr double kTwoOverPi = 0.63661977236758134308;
  static constexpr double kShift = 6755399441055744.0;  // 1.5 * 2^52
  static constexpr double kP1 = 1.5707963267341256141e+00;
  static constexpr double kP2 = 6.07710050630396597660e-11;
  static constexpr double kP3 = 2.02226624879595063154e-21;
};
template <>
struct Reduction<float> {
  static constexpr float kLimit = 1e4f;
  static constexpr float kTwoOverPi = 0.636619772f;
  static constexpr float kShift = 12582912.0f;  // 1.5 * 2^23
  static constexpr float kP1 = 1.5703125f;       // 8 significant bits: k*P1 exact
  static constexpr float kP2 = 4.83751297e-04f;  // next bits of pi/2
  static constexpr float kP3 = 7.54978995e-08f;
};

// One algorithm for double and float, in the type's own arithmetic: k = nearest integer to
// x * 2/pi, r = x - k pi/2 (three parts), the kernel on r, rotated by k's quadrant.
template <class T>
inline void sincos_reduced(T x, T& s, T& c) {
  using R = Reduction<T>;
  // islessequal: a quiet comparison. `fabs(x) <= limit` is an ordered comparison, which
  // raises FE_INVALID for a NaN x (IEEE 754 5.11; C11 F.9.3); at -O1 GCC folded it for
  // constant NaNs and only the -O0 / sanitizer builds saw the flag (issue 13).
  if (!std::islessequal(std::fabs(x), R::kLimit)) {  // also NaN/Inf: libm gives NaN (quietly)
    s = std::sin(x);
    c = std::cos(x);
    return;
  }
  const T shifted = x * R::kTwoOverPi + R::kShift;
  const T k = shifted - R::kShift;
  const T r = ((x - k * R::kP1) - k * R::kP2) - k * R::kP3;
  T sr, cr;
  sincos_kernel(r, sr, cr);
  by_quadrant(static_cast<int>(k), sr, cr, s, c);
}
}  // namespace detail

inline void sincos(double x, double& s, double& c) { detail::sincos_reduced(x, s, c); }
inline void sincos(float x, float& s, float& c) { detail::sincos_reduced(x, s, c); }

// Any other scalar: its own sin and cos, found by argument-dependent lookup.
template <class S>
inline void sincos(const S& x, S& s, S& c) {
  using std::cos;
  using std::sin;
  s = sin(x);
  c = cos(x);
}

}  // namespace trig
}  // namespace momenta
