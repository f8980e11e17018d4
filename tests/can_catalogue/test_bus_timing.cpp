// Frame times, bus load and worst-case response times (protocol bus_timing.h,
// bus_budget.h) against frames counted by hand from the ISO 11898-1:2015 layouts and against
// the worked example of Davis, Burns, Bril & Lukkien 2007.
#include <momenta/protocol/bus_budget.h>
#include <momenta/protocol/bus_timing.h>

#include <CppUTest/TestHarness.h>

#include <algorithm>
#include <cstdint>
#include <vector>

namespace timing = momenta::can::timing;
using momenta::can::Budget;
using momenta::can::Traffic;
using timing::Stuffing;

TEST_GROUP(FrameBits){};

// Classical frame, 11-bit id, n data bytes, by hand:
//   stuffed region SOF 1 + id 11 + RTR 1 + IDE 1 + r0 1 + DLC 4 + data 8n + CRC 15 = 34 + 8n
//   unstuffed      CRC delimiter 1 + ACK 1 + ACK delimiter 1 + EOF 7 + IFS 3       = 13
//   n = 8: 98 + 13 = 111 bits; worst-case stuff bits after bits 5, 9, ..., 97 of the 98-bit
//          region: (97 − 5)/4 + 1 = 24 -> 135 bits (Davis et al. 2007: "135 bits" for 8 bytes).
//   n = 7: 90 + 13 = 103; stuff after 5 .. 89: 22 -> 125.
//   n = 5: 74 + 13 = 87;  stuff after 5 .. 73: 18 -> 105.
//   n = 0: 34 + 13 = 47;  stuff after 5 .. 33: 8  -> 55.
// 29-bit id adds SRR 1 + IDE moved + 18 id bits + r1 1: 54 + 8n stuffed;
//   n = 8: 118 + 13 = 131; stuff after 5 .. 117: 29 -> 160.
TEST(FrameBits, ClassicFramesMatchTheHandCount) {
  struct Case { int n; bool ext; unsigned nominal, worst; };
  const Case cases[] = {{8, false, 111, 135}, {7, false, 103, 125}, {5, false, 87, 105}, {0, false, 47, 55},
                        {8, true, 131, 160}};
  for (const Case& c : cases) {
    const timing::FrameBits none = timing::classic_frame_bits(c.n, c.ext, Stuffing::kNone);
    const timing::FrameBits worst = timing::classic_frame_bits(c.n, c.ext, Stuffing::kWorstCase);
    CHECK_TRUE(none.ok && worst.ok);
    CHECK_EQUAL(c.nominal, none.nominal);
    CHECK_EQUAL(0u, none.data);
    CHECK_EQUAL(c.worst, worst.nominal);
    CHECK_EQUAL(0u, worst.data);
  }
  CHECK_FALSE(timing::classic_frame_bits(9, false, Stuffing::kNone).ok);
  CHECK_FALSE(timing::classic_frame_bits(-1, false, Stuffing::kNone).ok);
}

