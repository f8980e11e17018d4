// Momenta — saturating Q-format fixed-point scalar for core/ on FPU-less or
// single-precision targets.
//
//   momenta::Fixed<IntegerBits, FractionBits>   two's complement, 1 sign bit
//     1 + IntegerBits + FractionBits <= 32  ->  int32_t storage, int64_t intermediates
//     1 + IntegerBits + FractionBits <= 64  ->  int64_t storage, 128-bit intermediates
//                                               built from 32-bit halves (no __int128, so the
//                                               same code runs on Cortex-M)
//
//   value = raw * 2^-FractionBits
//   range      [-(2^(I+F) - 1), +(2^(I+F) - 1)] * 2^-F   (symmetric: -x never overflows)
//   resolution 2^-F
//
//   alias     storage  range                  resolution       use
//   Q15_16    int32    +-32767.99998          1.526e-5         signals: torques, residuals,
//                                                              velocities, thresholds
//   Q31_32    int64    +-2147483647.99999999  2.328e-10        integrator / filter states,
//                                                              products of small gains
//
// Arithmetic (every operation saturates; none is undefined for any input):
//   + - : exact unless the result leaves the range -> clipped to the rail.
//   *   : exact product in the wide type, rounded to nearest (32-bit types: ties towards
//         +inf; 64-bit types: ties away from zero), clipped. Error <= 0.5 LSB per multiply.
//   /   : rounded to nearest (ties away from zero), clipped; x/0 -> +-rail (0/0 -> 0),
//         counted as a saturation. Cost: the 32-bit types use one native 64/64 division;
//         the 64-bit types one 64/64 division when the dividend's raw·2^F fits 64 bits
//         (|x| < 1 for Q31_32), else a bit-serial loop over its significant bits (~70-100
//         iterations): avoid division in Q31_32 hot paths (precompute 1/x).
//   unary - : exact (symmetric range).
//   sqrt: from the exact integer root of the wide radicand, rounded: error <= 0.5 LSB;
//         negative argument -> 0 and a saturation event.
//   exp, sin, cos: polynomial in the type's own arithmetic (no double anywhere), errors
//         stated at the functions and measured in tests/core/fixed_point.
//
// Saturation is reported two ways:
//   1. the rails: a clipped value is exactly +-max, and isfinite(x) is false at the rails,
//      so every core/ class that already checks its inputs with scalar::isfinite() also
//      rejects saturated fixed-point inputs (kNonFiniteInput) — "the rails are infinities";
//   2. a sticky saturation flag, set by any clipping operation of any Fixed type and by
//      converting a NaN/Inf/out-of-range double. It is one program-wide flag (core/ runs in
//      one control thread and has no allocation, so there is no per-object context to
//      carry it): read and clear it once per cycle with take_saturation_fault(), which
//      returns fault::kFixedPointSaturation or 0, and OR the result into the FaultWord.
//
// Conversions: from integers implicitly (exact, saturating); from double/float only
// explicitly (round to nearest; NaN -> -rail, +-Inf -> +-rail, all flagged), so `Q15_16 x =
// 0.5;` does not compile and a double literal can never be truncated silently. To double/
// float explicitly (exact for Q15_16 in double). Between Fixed types explicitly (rounded,
// saturating). A conversion from double at run time is double arithmetic (soft-float on a
// Cortex-M4F): convert parameters once, at configuration; the per-cycle paths of core/
// need none (checked: the detector/isolator cycle in Q15_16/Q31_32 for cortex-m4f links
// no __aeabi_d* routine).
//
// Eigen: Eigen::NumTraits is specialised below, so Eigen::Matrix<Fixed, N, M> works for
// the coefficient-wise operations, fixed-size products, norm() (via the ADL sqrt below) and
// cast<>(). Generated robot models run with Fixed too: they construct constants with
// S(double) and call sin/cos unqualified, which ADL finds in namespace momenta.
//
// Include order: core/ calls momenta::scalar::abs(...) etc. with a qualified name, which
// C++ looks up where the template is *defined*; include this header before any core/
// header you instantiate with a Fixed scalar (every Momenta header that is meant for Fixed
// includes it itself).
//
// No heap, no exceptions, no I/O. constexpr where the C++17 rules allow; a constexpr
// evaluation that saturates is a compile error (it writes the flag), which is deliberate.
#pragma once

#include <cstdint>
#include <limits>
#include <type_traits>

