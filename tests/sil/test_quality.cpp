// Quality report aggregation (sim/runner quality.h) on a hand-made shard pair: the merge of two
// known shard files gives the totals counted by hand below (each expected value is worked
// out in the comment next to it, from the records, not from the code); merge refuses
// duplicate draws and shards of another sweep; the Poisson bound against its closed form.
#include <momenta/sim/runner/quality.h>

#include <cmath>
#include <string>
#include <vector>

#include <CppUTest/TestHarness.h>

namespace {

using namespace momenta::sil_runner;

QualityRun run(const char* est, bool det, double delay, bool fi, int fp, double free_s, bool sdet, double sdelay,
               int sfp) {
  QualityRun r;
  r.estimator = est;
  r.detected = det;
  r.delay_ms = det ? delay : -1.0;
  r.true_link = "panda_link4";
  r.isolated_link = det ? (fi ? "panda_link3" : "panda_link4") : "none";
  r.false_isolation = fi;
  r.false_positives = fp;
  r.collision_free_s = free_s;
  r.sigma_detected = sdet;
  r.sigma_delay_ms = sdet ? sdelay : -1.0;
  r.sigma_false_positives = sfp;
  return r;
}

QualityRecord record(int index, double force, double visibility, double min_delay, bool friction,
                     const QualityRun& obs, const QualityRun& nd) {
  QualityRecord r;
  r.draw.index = index;
  r.draw.seed = 1000 + static_cast<unsigned long long>(index);
  r.draw.link = "panda_link4";
  r.draw.body = 3;
  r.draw.magnitude_N = force;
  r.draw.duration_s = 0.1;
  r.draw.t0_s = 1.5;
  r.draw.visibility = visibility;
  r.draw.min_delay_ms = min_delay;
  r.draw.friction = friction;
  r.runs = {obs, nd};
  // the runner's isolable link (isolable.h), here: link4 when the pulse is visible
  for (QualityRun& q : r.runs) q.isolable_link = visibility >= 1.0 ? "panda_link4" : "none";
  return r;
}

QualityShard shard(int index, std::vector<QualityRecord> records) {
  QualityShard s;
  s.runs_total = 4;
  s.shard_index = index;
  s.shard_count = 2;
  s.master_seed = 7;
  s.base_file = "base.json";
  s.contact_Nm = {4.35, 4.35, 4.35, 4.35, 0.6, 0.6, 0.6};
  s.sigma_threshold_W = 2.0;
  s.records = std::move(records);
  return s;
}

const char* O = "observer";
const char* N = "numerical_differentiation";

// Shard 0 holds draws 0 and 2, shard 1 draws 1 and 3 (collision-free time 1 h, 0.5 h, 1 h, 0.5 h).
//   draw  force  visible  min delay  friction | observer: det delay FI FP | sigma det delay FP | ND: ...
//   0     4 N    0.5      -          off      | no  -   -  1              | no  -  0           | yes 30 FI 2 | yes 50 1
//   1     15 N   1.5      20 ms      off      | no  -   -  0              | no  -  0           | yes 25 -  0 | yes 60 0
//   2     50 N   3        10 ms      on       | yes 12  -  0              | yes 40 0           | yes 20 FI 3 | no  -  2
//   3     100 N  10       2 ms       on       | yes 4   -  0              | yes 30 0           | yes 8  -  1 | no  -  0
std::vector<QualityShard> hand_made_pair() {
  return {shard(0, {record(0, 4.0, 0.5, -1.0, false, run(O, false, 0, false, 1, 3600, false, 0, 0),
                           run(N, true, 30, true, 2, 3600, true, 50, 1)),
                    record(2, 50.0, 3.0, 10.0, true, run(O, true, 12, false, 0, 1800, true, 40, 0),
                           run(N, true, 20, true, 3, 1800, false, 0, 2))}),
          shard(1, {record(1, 15.0, 1.5, 20.0, false, run(O, false, 0, false, 0, 3600, false, 0, 0),
                           run(N, true, 25, false, 0, 3600, true, 60, 0)),
                    record(3, 100.0, 10.0, 2.0, true, run(O, true, 4, false, 0, 1800, true, 30, 0),
                           run(N, true, 8, false, 1, 1800, false, 0, 0))})};
}

// Through the file format: serialise each shard, parse it back (what --merge reads).
std::vector<QualityShard> through_files(const std::vector<QualityShard>& in) {
  std::vector<QualityShard> out;
  for (const QualityShard& s : in) {
    QualityShard p;
    std::string error;
    CHECK_TEXT(parse_quality_shard(quality_shard_json(s), "shard", p, error), error.c_str());
    out.push_back(p);
  }
  return out;
}

const DetectorAggregate& find(const QualityAggregate& a, const std::string& name) {
  for (const DetectorAggregate& d : a.detectors) {
    if (d.name == name) return d;
  }
  FAIL(("no detector " + name).c_str());
  return a.detectors.front();
}

}  // namespace