// CAN FD, 11-bit id, bit rate switch, by hand:
//   nominal rate: SOF 1 + id 11 + RRS 1 + IDE 1 + FDF 1 + res 1 + BRS 1 = 17
//                 + CRC delimiter 1 + ACK 1 + ACK delimiter 1 + EOF 7 + IFS 3 = 13  -> 30
//   data rate:    ESI 1 + DLC 4 + data 8n + stuff count 4 + CRC (17 if n <= 16, else 21)
//                 + fixed stuff bits (one before the stuff count, one after every 4 bits of the
//                 CRC field): 21 bits -> 6, 25 bits -> 7
//   n = 64: 5 + 512 + 4 + 21 + 7 = 549
//   n = 32: 5 + 256 + 32 = 293
//   n = 16: 5 + 128 + 4 + 17 + 6 = 160;  n = 20: 5 + 160 + 32 = 197;  n = 8: 5 + 64 + 27 = 96
//   worst-case dynamic stuff bits over SOF .. data (22 + 8n bits): after bits 5, 9, ...:
//     of these, after bits 5, 9, 13 (before BRS, bit 17) -> 3 at the nominal rate, the rest at
//     the data rate.
//   n = 64: 534 bits, stuff after 5 .. 533: 133 -> nominal 33, data 549 + 130 = 679
//   n = 32: 278 bits, after 5 .. 277: 69      -> nominal 33, data 293 + 66 = 359
//   n = 8:   86 bits, after 5 .. 85: 21       -> nominal 33, data 96 + 18 = 114
// 29-bit id: arbitration SOF + 11 + SRR + IDE + 18 + RRS + FDF + res + BRS = 36 (+13 = 49);
//   n = 64: 553 stuffed bits, after 5 .. 549: 138; before BRS (bit 36) after 5 .. 33: 8
//           -> nominal 57, data 549 + 130 = 679
TEST(FrameBits, FdFramesMatchTheHandCount) {
  struct Case { int n; bool ext; unsigned nom, data, nom_worst, data_worst; };
  const Case cases[] = {{64, false, 30, 549, 33, 679}, {32, false, 30, 293, 33, 359}, {8, false, 30, 96, 33, 114},
                        {16, false, 30, 160, 0, 0},    {20, false, 30, 197, 0, 0},    {64, true, 49, 549, 57, 679}};
  for (const Case& c : cases) {
    const timing::FrameBits none = timing::fd_frame_bits(c.n, c.ext, true, Stuffing::kNone);
    CHECK_TRUE(none.ok);
    CHECK_EQUAL(c.nom, none.nominal);
    CHECK_EQUAL(c.data, none.data);
    if (c.nom_worst == 0) continue;
    const timing::FrameBits worst = timing::fd_frame_bits(c.n, c.ext, true, Stuffing::kWorstCase);
    CHECK_EQUAL(c.nom_worst, worst.nominal);
    CHECK_EQUAL(c.data_worst, worst.data);
  }
  // Without bit rate switch every bit is at the nominal rate.
  const timing::FrameBits slow = timing::fd_frame_bits(64, false, false, Stuffing::kWorstCase);
  CHECK_EQUAL(33u + 679u, slow.nominal);
  CHECK_EQUAL(0u, slow.data);
  // FD payload lengths: 0..8, 12, 16, 20, 24, 32, 48, 64 only.
  CHECK_FALSE(timing::fd_frame_bits(9, false, true, Stuffing::kNone).ok);
  CHECK_FALSE(timing::fd_frame_bits(65, false, true, Stuffing::kNone).ok);
  CHECK_TRUE(timing::fd_frame_bits(48, false, true, Stuffing::kNone).ok);
}

// Frame time = nominal bits / nominal rate + data bits / data rate, rounded up to 1 ps.
TEST(FrameBits, FrameTimes) {
  const timing::BusRates classic_1M{1000000u, 0u}, classic_500k{500000u, 0u}, fd_1M_5M{1000000u, 5000000u};
  const timing::FrameBits c8 = timing::classic_frame_bits(8, false, Stuffing::kWorstCase);
  CHECK_EQUAL(135000000, timing::frame_time_ps(c8, classic_1M));    // 135 bits x 1 µs
  CHECK_EQUAL(270000000, timing::frame_time_ps(c8, classic_500k));  // 135 bits x 2 µs
  const timing::FrameBits fd64 = timing::fd_frame_bits(64, false, true, Stuffing::kWorstCase);
  CHECK_EQUAL(168800000, timing::frame_time_ps(fd64, fd_1M_5M));    // 33 µs + 679 x 0.2 µs
  CHECK_EQUAL(0, timing::frame_time_ps(fd64, classic_1M));          // an FD frame needs a data rate
  // 1 bit at 3 Mbit/s = 333333.3 ps -> 333334 (rounded up, never down)
  timing::FrameBits one;
  one.ok = true;
  one.nominal = 1;
  CHECK_EQUAL(333334, timing::frame_time_ps(one, timing::BusRates{3000000u, 0u}));
  CHECK_EQUAL(1000, (timing::BusRates{1000000000u, 0u}.bit_time_ps()));
  CHECK_FALSE((timing::BusRates{1000000u, 500000u}.valid()));  // data rate below the nominal
}