#include <Eigen/Core>

#include <momenta/faults.h>
#include <momenta/scalar.h>

namespace momenta {

namespace fixed_point {

// The program-wide sticky saturation flag (see the header comment).
inline bool g_saturated = false;

inline void note_saturation() { g_saturated = true; }
inline bool saturation_occurred() { return g_saturated; }
inline void clear_saturation() { g_saturated = false; }
// Read and clear: fault::kFixedPointSaturation if any Fixed operation clipped since the
// last call, else 0. Cannot fail.
inline std::uint32_t take_saturation_fault() {
  const bool s = g_saturated;
  g_saturated = false;
  return s ? fault::kFixedPointSaturation : 0u;
}

namespace detail {

// Unsigned 128-bit value as two 64-bit halves: the wide intermediate of the int64 types.
struct U128 {
  std::uint64_t hi;
  std::uint64_t lo;
};

constexpr U128 mul_u64(std::uint64_t a, std::uint64_t b) {
  const std::uint64_t a0 = a & 0xFFFFFFFFu, a1 = a >> 32;
  const std::uint64_t b0 = b & 0xFFFFFFFFu, b1 = b >> 32;
  const std::uint64_t p00 = a0 * b0, p01 = a0 * b1, p10 = a1 * b0, p11 = a1 * b1;
  const std::uint64_t mid = (p00 >> 32) + (p01 & 0xFFFFFFFFu) + (p10 & 0xFFFFFFFFu);
  U128 r{p11 + (p01 >> 32) + (p10 >> 32) + (mid >> 32), (mid << 32) | (p00 & 0xFFFFFFFFu)};
  return r;
}

constexpr U128 add_u128(U128 a, std::uint64_t b) {
  U128 r{a.hi, a.lo + b};
  r.hi += static_cast<std::uint64_t>(r.lo < a.lo);  // the carry as 0/1, not a branch
  return r;
}

// a >> s, 0 < s < 64
constexpr U128 shr_u128(U128 a, int s) {
  return U128{a.hi >> s, (a.lo >> s) | (a.hi << (64 - s))};
}
// a << s, 0 < s < 64
constexpr U128 shl_u128(U128 a, int s) {
  return U128{(a.hi << s) | (a.lo >> (64 - s)), a.lo << s};
}
constexpr bool less_u128(U128 a, U128 b) { return a.hi < b.hi || (a.hi == b.hi && a.lo < b.lo); }
constexpr U128 sub_u128(U128 a, U128 b) {
  U128 r{a.hi - b.hi, a.lo - b.lo};
  if (a.lo < b.lo) --r.hi;
  return r;
}

// n / d for d != 0: native 64-bit division when n fits in 64 bits, else restoring
// division over the significant bits of n only (at most 128 - clz iterations); quotient
// clipped to 64 bits (*overflow set); the remainder is returned through rem.
constexpr std::uint64_t div_u128(U128 n, std::uint64_t d, std::uint64_t* rem, bool* overflow) {
  *overflow = false;
  if (n.hi == 0) {
    *rem = n.lo % d;
    return n.lo / d;
  }
  if (n.hi >= d) {  // the quotient needs more than 64 bits
    *overflow = true;
    *rem = 0;
    return ~std::uint64_t{0};
  }
  int top = 127;
  while (((n.hi >> (top - 64)) & 1u) == 0u) --top;  // n.hi != 0: stops at >= 64
  U128 r{0, 0};
  std::uint64_t q = 0;
  const U128 dd{0, d};
  for (int i = top; i >= 0; --i) {
    r = shl_u128(r, 1);
    r.lo |= i >= 64 ? (n.hi >> (i - 64)) & 1u : (n.lo >> i) & 1u;
    q <<= 1;  // n.hi < d bounds the quotient to 64 bits: no bit is lost
    if (!less_u128(r, dd)) {
      r = sub_u128(r, dd);
      q |= 1u;
    }
  }
  *rem = r.lo;
  return q;
}

// floor(sqrt(n)) of a 128-bit radicand (bit-by-bit, 64 iterations).
constexpr std::uint64_t isqrt_u128(U128 n) {
  U128 rem{0, 0};
  U128 root{0, 0};
  for (int i = 63; i >= 0; --i) {
    // bring down the next two bits
    rem = shl_u128(rem, 2);
    const std::uint64_t two = i >= 32 ? (n.hi >> (2 * (i - 32))) & 3u : (n.lo >> (2 * i)) & 3u;
    rem.lo |= two;
    root = shl_u128(root, 1);
    const U128 trial = add_u128(shl_u128(root, 1), 1u);  // 2*root + 1
    if (!less_u128(rem, trial)) {
      rem = sub_u128(rem, trial);
      root.lo |= 1u;
    }
  }
  return root.lo;
}

constexpr std::uint64_t isqrt_u64(std::uint64_t n) {
  std::uint64_t rem = 0, root = 0;
  for (int i = 31; i >= 0; --i) {
    rem = (rem << 2) | ((n >> (2 * i)) & 3u);
    root <<= 1;
    const std::uint64_t trial = (root << 1) | 1u;
    if (rem >= trial) {
      rem -= trial;
      root |= 1u;
    }
  }
  return root;
}

}  // namespace detail
}  // namespace fixed_point

template <int IntegerBits, int FractionBits>
class Fixed {
  static_assert(IntegerBits >= 0, "IntegerBits must be >= 0");
  static_assert(FractionBits >= 1, "FractionBits must be >= 1");
  static_assert(1 + IntegerBits + FractionBits <= 64, "at most 64 bits");

