// Momenta — CAN frame times, bus load and worst-case response times (fixed-priority,
// non-preemptive: the CAN arbitration).
//
// 1. Frame length in bits, split into the bits sent at the nominal (arbitration) bit rate and
//    the bits sent at the data bit rate (CAN FD with bit rate switch), from the frame layouts
//    of ISO 11898-1:2015 (classical base/extended frame, FD base/extended frame):
//
//    classical, 11-bit id:  SOF 1 | id 11 | RTR 1 | IDE 1 | r0 1 | DLC 4 | data 8n | CRC 15
//                           -> g = 34 bits + 8n under dynamic bit stuffing,
//                           then CRC delimiter 1 | ACK 1 | ACK delimiter 1 | EOF 7 | IFS 3 = 13.
//    classical, 29-bit id:  SOF | id 11 | SRR | IDE | id 18 | RTR | r1 | r0 | DLC 4 | data | CRC 15
//                           -> g = 54 + 8n stuffed, + 13.
//    Worst case (Davis, Burns, Bril & Lukkien 2007, "Controller Area Network (CAN)
//    schedulability analysis: refuted, revisited and revised", Real-Time Systems 35(3), 2007,
//    the frame transmission time C_m):
//    one stuff bit after the first 5 bits of the stuffed region and then one every 4 bits, so
//    floor((g + 8n − 1) / 4) stuff bits: C = g + 8n + 13 + floor((g + 8n − 1)/4) bit times
//    (135 bits for 8 data bytes, 11-bit id).
//
//    CAN FD, 11-bit id:     arbitration phase (nominal rate):
//                           SOF 1 | id 11 | RRS 1 | IDE 1 | FDF 1 | res 1 | BRS 1          = 17
//                           data phase (data rate when BRS is set):
//                           ESI 1 | DLC 4 | data 8n                                     = 5 + 8n
//                           | stuff count 4 | CRC 17 (n <= 16) or CRC 21 (n > 16)
//                           | fixed stuff bits: one before the stuff count and one after every
//                             4 bits of the CRC field = ceil((4 + CRC)/4) = 6 (CRC-17) or 7
//                           back at the nominal rate:
//                           CRC delimiter 1 | ACK 1 | ACK delimiter 1 | EOF 7 | IFS 3  = 13
//    CAN FD, 29-bit id:     arbitration SOF | id 11 | SRR | IDE | id 18 | RRS | FDF | res | BRS = 36.
//    Dynamic stuffing covers SOF .. end of the data field (the CRC field has fixed stuff bits
//    instead), worst case floor((N − 1)/4) for N = 22 + 8n (41 + 8n extended) bits, the same rule
//    as the classical frame. Of those, the stuff bits that follow bits 5, 9, 13, ... up to the
//    bit before BRS are sent at the nominal rate (3 for 11-bit ids, 8 for 29-bit), the rest at the
//    data rate: placing as many as possible in the slow phase is the worst case for time.
//    The FD stuffing rules (dynamic stuffing ends with the data field; the CRC field starts with
//    a fixed stuff bit and has one after every 4 following bits; none after the CRC) are those of
//    ISO 11898-1:2015 as explained in Vector's CAN FD e-learning ("Bit stuffing for CAN FD").
//    Simplifications, each on the safe side (frame time over-, never under-estimated): the CRC
//    delimiter is counted at the nominal rate (the switch back happens at its sample point); a
//    dynamic stuff bit after the last data bit is counted although ISO 11898-1:2015 lets the
//    first fixed stuff bit stand in for it (at most one data-phase bit); a one-bit ACK slot.
//    "Nominal" = no dynamic stuff bits (the fixed stuff bits of FD are always sent): the shortest
//    frame; what can-utils canbusload -i counts. "Worst" = the bound above (canbusload's default
//    for classical frames is the same formula, 55 + 10n bits for 11-bit ids).
//
// 2. Worst-case response time of every message by the revised ("exact") analysis of Davis et
//    al. 2007 (no error model, E(t) = 0; message sets with deadlines beyond the period allowed):
//      B_m   = max_{k in lp(m)} C_k                           blocking by one lower-priority frame
//      t_m   = B_m + sum_{k in hep(m)} ceil((t_m + J_k)/T_k) C_k      level-m busy period
//      Q_m   = ceil((t_m + J_m)/T_m)                                  instances to check
//      w_m(q)= B_m + q C_m + sum_{k in hp(m)} ceil((w_m(q) + J_k + τ_bit)/T_k) C_k
//      R_m(q)= J_m + w_m(q) − q T_m + C_m,   R_m = max_{q < Q_m} R_m(q)
//    τ_bit = one nominal bit time. A message is schedulable when R_m <= D_m.
//
// Times are integer picoseconds: frame times rounded up (at most 1 ps per frame, on the safe
// side), so the fixed-point iterations are exact integer arithmetic. Header-only, no heap, no
// exceptions, no libm: the controller node runs the same analysis when it is configured.
#pragma once