// ---------------------------------------------------------------------------------------------
TEST_GROUP(ResponseTime){};

namespace {
constexpr std::int64_t kMs = 1000000000;  // ps

// An independent reference: a bus simulated frame by frame (non-preemptive, lowest id first
// among the queued frames when the bus goes idle), every message queued at t = 0 and then
// periodically. Returns the largest response time seen per message over `horizon`.
std::vector<std::int64_t> simulate(const std::vector<timing::Message>& set, std::int64_t horizon) {
  std::vector<std::int64_t> next_release(set.size(), 0), worst(set.size(), 0);
  std::vector<std::vector<std::int64_t>> queued(set.size());
  std::int64_t t = 0;
  while (t < horizon) {
    for (std::size_t i = 0; i < set.size(); ++i) {
      while (next_release[i] <= t) {
        queued[i].push_back(next_release[i]);
        next_release[i] += set[i].T_ps;
      }
    }
    int pick = -1;
    for (std::size_t i = 0; i < set.size(); ++i) {
      if (!queued[i].empty() && (pick < 0 || set[i].id < set[static_cast<std::size_t>(pick)].id)) pick = static_cast<int>(i);
    }
    if (pick < 0) {
      t = *std::min_element(next_release.begin(), next_release.end());
      continue;
    }
    const auto p = static_cast<std::size_t>(pick);
    const std::int64_t release = queued[p].front();
    queued[p].erase(queued[p].begin());
    t += set[p].C_ps;
    worst[p] = std::max(worst[p], t - release);
  }
  return worst;
}
}  // namespace

// Davis, Burns, Bril & Lukkien 2007, the worked example that refutes the 1994 analysis
// (section 3 of the paper): 125 kbit/s, τ_bit = 8 µs, three messages of 1 ms transmission
// time each (125-bit frames): A priority 1, T = D = 2.5 ms; B priority 2, T = 3.5 ms,
// D = 3.25 ms; C priority 3, T = 3.5 ms, D = 3.25 ms. Published figures: the original analysis
// gives R_C = 3 ms (schedulable), but the second instance of C, queued at 3.5 ms, is sent only
// at 6..7 ms: R_C = 3.5 ms > D_C = 3.25 ms, a deadline miss the revised analysis finds
// (level-C busy period 7 ms, two instances). R_A = 2 ms (1 ms blocking + 1 ms), R_B = 3 ms.
TEST(ResponseTime, DavisEtAl2007WorkedExample) {
  const std::int64_t tau_bit = 8000000;  // 8 µs at 125 kbit/s
  CHECK_EQUAL(tau_bit, (timing::BusRates{125000u, 0u}.bit_time_ps()));
  std::vector<timing::Message> set(3);
  set[0] = {"A", 1, false, 1 * kMs, 2500000000, 2500000000, 0};
  set[1] = {"B", 2, false, 1 * kMs, 3500000000, 3250000000, 0};
  set[2] = {"C", 3, false, 1 * kMs, 3500000000, 3250000000, 0};
  const timing::Response a = timing::response_time(set.data(), 3, 0, tau_bit);
  const timing::Response b = timing::response_time(set.data(), 3, 1, tau_bit);
  const timing::Response c = timing::response_time(set.data(), 3, 2, tau_bit);
  CHECK_EQUAL(2 * kMs, a.R_ps);
  CHECK_TRUE(a.schedulable);
  CHECK_EQUAL(3 * kMs, b.R_ps);
  CHECK_TRUE(b.schedulable);
  CHECK_FALSE(c.schedulable);          // the published verdict
  CHECK_EQUAL(3500000000, c.R_ps);     // 3.5 ms, found at the second instance
  CHECK_EQUAL(0, c.B_ps);              // lowest priority: nothing blocks it
  // With a deadline at the period, C is schedulable and the full analysis gives 3.5 ms,
  // busy period 7 ms over two instances.
  set[2].D_ps = 3500000000;
  const timing::Response c2 = timing::response_time(set.data(), 3, 2, tau_bit);
  CHECK_TRUE(c2.schedulable && c2.complete);
  CHECK_EQUAL(3500000000, c2.R_ps);
  CHECK_EQUAL(7 * kMs, c2.busy_ps);
  CHECK_EQUAL(2, c2.instances);
  // The frame-by-frame simulation of the synchronous release sees the same 3.5 ms for C (and
  // 1 ms / 2 ms for A / B, which the analysis bounds by adding one blocking frame).
  const std::vector<std::int64_t> sim = simulate(set, 35 * kMs);
  CHECK_EQUAL(3500000000, sim[2]);
  CHECK_TRUE(sim[0] <= a.R_ps && sim[1] <= b.R_ps);
}