 public:
  static constexpr int kIntegerBits = IntegerBits;
  static constexpr int kFractionBits = FractionBits;
  static constexpr int kTotalBits = 1 + IntegerBits + FractionBits;
  static constexpr bool kWide = kTotalBits > 32;
  using Raw = std::conditional_t<kWide, std::int64_t, std::int32_t>;

  static constexpr Raw kRawMax =
      static_cast<Raw>((std::uint64_t{1} << (IntegerBits + FractionBits)) - 1u);
  static constexpr Raw kRawMin = static_cast<Raw>(-kRawMax);
  // Resolution (one LSB) and largest magnitude, as doubles for documentation and tests.
  static constexpr double kResolution = 1.0 / static_cast<double>(std::uint64_t{1} << FractionBits);
  static constexpr double kMax = static_cast<double>(kRawMax) * kResolution;

  constexpr Fixed() : raw_(0) {}

  // Integers: implicit, exact inside the range, saturating outside.
  template <class T, std::enable_if_t<std::is_integral<T>::value, int> = 0>
  constexpr Fixed(T v) : raw_(from_integer(v)) {}  // NOLINT(google-explicit-constructor)

  // Floating point: explicit only; round half away from zero; NaN -> -rail, beyond the
  // range -> rail (both flagged).
  template <class T, std::enable_if_t<std::is_floating_point<T>::value, int> = 0>
  constexpr explicit Fixed(T v) : raw_(from_floating(static_cast<double>(v))) {}

  // Other Q formats: explicit, rounded to nearest, saturating.
  template <int I2, int F2>
  constexpr explicit Fixed(Fixed<I2, F2> other) : raw_(from_other<I2, F2>(other.raw())) {}

  static constexpr Fixed from_raw(Raw r) {
    Fixed f;
    f.raw_ = r;
    return f;
  }
  constexpr Raw raw() const { return raw_; }

  static constexpr Fixed max() { return from_raw(kRawMax); }
  static constexpr Fixed lowest() { return from_raw(kRawMin); }
  static constexpr Fixed epsilon() { return from_raw(1); }

  constexpr double to_double() const { return static_cast<double>(raw_) * kResolution; }
  constexpr float to_float() const {
    return static_cast<float>(raw_) * static_cast<float>(kResolution);
  }
  constexpr explicit operator double() const { return to_double(); }
  constexpr explicit operator float() const { return to_float(); }

  // True at either rail: the value is, or may stem from, a clipped result.
  constexpr bool at_rail() const { return raw_ == kRawMax || raw_ == kRawMin; }

  // ---- arithmetic (hidden friends: found by ADL, integers convert implicitly) ----
  friend constexpr Fixed operator+(Fixed a, Fixed b) { return from_raw(add_raw(a.raw_, b.raw_)); }
  friend constexpr Fixed operator-(Fixed a, Fixed b) {
    return from_raw(add_raw(a.raw_, static_cast<Raw>(-b.raw_)));
  }
  friend constexpr Fixed operator-(Fixed a) { return from_raw(static_cast<Raw>(-a.raw_)); }
  friend constexpr Fixed operator+(Fixed a) { return a; }
  friend constexpr Fixed operator*(Fixed a, Fixed b) { return from_raw(mul_raw(a.raw_, b.raw_)); }
  friend constexpr Fixed operator/(Fixed a, Fixed b) { return from_raw(div_raw(a.raw_, b.raw_)); }