TEST_GROUP(QualityMerge){};

TEST(QualityMerge, HandMadeShardPairGivesHandCountedTotals) {
  QualityShard merged;
  std::string error;
  CHECK_TEXT(merge_quality_shards(through_files(hand_made_pair()), merged, error), error.c_str());
  LONGS_EQUAL(4, merged.records.size());
  for (int k = 0; k < 4; ++k) LONGS_EQUAL(k, merged.records[static_cast<std::size_t>(k)].draw.index);  // sorted
  const QualityAggregate a = aggregate_quality(merged);
  LONGS_EQUAL(4, a.draws);
  LONGS_EQUAL(4, a.detectors.size());

  const DetectorAggregate& mo = find(a, "momentum/observer");
  LONGS_EQUAL(4, mo.events);
  LONGS_EQUAL(2, mo.detected);          // draws 2, 3
  LONGS_EQUAL(3, mo.visible);           // visibility >= 1: draws 1, 2, 3
  LONGS_EQUAL(2, mo.visible_detected);  // draw 1 missed
  LONGS_EQUAL(1, a.missed_visible.size());
  LONGS_EQUAL(1, a.missed_visible[0]);
  // force bins [0,5) [5,10) [10,20) [20,40) [40,80) [80,inf): 4 N, 15 N, 50 N, 100 N
  const std::vector<int> events = {1, 0, 1, 0, 1, 1}, detected = {0, 0, 0, 0, 1, 1};
  for (std::size_t b = 0; b < events.size(); ++b) {
    LONGS_EQUAL(events[b], mo.bin_events[b]);
    LONGS_EQUAL(detected[b], mo.bin_detected[b]);
  }
  DOUBLES_EQUAL(4.0, mo.delay_median_ms, 1e-12);  // {4, 12}: nearest rank ceil(0.5*2) = 1st
  DOUBLES_EQUAL(12.0, mo.delay_p90_ms, 1e-12);    // ceil(0.9*2) = 2nd
  DOUBLES_EQUAL(12.0, mo.delay_max_ms, 1e-12);
  DOUBLES_EQUAL(2.0, mo.excess_delay_median_ms, 1e-12);  // 12 - 10, 4 - 2
  // delay bins [0,5) [5,10) [10,20) ...: 4 ms -> 0, 12 ms -> 2
  LONGS_EQUAL(1, mo.delay_hist[0]);
  LONGS_EQUAL(1, mo.delay_hist[2]);
  LONGS_EQUAL(0, mo.false_isolations);
  LONGS_EQUAL(2, mo.isolable_detected);  // detected and visible: draws 2, 3 (isolable link4)
  LONGS_EQUAL(0, mo.isolable_mismatch);
  LONGS_EQUAL(1, mo.false_positives);
  DOUBLES_EQUAL(3.0, mo.collision_free_h, 1e-12);  // 1 + 0.5 + 1 + 0.5
  LONGS_EQUAL(0, mo.fp_friction);                  // draws 2, 3
  LONGS_EQUAL(1, mo.fp_no_friction);               // draws 0, 1
  DOUBLES_EQUAL(1.0, mo.free_h_friction, 1e-12);
  DOUBLES_EQUAL(2.0, mo.free_h_no_friction, 1e-12);

  const DetectorAggregate& mn = find(a, "momentum/numerical_differentiation");
  LONGS_EQUAL(4, mn.detected);
  LONGS_EQUAL(2, mn.false_isolations);  // draws 0, 2
  LONGS_EQUAL(3, mn.isolable_detected);  // draws 1, 2, 3 (draw 0 is not visible)
  LONGS_EQUAL(1, mn.isolable_mismatch);  // draw 2: isolated link3, isolable link4
  LONGS_EQUAL(6, mn.false_positives);   // 2 + 0 + 3 + 1
  LONGS_EQUAL(4, mn.fp_friction);       // 3 + 1
  DOUBLES_EQUAL(20.0, mn.delay_median_ms, 1e-12);  // {8, 20, 25, 30}: 2nd
  DOUBLES_EQUAL(30.0, mn.delay_p90_ms, 1e-12);     // ceil(3.6) = 4th

  const DetectorAggregate& eo = find(a, "energy/observer");
  LONGS_EQUAL(2, eo.detected);  // draws 2, 3
  LONGS_EQUAL(0, eo.false_positives);
  LONGS_EQUAL(-1, eo.false_isolations);  // sigma does not isolate
  DOUBLES_EQUAL(30.0, eo.delay_median_ms, 1e-12);  // {30, 40}
  const DetectorAggregate& en = find(a, "energy/numerical_differentiation");
  LONGS_EQUAL(2, en.detected);         // draws 0, 1
  LONGS_EQUAL(3, en.false_positives);  // 1 + 0 + 2 + 0
}

