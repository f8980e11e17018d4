// Momenta — one CAN signal: where its bits are and how raw integers map to SI values.
//
// The generated codec (generated_codec.h, from momenta.dbc by momenta-can-codegen) is built
// from these descriptors; tests/can_catalogue checks them against the DBC through tools/dbc's
// reader, signal by signal.
//
// Conventions (the DBC's, so the file and the code say the same thing):
//   - little-endian ("Intel", DBC `@1`): bit b of the raw value is frame bit start + b, where
//     frame bit n is bit (n % 8) of byte n / 8;
//   - physical = raw · scale + offset, raw a two's-complement integer when is_signed;
//   - the valid range is given in raw counts [raw_min, raw_max] (exact integers), so the
//     physical limits are raw_min·scale + offset and raw_max·scale + offset: exactly what the
//     DBC lists as [min|max]. Signed fields are symmetric (the most negative code is unused).
// Encoding rounds to the nearest raw count (half away from zero) and rejects, never wraps or
// clips, a value whose count falls outside [raw_min, raw_max]; decoding rejects a count
// outside it. No heap, no exceptions, no libm: usable on the MCU.
#pragma once

#include <cstdint>
#include <limits>

namespace momenta {
namespace can {

// Why an encode or decode failed. Values are stable (they may be logged or sent).
enum class CodecStatus : std::uint8_t {
  kOk = 0,
  kWrongId = 1,       // the frame's identifier is not this message's (under this IdMap)
  kWrongFormat = 2,   // classic vs FD, standard vs extended, or an error frame
  kWrongLength = 3,   // payload length differs from the message's length
  kOutOfRange = 4,    // a value (or raw count) outside its signal's documented range
  kMalformed = 5,     // invalid frame, reserved/unused bits set, inconsistent fields
  kNotFinite = 6,     // NaN or Inf given to encode
  kBadIndex = 7,      // joint index or joint count outside 0..kMaxJoints-1 / 1..kMaxJoints
  kBadIdMap = 8,      // the IdMap puts an identifier outside the 11/29-bit space
};

// Result of one encode/decode. All strings are static (never freed, never formatted):
// `message` and `signal` say where (signal may be nullptr), `reason` says why.
struct CodecResult {
  CodecStatus status = CodecStatus::kOk;
  const char* message = "";
  const char* signal = nullptr;
  const char* reason = "ok";
  constexpr bool ok() const { return status == CodecStatus::kOk; }
};
using DecodeResult = CodecResult;
using EncodeResult = CodecResult;

constexpr const char* to_string(CodecStatus s) {
  switch (s) {
    case CodecStatus::kOk: return "ok";
    case CodecStatus::kWrongId: return "wrong id";
    case CodecStatus::kWrongFormat: return "wrong format";
    case CodecStatus::kWrongLength: return "wrong length";
    case CodecStatus::kOutOfRange: return "out of range";
    case CodecStatus::kMalformed: return "malformed";
    case CodecStatus::kNotFinite: return "not finite";
    case CodecStatus::kBadIndex: return "bad index";
    case CodecStatus::kBadIdMap: return "bad id map";
  }
  return "unknown";
}

struct SignalSpec {
  const char* name;      // as in momenta.dbc (per-joint FD signals: "J<j>_" + name)
  std::uint16_t start;   // first (least significant) frame bit
  std::uint8_t bits;     // 1..64
  bool is_signed;
  double scale;          // physical units per count
  double offset;         // physical value of raw count 0
  std::int64_t raw_min;  // valid raw counts, inclusive
  std::int64_t raw_max;
  const char* unit;      // SI unit as in the DBC ("" for counts and codes)