#include <cstdint>

namespace momenta {
namespace can {
namespace timing {

constexpr std::int64_t kPicosecondsPerSecond = 1000000000000;

enum class Stuffing : std::uint8_t {
  kNone,       // no dynamic stuff bits: the shortest frame ("nominal")
  kWorstCase,  // the published worst-case bound
};

// Bits of one frame at the nominal (arbitration) rate and at the data rate. A classical frame,
// or an FD frame without bit rate switch, has every bit at the nominal rate.
struct FrameBits {
  bool ok = false;          // false: payload length not sendable in this format
  std::uint32_t nominal = 0;
  std::uint32_t data = 0;
  constexpr std::uint32_t total() const { return nominal + data; }
};

// Payload lengths an FD frame can carry (DLC 0..15: 0..8, 12, 16, 20, 24, 32, 48, 64).
constexpr bool valid_fd_length(int n) {
  return (n >= 0 && n <= 8) || n == 12 || n == 16 || n == 20 || n == 24 || n == 32 || n == 48 || n == 64;
}

namespace detail {
// Stuff bits after bits 5, 9, 13, ... of a stuffed region of `bits` bits: floor((bits − 1)/4)
// (Davis et al. 2007); 0 for an empty region.
constexpr std::uint32_t worst_stuff_bits(std::uint32_t bits) { return bits == 0 ? 0u : (bits - 1u) / 4u; }
}  // namespace detail

// Classical data frame with n = 0..8 payload bytes.
constexpr FrameBits classic_frame_bits(int payload_bytes, bool extended_id, Stuffing stuffing) {
  FrameBits b;
  if (payload_bytes < 0 || payload_bytes > 8) return b;
  const std::uint32_t g = extended_id ? 54u : 34u;  // stuffed bits before the data field + CRC
  const std::uint32_t stuffed = g + 8u * static_cast<std::uint32_t>(payload_bytes);
  b.ok = true;
  b.nominal = stuffed + 13u + (stuffing == Stuffing::kWorstCase ? detail::worst_stuff_bits(stuffed) : 0u);
  return b;
}

// CAN FD data frame with a valid FD payload length; bit_rate_switch: the data phase runs at the
// data bit rate (otherwise every bit is at the nominal rate).
constexpr FrameBits fd_frame_bits(int payload_bytes, bool extended_id, bool bit_rate_switch, Stuffing stuffing) {
  FrameBits b;
  if (!valid_fd_length(payload_bytes)) return b;
  const std::uint32_t n8 = 8u * static_cast<std::uint32_t>(payload_bytes);
  const std::uint32_t arbitration = extended_id ? 36u : 17u;  // SOF .. BRS
  const std::uint32_t crc = payload_bytes <= 16 ? 17u : 21u;
  const std::uint32_t crc_field = 4u + crc + (4u + crc + 3u) / 4u;  // stuff count + CRC + fixed stuff bits
  std::uint32_t data = 5u + n8 + crc_field;                          // ESI, DLC, data, CRC field
  std::uint32_t nominal = arbitration + 13u;                         // + CRC delimiter, ACK, EOF, IFS
  if (stuffing == Stuffing::kWorstCase) {
    const std::uint32_t total = detail::worst_stuff_bits(arbitration + 5u + n8);
    // stuff bits after bits 5, 9, ... <= arbitration − 1 are sent before the bit rate switch
    const std::uint32_t in_arbitration = detail::worst_stuff_bits(arbitration - 1u);
    nominal += in_arbitration;
    data += total - in_arbitration;
  }
  b.ok = true;
  if (bit_rate_switch) {
    b.nominal = nominal;
    b.data = data;
  } else {
    b.nominal = nominal + data;
  }
  return b;
}

// A bus: nominal (arbitration) bit rate and, for CAN FD with bit rate switch, the data bit rate.
struct BusRates {
  std::uint32_t nominal_bps = 0;  // > 0
  std::uint32_t data_bps = 0;     // 0: classical bus (no FD frames)
  constexpr bool valid() const { return nominal_bps > 0u && (data_bps == 0u || data_bps >= nominal_bps); }
  constexpr bool fd() const { return data_bps > 0u; }
  // One nominal bit time, rounded up [ps] (τ_bit of the analysis).
  constexpr std::int64_t bit_time_ps() const {
    return nominal_bps == 0u ? 0 : (kPicosecondsPerSecond + nominal_bps - 1) / nominal_bps;
  }
};

// Frame time [ps], rounded up to the next picosecond; 0 for an invalid frame or bus.
constexpr std::int64_t frame_time_ps(const FrameBits& b, const BusRates& bus) {
  if (!b.ok || !bus.valid() || (b.data > 0u && !bus.fd())) return 0;
  // sum of two fractions, exact in 128 bits is not needed: bits < 2^12, rates < 2^32
  const std::int64_t nominal = static_cast<std::int64_t>(b.nominal) * kPicosecondsPerSecond;
  if (b.data == 0u) return (nominal + bus.nominal_bps - 1) / bus.nominal_bps;
  const std::int64_t data = static_cast<std::int64_t>(b.data) * kPicosecondsPerSecond;
  return (nominal + bus.nominal_bps - 1) / bus.nominal_bps + (data + bus.data_bps - 1) / bus.data_bps;
}

// ---------------------------------------------------------------------------------------------
// Response-time analysis.

// Arbitration order of an identifier: a lower key wins. The 11 base bits go first; on equal
// base bits a standard data frame wins (its RTR/RRS bit is dominant where the extended frame
// sends a recessive SRR), then the 18 extension bits.
constexpr std::uint64_t priority_key(std::uint32_t id, bool extended) {
  if (!extended) return (std::uint64_t{id & 0x7FFu} << 19);
  const std::uint64_t base = (id >> 18) & 0x7FFu;
  return (base << 19) | (std::uint64_t{1} << 18) | std::uint64_t{id & 0x3FFFFu};
}

struct Message {
  const char* name = "";
  std::uint32_t id = 0;
  bool extended = false;
  std::int64_t C_ps = 0;  // worst-case frame time
  std::int64_t T_ps = 0;  // period or minimum inter-arrival time (> 0)
  std::int64_t D_ps = 0;  // deadline relative to the queuing event (> 0)
  std::int64_t J_ps = 0;  // queuing jitter (>= 0)
};

struct Response {
  bool schedulable = false;
  bool complete = false;   // false: stopped at the first instance found to miss (R_ps is a lower
                           // bound of the worst case) or the busy period did not end
  std::int64_t R_ps = 0;   // worst-case response time found
  std::int64_t B_ps = 0;   // blocking
  std::int64_t busy_ps = 0;  // level-m busy period t_m (0 when it did not end)
  int instances = 0;       // Q_m
};

namespace detail {
constexpr std::int64_t ceil_div(std::int64_t a, std::int64_t b) { return a <= 0 ? 0 : (a + b - 1) / b; }
constexpr bool higher(const Message& a, const Message& b) {  // a has higher priority than b
  return priority_key(a.id, a.extended) < priority_key(b.id, b.extended);
}
}  // namespace detail

// Iteration limits: a fixed point that needs more steps than this is treated as not found
// (kept so that an MCU's configure() is bounded; real sets converge in tens of steps).
constexpr int kMaxIterations = 100000;
constexpr int kMaxInstances = 100000;
// A level-m busy period longer than this (one hour) is treated as unbounded: with a
// utilisation >= 1 the iteration grows without end (and would overflow).
constexpr std::int64_t kMaxBusyPeriodPs = 3600 * kPicosecondsPerSecond;

// Worst-case response time of messages[m] among messages[0..count) (Davis et al. 2007, above).
// Messages with equal identifiers are a configuration error: each is treated as higher priority
// than the other (pessimistic both ways).
constexpr Response response_time(const Message* messages, int count, int m, std::int64_t tau_bit_ps) {
  Response r;
  const Message& me = messages[m];
  if (me.T_ps <= 0 || me.C_ps <= 0 || me.D_ps <= 0 || me.J_ps < 0) return r;
  for (int k = 0; k < count; ++k) {
    if (k != m && detail::higher(me, messages[k]) && messages[k].C_ps > r.B_ps) r.B_ps = messages[k].C_ps;
  }
  auto interferes = [&](int k) { return k != m && !detail::higher(me, messages[k]); };  // hp(m)
  // level-m busy period: B_m + sum over hep(m)
  std::int64_t t = r.B_ps + me.C_ps;
  bool ended = false;
  for (int it = 0; it < kMaxIterations; ++it) {
    std::int64_t next = r.B_ps + detail::ceil_div(t + me.J_ps, me.T_ps) * me.C_ps;
    for (int k = 0; k < count; ++k) {
      if (interferes(k)) next += detail::ceil_div(t + messages[k].J_ps, messages[k].T_ps) * messages[k].C_ps;
    }
    if (next == t) {
      ended = true;
      break;
    }
    if (next > kMaxBusyPeriodPs) break;
    t = next;
  }
  if (!ended) return r;  // hep(m) utilisation >= 1 (or the limit): no bound
  r.busy_ps = t;
  const std::int64_t q_count = detail::ceil_div(t + me.J_ps, me.T_ps);
  r.instances = q_count > kMaxInstances ? kMaxInstances : static_cast<int>(q_count);
  if (q_count > kMaxInstances) return r;
  r.complete = true;
  r.schedulable = true;
  std::int64_t w = r.B_ps;
  for (int q = 0; q < r.instances; ++q) {
    const std::int64_t base = r.B_ps + q * me.C_ps;
    if (w < base) w = base;  // w_m(q) >= w_m(q−1) + C_m: start from the larger of the two
    bool converged = false;
    for (int it = 0; it < kMaxIterations; ++it) {
      std::int64_t next = base;
      for (int k = 0; k < count; ++k) {
        if (interferes(k)) next += detail::ceil_div(w + messages[k].J_ps + tau_bit_ps, messages[k].T_ps) * messages[k].C_ps;
      }
      if (next == w) {
        converged = true;
        break;
      }
      w = next;
      if (me.J_ps + w - q * me.T_ps + me.C_ps > me.D_ps) break;  // already late: a miss
    }
    const std::int64_t R = me.J_ps + w - q * me.T_ps + me.C_ps;
    if (R > r.R_ps) r.R_ps = R;
    if (!converged || R > me.D_ps) {  // a miss: later instances can only add to it
      r.schedulable = false;
      r.complete = false;
      return r;
    }
  }
  return r;
}

// Bus utilisation sum C_k / T_k as parts per million (rounded up).
constexpr std::int64_t utilisation_ppm(const Message* messages, int count) {
  std::int64_t ppm = 0;
  for (int k = 0; k < count; ++k) {
    if (messages[k].T_ps > 0) ppm += detail::ceil_div(messages[k].C_ps * 1000000, messages[k].T_ps);
  }
  return ppm;
}

}  // namespace timing
}  // namespace can
}  // namespace momenta