TEST(QualityMerge, RefusesDuplicatesAndForeignShards) {
  std::vector<QualityShard> pair = hand_made_pair();
  QualityShard merged;
  std::string error;
  std::vector<QualityShard> dup = {pair[0], pair[0]};
  CHECK_FALSE(merge_quality_shards(dup, merged, error));
  CHECK(error.find("more than one shard") != std::string::npos);
  std::vector<QualityShard> foreign = pair;
  foreign[1].master_seed = 8;
  CHECK_FALSE(merge_quality_shards(foreign, merged, error));
  CHECK(error.find("another sweep") != std::string::npos);
  QualityShard bad;
  CHECK_FALSE(parse_quality_shard("{\"format\": \"something else\"}", "x.json", bad, error));
  CHECK(error.find("x.json") != std::string::npos);
  CHECK_FALSE(parse_quality_shard("{\"format\": \"momenta-quality-shard/3\"}", "y.json", bad, error));
  CHECK(error.find("runs_total") != std::string::npos);
}

TEST(QualityMerge, PoissonUpperBoundMatchesClosedForms) {
  // k = 0: P(X = 0) = exp(-lambda) = 0.05  =>  lambda = ln 20 = 2.995732
  DOUBLES_EQUAL(std::log(20.0) / 2.0, poisson_upper95(0, 2.0), 1e-9);
  // k = 1: exp(-lambda)(1 + lambda) = 0.05  =>  lambda = 4.743865 (check the identity)
  const double l1 = poisson_upper95(1, 1.0);
  DOUBLES_EQUAL(0.05, std::exp(-l1) * (1.0 + l1), 1e-9);
  // large k: between the normal approximation's k + 1.645 sqrt(k) and that + 2 (continuity,
  // skewness), and above k itself (the 95 % upper bound of 1000 events is ~1053)
  const double l1000 = poisson_upper95(1000, 1.0);
  CHECK(l1000 > 1000.0 + 1.645 * std::sqrt(1000.0));
  CHECK(l1000 < 1000.0 + 1.645 * std::sqrt(1000.0) + 2.0);
}