  constexpr double physical_min() const { return static_cast<double>(raw_min) * scale + offset; }
  constexpr double physical_max() const { return static_cast<double>(raw_max) * scale + offset; }
  // The same signal moved by `bit_offset` (the j-th slot of a per-joint array).
  constexpr SignalSpec shifted(std::uint16_t bit_offset) const {
    return SignalSpec{name, static_cast<std::uint16_t>(start + bit_offset), bits, is_signed,
                      scale, offset, raw_min, raw_max, unit};
  }
};

// A signed field of `bits` bits, symmetric range ±(2^(bits-1) - 1) counts.
constexpr SignalSpec signed_signal(const char* name, std::uint16_t start, std::uint8_t bits, double scale,
                                   const char* unit) {
  return SignalSpec{name, start, bits, true, scale, 0.0,
                    -((std::int64_t{1} << (bits - 1)) - 1), (std::int64_t{1} << (bits - 1)) - 1, unit};
}
// An unsigned integer field (counts, codes) with the valid counts [raw_min, raw_max].
constexpr SignalSpec unsigned_signal(const char* name, std::uint16_t start, std::uint8_t bits,
                                     std::int64_t raw_min, std::int64_t raw_max, const char* unit = "",
                                     double offset = 0.0) {
  return SignalSpec{name, start, bits, false, 1.0, offset, raw_min, raw_max, unit};
}
constexpr std::int64_t full_unsigned(std::uint8_t bits) {
  return bits >= 63 ? INT64_MAX : (std::int64_t{1} << bits) - 1;
}

namespace detail {

// Writes the low `bits` bits of `raw` at frame bit `start` (little-endian), other bits kept.
inline void put_bits(std::uint8_t* data, unsigned start, unsigned bits, std::uint64_t raw) {
  for (unsigned b = 0; b < bits; ++b) {
    const unsigned n = start + b;
    const std::uint8_t mask = static_cast<std::uint8_t>(1u << (n % 8u));
    if (((raw >> b) & 1u) != 0u) {
      data[n / 8u] = static_cast<std::uint8_t>(data[n / 8u] | mask);
    } else {
      data[n / 8u] = static_cast<std::uint8_t>(data[n / 8u] & static_cast<std::uint8_t>(~mask));
    }
  }
}

inline std::uint64_t get_bits(const std::uint8_t* data, unsigned start, unsigned bits) {
  std::uint64_t raw = 0;
  for (unsigned b = 0; b < bits; ++b) {
    const unsigned n = start + b;
    if (((data[n / 8u] >> (n % 8u)) & 1u) != 0u) raw |= std::uint64_t{1} << b;
  }
  return raw;
}

// Two's-complement interpretation of a `bits`-wide field.
inline std::int64_t to_signed(std::uint64_t raw, unsigned bits) {
  if (bits >= 64u) return static_cast<std::int64_t>(raw);
  const std::uint64_t sign = std::uint64_t{1} << (bits - 1u);
  if ((raw & sign) == 0u) return static_cast<std::int64_t>(raw);
  return static_cast<std::int64_t>(raw | ~((std::uint64_t{1} << bits) - 1u));
}

// NaN fails v == v (a quiet comparison); the ordered comparisons run only on non-NaN values,
// so no FE_INVALID is raised (and no libm is needed).
constexpr bool is_finite(double v) { return v == v && v <= 1.7976931348623157e308 && v >= -1.7976931348623157e308; }
template <class S>
constexpr bool is_finite_in(S v) {
  return v == v && v <= std::numeric_limits<S>::max() && v >= -std::numeric_limits<S>::max();
}

constexpr CodecResult fail(CodecStatus s, const char* message, const char* signal, const char* reason) {
  return CodecResult{s, message, signal, reason};
}

}  // namespace detail

// Stores a raw count (already in signal units) after checking it against the valid range.
inline CodecResult put_raw(const SignalSpec& s, std::int64_t raw, std::uint8_t* data, const char* message) {
  if (raw < s.raw_min || raw > s.raw_max) {
    return detail::fail(CodecStatus::kOutOfRange, message, s.name, "value outside the signal's range");
  }
  detail::put_bits(data, s.start, s.bits, static_cast<std::uint64_t>(raw));
  return CodecResult{CodecStatus::kOk, message, nullptr, "ok"};
}

// Encodes a physical value in the scalar S (double on the host, float on a single-precision
// MCU: the generated codec passes scale and offset as S constants, so no double is touched):
// finite, rounded to the nearest count (half away from zero), range-checked.
template <class S>
inline CodecResult put_scaled(const SignalSpec& s, S value, S scale, S offset, std::uint8_t* data,
                              const char* message) {
  if (!detail::is_finite_in(value)) {
    return detail::fail(CodecStatus::kNotFinite, message, s.name, "value is NaN or Inf");
  }
  const S counts = (value - offset) / scale;
  const S half = static_cast<S>(0.5);
  if constexpr (sizeof(S) < sizeof(double)) {
    // Narrow scalar: round through int32. libgcc's float -> int64 conversion is written with
    // double arithmetic (soft double on a single-precision FPU); every scaled signal of the
    // catalogue has at most 32 bits (momenta-can-codegen refuses more), so a count beyond the
    // largest float below 2^31 is outside every range anyway.
    const S limit = static_cast<S>(2147483520.0);
    if (counts > limit || counts < -limit) {
      return detail::fail(CodecStatus::kOutOfRange, message, s.name, "value outside the signal's range");
    }
    const std::int32_t r32 = counts >= S(0) ? static_cast<std::int32_t>(counts + half)
                                            : -static_cast<std::int32_t>(-counts + half);
    return put_raw(s, std::int64_t{r32}, data, message);
  } else {
    // Guard before the integer conversion (out-of-range float-to-int is undefined behaviour).
    const S limit = static_cast<S>(4.0e18);
    if (counts > limit || counts < -limit) {
      return detail::fail(CodecStatus::kOutOfRange, message, s.name, "value outside the signal's range");
    }
    const std::int64_t raw = counts >= S(0) ? static_cast<std::int64_t>(counts + half)
                                            : -static_cast<std::int64_t>(-counts + half);
    return put_raw(s, raw, data, message);
  }
}

// The double path with the descriptor's own scale and offset.
inline CodecResult put_physical(const SignalSpec& s, double value, std::uint8_t* data, const char* message) {
  return put_scaled(s, value, s.scale, s.offset, data, message);
}

// Reads a raw count and checks it against the valid range.
inline CodecResult get_raw(const SignalSpec& s, const std::uint8_t* data, std::int64_t& raw,
                           const char* message) {
  const std::uint64_t bits = detail::get_bits(data, s.start, s.bits);
  raw = s.is_signed ? detail::to_signed(bits, s.bits) : static_cast<std::int64_t>(bits);
  if (raw < s.raw_min || raw > s.raw_max) {
    return detail::fail(CodecStatus::kOutOfRange, message, s.name, "raw count outside the signal's range");
  }
  return CodecResult{CodecStatus::kOk, message, nullptr, "ok"};
}

template <class S>
inline CodecResult get_scaled(const SignalSpec& s, const std::uint8_t* data, S scale, S offset, S& value,
                              const char* message) {
  std::int64_t raw = 0;
  const CodecResult r = get_raw(s, data, raw, message);
  if (!r.ok()) return r;
  if constexpr (sizeof(S) < sizeof(double)) {
    // Narrow scalar: from int32 (see put_scaled; a scaled signal's counts fit 32 bits).
    value = static_cast<S>(static_cast<std::int32_t>(raw)) * scale + offset;
  } else {
    value = static_cast<S>(raw) * scale + offset;
  }
  return r;
}

inline CodecResult get_physical(const SignalSpec& s, const std::uint8_t* data, double& value,
                                const char* message) {
  return get_scaled(s, data, s.scale, s.offset, value, message);
}

}  // namespace can
}  // namespace momenta