  constexpr Fixed& operator+=(Fixed b) { return *this = *this + b; }
  constexpr Fixed& operator-=(Fixed b) { return *this = *this - b; }
  constexpr Fixed& operator*=(Fixed b) { return *this = *this * b; }
  constexpr Fixed& operator/=(Fixed b) { return *this = *this / b; }

  friend constexpr bool operator==(Fixed a, Fixed b) { return a.raw_ == b.raw_; }
  friend constexpr bool operator!=(Fixed a, Fixed b) { return a.raw_ != b.raw_; }
  friend constexpr bool operator<(Fixed a, Fixed b) { return a.raw_ < b.raw_; }
  friend constexpr bool operator<=(Fixed a, Fixed b) { return a.raw_ <= b.raw_; }
  friend constexpr bool operator>(Fixed a, Fixed b) { return a.raw_ > b.raw_; }
  friend constexpr bool operator>=(Fixed a, Fixed b) { return a.raw_ >= b.raw_; }

  // x * 2^k, saturating; right shifts (k < 0) round to nearest (ties towards +inf).
  constexpr Fixed scaled_by_pow2(int k) const {
    if (k >= 0) {
      Raw r = raw_;
      for (int i = 0; i < k && r != 0 && r != kRawMax && r != kRawMin; ++i) r = add_raw(r, r);
      return from_raw(r);
    }
    const int s = -k;
    if (s >= kTotalBits) return Fixed();
    const std::int64_t w = static_cast<std::int64_t>(raw_);
    const std::int64_t q = (w >> s) + ((w >> (s - 1)) & 1);
    return from_raw(static_cast<Raw>(q));
  }

  // The integer part rounded towards -inf (floor), as an int.
  constexpr std::int64_t floor_to_int() const {
    return static_cast<std::int64_t>(raw_) >> FractionBits;  // arithmetic shift
  }

 private:
  template <int, int>
  friend class Fixed;

  static constexpr Raw saturate(bool positive) {
    fixed_point::note_saturation();
    return positive ? kRawMax : kRawMin;
  }

  static constexpr Raw clip64(std::int64_t w) {
    if (w > static_cast<std::int64_t>(kRawMax)) return saturate(true);
    if (w < static_cast<std::int64_t>(kRawMin)) return saturate(false);
    return static_cast<Raw>(w);
  }

  static constexpr Raw add_raw(Raw a, Raw b) {
    if constexpr (!kWide) {
      return clip64(static_cast<std::int64_t>(a) + static_cast<std::int64_t>(b));
    } else {
      // wrap in unsigned arithmetic, then detect signed overflow from the signs
      const std::int64_t s = static_cast<std::int64_t>(static_cast<std::uint64_t>(a) +
                                                       static_cast<std::uint64_t>(b));
      // signed overflow iff a and b agree in sign and s does not: one test, no short-circuit
      // branch on the operands' signs (constant time unless it saturates)
      if (((a ^ s) & (b ^ s)) < 0) return saturate(a >= 0);
      return clip64(s);
    }
  }

  template <class T>
  static constexpr Raw from_integer(T v) {
    constexpr std::int64_t kIntMax = static_cast<std::int64_t>(kRawMax) >> FractionBits;
    if constexpr (std::is_signed<T>::value) {
      const std::int64_t s = static_cast<std::int64_t>(v);
      if (s > kIntMax) return saturate(true);
      if (s < -kIntMax) return saturate(false);
      return static_cast<Raw>(s * (std::int64_t{1} << FractionBits));
    } else {
      const std::uint64_t u = static_cast<std::uint64_t>(v);
      if (u > static_cast<std::uint64_t>(kIntMax)) return saturate(true);
      return static_cast<Raw>(u << FractionBits);
    }
  }

  static constexpr Raw from_floating(double v) {
    if (!(v == v)) return saturate(false);  // NaN
    // 2^(I+F) and the scaling 2^F are exact doubles; so is the +-0.5 rounding for the
    // 32-bit types. Beyond the range (including +-Inf) -> rail.
    constexpr double kLimit = static_cast<double>(std::uint64_t{1} << (IntegerBits + FractionBits));
    const double scaled = v * static_cast<double>(std::uint64_t{1} << FractionBits);
    const double rounded = scaled >= 0.0 ? scaled + 0.5 : scaled - 0.5;  // half away from 0
    if (rounded >= kLimit) return saturate(true);
    if (rounded <= -kLimit) return saturate(false);
    return clip64(static_cast<std::int64_t>(rounded));  // truncation after +-0.5
  }