// ISO/TS 15066 Annex A transient impact. Expected values worked out by hand from the
// standard's figures (Table A.3: hand/fingers m_H = 0.6 kg; Table A.2: K_H = 75 N/mm,
// quasi-static 140 N and 190 N/cm^2 for the back of the hand, transient = 2x; face: no
// transient contact permitted) and the energy balance 1/2 mu v^2 = 1/2 F^2 / K_H.
TEST(QualityMerge, AnnexAImpactFollowsTheEnergyBalanceAndTheTransientLimits) {
  RegionImpact i;
  std::string error;
  // m_R = 2 kg, v = 0.5 m/s: mu = 1/(1/2 + 1/0.6) = 6/13 kg, F = 0.5 sqrt(6/13 * 75000) = 93.026 N
  CHECK_TEXT(annex_a_impact("hand_finger", 2.0, 0.5, 1.0, i, error), error.c_str());
  const double mu = 1.0 / (1.0 / 2.0 + 1.0 / 0.6);
  DOUBLES_EQUAL(0.5 * mu * 0.25, 0.5 * i.force_N * i.force_N / 75000.0, 1e-9);  // energy stored = kinetic
  DOUBLES_EQUAL(93.026, i.force_N, 1e-3);
  DOUBLES_EQUAL(280.0, i.limit_force_N, 1e-12);            // 2 x 140 N
  DOUBLES_EQUAL(380.0, i.limit_pressure_N_per_cm2, 1e-12);  // 2 x 190 N/cm^2
  CHECK(i.within_limits);
  // v = 2 m/s: F = 372.1 N > 280 N
  CHECK(annex_a_impact("hand_finger", 2.0, 2.0, 1.0, i, error));
  CHECK_FALSE(i.within_limits);
  // pressure alone: v = 0.52 m/s on 0.25 cm^2: F = 96.75 N (< 280) but 387 N/cm^2 > 380
  CHECK(annex_a_impact("hand_finger", 2.0, 0.52, 0.25, i, error));
  CHECK(i.force_N < 280.0);
  CHECK(i.pressure_N_per_cm2 > 380.0);
  CHECK_FALSE(i.within_limits);
  // face: any transient contact fails; no motion towards it: no impact, passes
  CHECK(annex_a_impact("face", 2.0, 0.01, 1.0, i, error));
  CHECK_FALSE(i.within_limits);
  CHECK(annex_a_impact("face", 2.0, 0.0, 1.0, i, error));
  CHECK(i.within_limits);
  DOUBLES_EQUAL(0.0, i.force_N, 0.0);
  // bad input: a clear error, no verdict
  CHECK_FALSE(annex_a_impact("elbow_of_nowhere", 2.0, 0.5, 1.0, i, error));
  CHECK(error.find("elbow_of_nowhere") != std::string::npos);
  CHECK_FALSE(annex_a_impact("chest", -1.0, 0.5, 1.0, i, error));
}

namespace {
QualityRecord region_record(int index, const char* region, double v, bool within, bool scripted_within) {
  QualityRecord r = record(index, 20.0, 2.0, 10.0, false, run(O, true, 10, false, 0, 3600, true, 20, 0),
                           run(N, true, 12, false, 0, 3600, true, 22, 0));
  r.draw.region = region;
  r.draw.impact.speed_m_s = v;
  r.draw.impact.force_N = v * 100.0;  // any positive figure for an impact; the verdict is the flag
  r.draw.impact.limit_force_N = std::string(region) == "face" ? 0.0 : 280.0;
  r.draw.impact.within_limits = within;
  r.runs[0].scripted_within_region_limits = scripted_within;
  r.runs[1].scripted_within_region_limits = !scripted_within;  // the ND run must not be counted
  return r;
}
}  // namespace

