// Momenta — input checks shared by the residuals, estimators and detectors of core/.
//
// Every check inspects all coefficients (no early exit), so a cycle costs the same whether
// the input is good or bad. Checks never do arithmetic on a value before it is known to be
// finite, so a NaN/Inf input raises no floating-point exception either.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <type_traits>

#include <momenta/fixed_point.h>  // first: Fixed's scalar:: overloads bind here
#include <momenta/scalar.h>

namespace momenta {
namespace checks {

// True when every coefficient of a fixed-size vector is finite. For IEEE-754 double and
// float from the bits (no floating-point operation, so no exception, and fewer
// instructions per coefficient than an FPU compare on a Cortex-M: load, and, add, or): the
// exponent field is all ones exactly for Inf and NaN, so adding one unit of the exponent's
// lowest bit carries into the sign position (bit 31 of the high word) exactly for those.
template <class V>
bool all_finite(const V& v) {
  using S = typename V::Scalar;
  constexpr int kN = static_cast<int>(V::RowsAtCompileTime);
  if constexpr (std::is_same<S, double>::value && std::numeric_limits<double>::is_iec559) {
    std::uint32_t over = 0u;
    for (int i = 0; i < kN; ++i) {
      const double x = v(i);
      std::uint64_t bits;
      std::memcpy(&bits, &x, sizeof bits);
      over |= (static_cast<std::uint32_t>(bits >> 32u) & 0x7ff00000u) + 0x00100000u;
    }
    return (over & 0x80000000u) == 0u;
  } else if constexpr (std::is_same<S, float>::value && std::numeric_limits<float>::is_iec559) {
    std::uint32_t over = 0u;
    for (int i = 0; i < kN; ++i) {
      const float x = v(i);
      std::uint32_t bits;
      std::memcpy(&bits, &x, sizeof bits);
      over |= (bits & 0x7f800000u) + 0x00800000u;
    }
    return (over & 0x80000000u) == 0u;
  } else {
    bool ok = true;
    for (int i = 0; i < kN; ++i) ok = scalar::isfinite(v(i)) && ok;
    return ok;
  }
}

// A sample time is usable when it is finite and strictly positive.
template <class S>
bool sample_time_ok(S dt_s) {
  return scalar::isfinite(dt_s) && S(0) < dt_s;
}

namespace limit_detail {
template <class L, class = void>
struct is_vector : std::false_type {};
template <class L>
struct is_vector<L, std::void_t<decltype(L::RowsAtCompileTime)>> : std::true_type {};
// Entry i of a per-joint limit: the vector's entry, or the one scalar for every joint.
template <class L>
auto limit_at(const L& limit, int i) {
  if constexpr (is_vector<L>::value) {
    return limit(i);
  } else {
    (void)i;
    return limit;
  }
}
}  // namespace limit_detail

// True when some joint moved further than max_step between two samples (both finite).
// max_step: one limit for every joint, or a vector of per-joint limits. The one check here
// that stops at the first hit: a jump rejects the sample, so that cycle can only be shorter
// (measured on the Cortex-M7: this form is 13 instructions per cycle cheaper than the
// branch-free one in the observer + residual).
template <class V, class L>
bool position_jump(const V& q_now, const V& q_before, const L& max_step) {
  bool jump = false;
  for (int i = 0; i < static_cast<int>(V::RowsAtCompileTime); ++i) {
    jump = jump || limit_detail::limit_at(max_step, i) < scalar::abs(q_now(i) - q_before(i));
  }
  return jump;
}

// True when some |v_i| > bound.
template <class V, class S>
bool any_above(const V& v, S bound) {
  bool above = false;
  for (int i = 0; i < static_cast<int>(V::RowsAtCompileTime); ++i) {
    above = (bound < scalar::abs(v(i))) || above;
  }
  return above;
}

// True when every |v_i| <= bound: finite and within the bound at once (a NaN or Inf
// coefficient is not within any finite bound). For double and float one quiet comparison per
// coefficient (islessequal: no FE_INVALID on a NaN); equal to all_finite(v) &&
// !any_above(v, bound) for a finite bound, in fewer instructions.
template <class V, class S>
bool all_within(const V& v, S bound) {
  bool ok = true;
  for (int i = 0; i < static_cast<int>(V::RowsAtCompileTime); ++i) {
    if constexpr (std::is_floating_point<S>::value) {
      ok = std::islessequal(scalar::abs(v(i)), bound) && ok;
    } else {
      ok = scalar::isfinite(v(i)) && !(bound < scalar::abs(v(i))) && ok;
    }
  }
  return ok;
}

// A configuration value is usable when it is finite and strictly positive (non-negative).
template <class S>
bool positive_finite(S x) {
  return scalar::isfinite(x) && S(0) < x;
}
template <class S>
bool non_negative_finite(S x) {
  return scalar::isfinite(x) && !(x < S(0));
}
// The same for every coefficient of a fixed-size vector or matrix (all inspected).
template <class V>
bool all_positive_finite(const V& v) {
  bool ok = true;
  for (int i = 0; i < static_cast<int>(v.size()); ++i) ok = positive_finite(v.data()[i]) && ok;
  return ok;
}
template <class V>
bool all_non_negative_finite(const V& v) {
  bool ok = true;
  for (int i = 0; i < static_cast<int>(v.size()); ++i) ok = non_negative_finite(v.data()[i]) && ok;
  return ok;
}

// Bit i set when |v_i| >= threshold_i (the seed's per-joint test "|x_i| >= eps_i").
// Asserted here, where the mask is built, for every detector that reports joint masks.
template <class V, class W>
std::uint32_t exceed_mask(const V& v, const W& threshold) {
  static_assert(static_cast<int>(V::RowsAtCompileTime) <= 32, "joint masks are 32 bits");
  std::uint32_t mask = 0u;
  for (int i = 0; i < static_cast<int>(V::RowsAtCompileTime); ++i) {
    const std::uint32_t over = threshold(i) <= scalar::abs(v(i)) ? 1u : 0u;
    mask |= over << static_cast<std::uint32_t>(i);
  }
  return mask;
}

}  // namespace checks
}  // namespace momenta