  template <int I2, int F2>
  static constexpr Raw from_other(typename Fixed<I2, F2>::Raw r2) {
    const std::int64_t r = static_cast<std::int64_t>(r2);
    if constexpr (F2 > FractionBits) {
      constexpr int s = F2 - FractionBits;
      const std::int64_t q = (r >> s) + ((r >> (s - 1)) & 1);  // nearest, no overflow
      return clip64(q);
    } else {
      constexpr int s = FractionBits - F2;
      const std::int64_t lim = static_cast<std::int64_t>(kRawMax) >> s;
      if (r > lim) return saturate(true);
      if (r < -lim) return saturate(false);
      return static_cast<Raw>(r * (std::int64_t{1} << s));
    }
  }

  // |a| without a branch on the sign (constant time on cores without a conditional select,
  // e.g. the Cortex-M3: the cycle's instruction count must not depend on the data):
  // m = a >> 63 is all ones for a < 0, and (a ^ m) - m = -a then, a otherwise.
  static constexpr std::uint64_t sign_mask(Raw a) {
    return static_cast<std::uint64_t>(static_cast<std::int64_t>(a) >> 63);
  }
  static constexpr std::uint64_t magnitude(Raw a) {
    const std::uint64_t m = sign_mask(a);
    return (static_cast<std::uint64_t>(static_cast<std::int64_t>(a)) ^ m) - m;
  }

  static constexpr Raw mul_raw(Raw a, Raw b) {
    if constexpr (!kWide) {
      const std::int64_t p = static_cast<std::int64_t>(a) * static_cast<std::int64_t>(b);
      // nearest, ties towards +inf (arithmetic shift, as C++20 guarantees)
      return clip64((p + (std::int64_t{1} << (FractionBits - 1))) >> FractionBits);
    } else {
      // the sign as a mask, applied without a branch (magnitude() above)
      const std::uint64_t neg = sign_mask(a) ^ sign_mask(b);
      using namespace fixed_point::detail;
      U128 p = mul_u64(magnitude(a), magnitude(b));
      p = add_u128(p, std::uint64_t{1} << (FractionBits - 1));  // magnitude: ties away from 0
      const U128 q = shr_u128(p, FractionBits);
      if (q.hi != 0 || q.lo > static_cast<std::uint64_t>(kRawMax)) return saturate(neg == 0);
      return static_cast<Raw>(static_cast<std::int64_t>((q.lo ^ neg) - neg));
    }
  }

  static constexpr Raw div_raw(Raw a, Raw b) {
    if (b == 0) {
      if (a == 0) {
        fixed_point::note_saturation();
        return 0;
      }
      return saturate(a > 0);
    }
    const bool neg = (a < 0) != (b < 0);
    const std::uint64_t ua = magnitude(a), ub = magnitude(b);
    std::uint64_t q = 0, rem = 0;
    if constexpr (!kWide) {
      const std::uint64_t n = ua << FractionBits;  // < 2^62
      q = n / ub;
      rem = n % ub;
    } else {
      using namespace fixed_point::detail;
      bool overflow = false;
      q = div_u128(shl_u128(U128{0, ua}, FractionBits), ub, &rem, &overflow);
      if (overflow) return saturate(!neg);
    }
    if (rem >= ub - rem) ++q;  // 2*rem >= ub, overflow-free: nearest, ties away from zero
    if (q > static_cast<std::uint64_t>(kRawMax)) return saturate(!neg);
    const Raw m = static_cast<Raw>(q);
    return neg ? static_cast<Raw>(-m) : m;
  }