// Hand-made runs with known ISO verdicts, as two shards through the file format:
//   draw region       impact  within | scripted (observer) within
//   0    hand_finger  yes     yes    | yes
//   1    hand_finger  yes     no     | no
//   2    face         yes     no     | no
//   3    chest        no (v=0) -     | yes
//   4    chest        yes     yes    | yes
// per region: face 1 draw, 1 impact, 0 within -> 0 %; chest 2, 1, 1 -> 100 % (no impact
// passes); hand 2, 2, 1 -> 50 %; all: 5 draws, 4 impacts, 2 within -> (5 - 4 + 2)/5 = 60 %.
TEST(QualityMerge, IsoPassRatePerRegionFromHandMadeRuns) {
  std::vector<QualityShard> pair = {
      shard(0, {region_record(0, "hand_finger", 0.5, true, true), region_record(2, "face", 0.2, false, false),
                region_record(4, "chest", 0.3, true, true)}),
      shard(1, {region_record(1, "hand_finger", 2.0, false, false), region_record(3, "chest", 0.0, true, true)})};
  for (QualityShard& s : pair) s.runs_total = 5;
  QualityShard merged;
  std::string error;
  CHECK_TEXT(merge_quality_shards(through_files(pair), merged, error), error.c_str());
  const QualityAggregate a = aggregate_quality(merged);
  LONGS_EQUAL(4, a.regions.size());  // body_regions.h order, drawn regions only, then "all"
  STRCMP_EQUAL("face", a.regions[0].region.c_str());
  STRCMP_EQUAL("chest", a.regions[1].region.c_str());
  STRCMP_EQUAL("hand_finger", a.regions[2].region.c_str());
  STRCMP_EQUAL("all", a.regions[3].region.c_str());
  const RegionAggregate &face = a.regions[0], &chest = a.regions[1], &hand = a.regions[2], &all = a.regions[3];
  LONGS_EQUAL(1, face.draws);
  LONGS_EQUAL(1, face.impacts);
  LONGS_EQUAL(0, face.impacts_within);
  DOUBLES_EQUAL(0.0, face.pass_rate(), 1e-12);
  CHECK(std::isinf(face.max_impact_ratio));  // transient contact with the face is not permitted
  LONGS_EQUAL(2, chest.draws);
  LONGS_EQUAL(1, chest.impacts);
  DOUBLES_EQUAL(1.0, chest.pass_rate(), 1e-12);
  LONGS_EQUAL(2, chest.scripted_within);
  LONGS_EQUAL(2, hand.draws);
  LONGS_EQUAL(1, hand.impacts_within);
  DOUBLES_EQUAL(0.5, hand.pass_rate(), 1e-12);
  LONGS_EQUAL(1, hand.scripted_within);  // observer runs only
  DOUBLES_EQUAL(200.0 / 280.0, hand.max_impact_ratio, 1e-12);
  LONGS_EQUAL(5, all.draws);
  LONGS_EQUAL(4, all.impacts);
  LONGS_EQUAL(2, all.impacts_within);
  DOUBLES_EQUAL(0.6, all.pass_rate(), 1e-12);
  LONGS_EQUAL(3, all.scripted_within);
  // the markdown table carries the overall rate
  CHECK(quality_markdown(merged, a).find("| **all** | 5 | 4 | 2/4 | 60.0 % | 3/5 |") != std::string::npos);
  // a shard naming a region that does not exist is refused with where and why
  std::string text = quality_shard_json(pair[0]);
  const std::size_t at = text.find("\"hand_finger\"");
  CHECK(at != std::string::npos);
  text.replace(at, 13, "\"tentacle\"");
  QualityShard bad;
  CHECK_FALSE(parse_quality_shard(text, "z.json", bad, error));
  CHECK(error.find("z.json") != std::string::npos);
  CHECK(error.find("tentacle") != std::string::npos);
}