TEST(ResponseTime, OverloadedBusHasNoBound) {
  std::vector<timing::Message> set(2);
  set[0] = {"A", 1, false, 6 * kMs, 10 * kMs, 10 * kMs, 0};
  set[1] = {"B", 2, false, 5 * kMs, 10 * kMs, 10 * kMs, 0};  // U = 1.1
  const timing::Response b = timing::response_time(set.data(), 2, 1, 1000);
  CHECK_FALSE(b.schedulable);
  CHECK_EQUAL(1100000, timing::utilisation_ppm(set.data(), 2));
}

// ---------------------------------------------------------------------------------------------
TEST_GROUP(CatalogueBudget){};

// Panda (7 joints), 1 kHz, classical CAN at 1 Mbit/s, the 17 frames per cycle plus the
// event. Worst case per 1 ms cycle, by hand (frame bits above, 1 µs per bit):
//   7 JointState (8 B) 7 x 135 = 945, 7 JointCommand (7 B) 7 x 125 = 875,
//   ResidualLo + ResidualHi 2 x 135 = 270, EnergyResidual (5 B) 105, CollisionEvent 135
//   -> 2330 µs per 1000 µs, + Status 135 µs per 100 ms = 1.35 µs: 233.135 % of the bus.
// Nominal (no stuff bits, no event): 7 x 111 + 7 x 103 + 2 x 111 + 87 = 1807 µs, + Status
//   111 µs / 100 ms -> 180.811 %.
TEST(CatalogueBudget, PandaClassicAt1kHzOn1MbitDoesNotFit) {
  Traffic t;
  t.energy_residual = true;
  const Budget b = momenta::can::analyse(t, timing::BusRates{1000000u, 0u});
  CHECK_TRUE(b.error == momenta::can::BudgetError::kNone);
  CHECK_EQUAL(1 + 7 + 7 + 3 + 1, b.count);
  CHECK_EQUAL(2331350, b.worst_load_ppm);
  CHECK_EQUAL(1808110, b.nominal_load_ppm);
  CHECK_FALSE(b.fits);
  CHECK_TRUE(b.misses > 0);
  // The highest-priority frame still gets through: 135 µs of a lower frame + its own 135 µs.
  CHECK_TRUE(b.entries[b.event_entry].response.schedulable);
  CHECK_EQUAL(270000000, b.entries[b.event_entry].response.R_ps);
}