  Raw raw_;
};

using Q15_16 = Fixed<15, 16>;
using Q31_32 = Fixed<31, 32>;

template <class S>
struct is_fixed_point : std::false_type {};
template <int I, int F>
struct is_fixed_point<Fixed<I, F>> : std::true_type {};

namespace fixed_point {
// Saturation fault of a cycle computed in scalar S: the sticky flag for Fixed types (read
// and cleared), always 0 for float/double. Cannot fail.
template <class S>
inline std::uint32_t take_saturation_fault_for() {
  if constexpr (is_fixed_point<S>::value) {
    return take_saturation_fault();
  } else {
    return 0u;
  }
}
}  // namespace fixed_point

// ---- functions found by ADL (Eigen's numext, generated models' sin/cos) ----
// Templates on purpose: deduction never converts, so an unqualified abs(int) or
// abs(double) elsewhere in namespace momenta cannot silently pick these.

// Without a branch on the sign (constant time: see Fixed::magnitude); |rail| is the rail.
template <int I, int F>
constexpr Fixed<I, F> abs(Fixed<I, F> x) {
  using Raw = typename Fixed<I, F>::Raw;
  const std::uint64_t m = static_cast<std::uint64_t>(static_cast<std::int64_t>(x.raw()) >> 63);
  return Fixed<I, F>::from_raw(static_cast<Raw>((static_cast<std::uint64_t>(static_cast<std::int64_t>(x.raw())) ^ m) - m));
}

// false at the rails (+-max act as +-infinity; a clipped value is never "finite").
template <int I, int F>
constexpr bool isfinite(Fixed<I, F> x) {
  return !x.at_rail();
}

// Rounded to nearest from the exact integer square root of raw * 2^F: error <= 0.5 LSB.
// x < 0 -> 0 and a saturation event.
template <int I, int F>
constexpr Fixed<I, F> sqrt(Fixed<I, F> x) {
  using T = Fixed<I, F>;
  using namespace fixed_point::detail;
  if (x.raw() < 0) {
    fixed_point::note_saturation();
    return T();
  }
  if (x.at_rail()) return x;  // sqrt(inf) = inf; keep the rail visible
  const U128 n = shl_u128(U128{0, static_cast<std::uint64_t>(x.raw())}, F);
  std::uint64_t s = 0;
  if constexpr (I + 2 * F < 64) {
    s = isqrt_u64(n.lo);
  } else {
    s = isqrt_u128(n);
  }
  const U128 rem = sub_u128(n, mul_u64(s, s));
  if (rem.hi != 0 || rem.lo > s) ++s;  // n - s^2 > s  <=>  (s + 1/2)^2 < n
  return T::from_raw(static_cast<typename T::Raw>(s));
}

// exp(x) = 2^k exp(r), x = k ln2 + r, r in [0, ln2); exp(r) by its Taylor series in the
// type's own arithmetic (14 terms: truncation < 1e-15; multiplies only, no division). Results beyond the range clip
// (flagged); results below half an LSB are 0 (underflow, not a saturation).
// Error: measured worst 1.9 LSB·(1 + e^x) for Q15_16 on [-10, 10] and 5.5 LSB·(1 + e^x)
// for Q31_32 on [-20, 20] (the 2^k scaling amplifies the LSB error of exp(r));
// tests/core/fixed_point asserts 2 LSB + 3e-5·e^x and 2 LSB + 1e-8·e^x.
template <int I, int F>
constexpr Fixed<I, F> exp(Fixed<I, F> x) {
  using T = Fixed<I, F>;
  static_assert(I >= 1, "exp needs at least one integer bit");
  constexpr T kLn2 = T(0.69314718055994530942);
  constexpr T kInvLn2 = T(1.44269504088896340736);
  if (!isfinite(x)) {
    if (x.raw() > 0) {
      fixed_point::note_saturation();
      return T::max();
    }
    return T();
  }
  std::int64_t k = (x * kInvLn2).floor_to_int();
  T r = x - T(k) * kLn2;
  if (k > I) {  // 2^k alone is beyond the range
    fixed_point::note_saturation();
    return T::max();
  }
  if (k < -(F + 1)) return T();  // below half an LSB
  while (r.raw() < 0) {
    r += kLn2;
    --k;
  }
  while (r >= kLn2) {
    r -= kLn2;
    ++k;
  }
  // Horner: 1 + r(1 + r/2(1 + r/3(...))), the 1/n as constants (no division at run time)
  constexpr T kInv[15] = {T(0),        T(1.0),      T(1.0 / 2),  T(1.0 / 3),  T(1.0 / 4),
                          T(1.0 / 5),  T(1.0 / 6),  T(1.0 / 7),  T(1.0 / 8),  T(1.0 / 9),
                          T(1.0 / 10), T(1.0 / 11), T(1.0 / 12), T(1.0 / 13), T(1.0 / 14)};
  T acc = T(1);
  for (int n = 14; n >= 1; --n) acc = T(1) + (r * acc) * kInv[n];
  return acc.scaled_by_pow2(static_cast<int>(k));
}

// sin over one period after reduction y = x - 2 pi round(x / 2 pi) and folding into
// [-pi/2, pi/2]; odd Taylor series to y^17 (truncation < 3e-11; multiplies only). The reduction costs
// about |round(x / 2 pi)| * 0.5 LSB: meant for angles (|x| <= a few turns).
// Error: measured worst 2.3 LSB (Q15_16) and 2.2 LSB (Q31_32) on [-4 pi, 4 pi]; the tests
// assert 3 LSB.
template <int I, int F>
constexpr Fixed<I, F> sin(Fixed<I, F> x) {
  using T = Fixed<I, F>;
  static_assert(I >= 3, "sin needs pi representable (at least 3 integer bits)");
  constexpr T kPi = T(3.14159265358979323846);
  constexpr T kHalfPi = T(1.57079632679489661923);
  constexpr T kTwoPi = T(6.28318530717958647692);
  constexpr T kInvTwoPi = T(0.15915494309189533577);
  const std::int64_t k = (x * kInvTwoPi + T(1) / T(2)).floor_to_int();
  T y = x - T(k) * kTwoPi;
  if (y > kHalfPi) y = kPi - y;
  if (y < -kHalfPi) y = -kPi - y;
  const T y2 = y * y;
  // y (1 - y^2/(2*3) (1 - y^2/(4*5) (1 - ... (1 - y^2/(16*17))))), 1/(n(n+1)) as constants
  constexpr T kInv[8] = {T(1.0 / 6),   T(1.0 / 20),  T(1.0 / 42),  T(1.0 / 72),
                         T(1.0 / 110), T(1.0 / 156), T(1.0 / 210), T(1.0 / 272)};
  T acc = T(1);
  for (int i = 7; i >= 0; --i) acc = T(1) - (y2 * acc) * kInv[i];
  return y * acc;
}

template <int I, int F>
constexpr Fixed<I, F> cos(Fixed<I, F> x) {
  constexpr Fixed<I, F> kHalfPi = Fixed<I, F>(1.57079632679489661923);
  return sin(x + kHalfPi);
}

// ---- the momenta::scalar overloads core/ calls (scalar.h) ----
// scalar::from_double<S>(x) needs no overload: its static_cast<S>(x) is Fixed's explicit
// rounding, saturating constructor. scalar::min/max work through operator<.
namespace scalar {
template <int I, int F>
constexpr Fixed<I, F> abs(Fixed<I, F> x) {
  return ::momenta::abs(x);
}
template <int I, int F>
constexpr Fixed<I, F> sqrt(Fixed<I, F> x) {
  return ::momenta::sqrt(x);
}
template <int I, int F>
constexpr Fixed<I, F> exp(Fixed<I, F> x) {
  return ::momenta::exp(x);
}
template <int I, int F>
constexpr bool isfinite(Fixed<I, F> x) {
  return ::momenta::isfinite(x);
}
}  // namespace scalar

}  // namespace momenta

// ---- Eigen ----
namespace Eigen {
template <int I, int F>
struct NumTraits<momenta::Fixed<I, F>> : GenericNumTraits<momenta::Fixed<I, F>> {
  using T = momenta::Fixed<I, F>;
  using Real = T;
  using NonInteger = T;
  using Nested = T;
  using Literal = T;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,  // the default constructor zeroes
    ReadCost = 1,
    AddCost = 2,
    MulCost = T::kWide ? 8 : 3
  };
  static constexpr T epsilon() { return T::epsilon(); }
  // isApprox()/isMuchSmallerThan(): a few LSB relative is all Q-format can promise.
  static constexpr T dummy_precision() { return T::from_raw(16); }
  static constexpr T highest() { return T::max(); }
  static constexpr T lowest() { return T::lowest(); }
  static constexpr T infinity() { return T::max(); }
  static constexpr T quiet_NaN() { return T::lowest(); }
  static constexpr int digits10() { return static_cast<int>((F * 30103) / 100000); }
  static constexpr int digits() { return I + F; }
  static constexpr int min_exponent() { return -F; }
  static constexpr int max_exponent() { return I; }
};
}  // namespace Eigen