// The same arm on CAN FD 1 Mbit/s / 5 Mbit/s: JointStatesFd and JointCommandsFd (64 B):
// 33 µs + 679 x 0.2 µs = 168.8 µs each; ResidualStreamFd (32 B): 33 + 359 x 0.2 = 104.8 µs;
// CollisionEvent (classic 8 B at 1 Mbit/s) 135 µs; Status 135 µs per 100 ms:
//   worst = (168.8 + 168.8 + 104.8 + 135) / 1000 + 135 / 100000 = 57.875 %.
// Nominal: 30 µs + 549 x 0.2 = 139.8 (x 2), 30 + 293 x 0.2 = 88.6, Status 111 / 100 ms
//   -> 36.82 % + 0.111 % = 36.931 %.
// Response times (Davis et al. 2007): the event is blocked by the longest lower frame
//   (168.8 µs) and then sent: R = 168.8 + 135 = 303.8 µs. ResidualStreamFd, the lowest
//   per-cycle message: blocked by Status (135 µs), then the event and both 64-byte frames
//   (w = 135 + 135 + 168.8 + 168.8 = 607.6 µs < 1 ms, so each once), R = 607.6 + 104.8 = 712.4 µs.
TEST(CatalogueBudget, PandaFdAt1kHzFits) {
  Traffic t;
  t.fd_joint_states = t.fd_commands = t.fd_reports = true;
  const Budget b = momenta::can::analyse(t, timing::BusRates{1000000u, 5000000u});
  CHECK_TRUE(b.fits);
  CHECK_EQUAL(5, b.count);
  CHECK_EQUAL(578750, b.worst_load_ppm);
  CHECK_EQUAL(369310, b.nominal_load_ppm);
  CHECK_EQUAL(303800000, b.entries[b.event_entry].response.R_ps);
  int residual = -1;
  for (int i = 0; i < b.count; ++i)
    if (b.entries[i].offset == momenta::can::offset::kResidualStreamFd) residual = i;
  CHECK_TRUE(residual >= 0);
  CHECK_EQUAL(712400000, b.entries[residual].response.R_ps);
  // A stated event deadline below its worst case is a miss (and only the event misses).
  t.event_deadline_ps = 300000000;  // 300 µs < 303.8 µs
  const Budget tight = momenta::can::analyse(t, timing::BusRates{1000000u, 5000000u});
  CHECK_FALSE(tight.fits);
  CHECK_EQUAL(1, tight.misses);
  CHECK_EQUAL(tight.event_entry, tight.first_miss);
}

// The frame-by-frame simulation of a synchronous release never exceeds the analysis (the
// analysis also adds the worst blocking frame and every later instance of the busy period).
TEST(CatalogueBudget, SimulatedSynchronousReleaseStaysWithinTheAnalysis) {
  for (bool fd : {false, true}) {
    Traffic t;
    t.dof = 2;  // classic: 2 joints fit 1 Mbit/s (89.6 % worst case); FD: 7 joints on 1M/5M
    if (fd) {
      t.dof = 7;
      t.fd_joint_states = t.fd_commands = t.fd_reports = true;
    }
    t.heartbeat_period_cycles = 10;
    const Budget b = momenta::can::analyse(t, fd ? timing::BusRates{1000000u, 5000000u} : timing::BusRates{1000000u, 0u});
    std::vector<timing::Message> set;
    for (int i = 0; i < b.count; ++i) set.push_back(b.entries[i].message);
    const std::vector<std::int64_t> sim = simulate(set, 20 * kMs);
    for (int i = 0; i < b.count; ++i) {
      CHECK_TRUE(b.entries[i].response.busy_ps > 0);
      CHECK_TEXT(sim[static_cast<std::size_t>(i)] <= b.entries[i].response.R_ps, b.entries[i].message.name);
      CHECK_TEXT(sim[static_cast<std::size_t>(i)] > 0, b.entries[i].message.name);
    }
  }
}

TEST(CatalogueBudget, BadInputsAreNamed) {
  Traffic t;
  t.dof = 9;
  CHECK_TRUE(momenta::can::analyse(t, timing::BusRates{1000000u, 0u}).error == momenta::can::BudgetError::kBadTraffic);
  t.dof = 7;
  t.fd_commands = true;
  CHECK_TRUE(momenta::can::analyse(t, timing::BusRates{1000000u, 0u}).error == momenta::can::BudgetError::kFdOnClassic);
  CHECK_TRUE(momenta::can::analyse(t, timing::BusRates{0u, 0u}).error == momenta::can::BudgetError::kBadBus);
  CHECK_FALSE(momenta::can::analyse(t, timing::BusRates{0u, 0u}).fits);
}
