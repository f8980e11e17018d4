// DurationHistogram percentiles against an independent reference: the nearest-rank
// percentile of the sorted samples. The histogram may round up by less than one bin,
// never down, and never above the exact maximum.
#include "momenta/hal/duration_histogram.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <CppUTest/TestHarness.h>

using momenta::platform::DurationHistogram;

namespace {
std::int64_t nearest_rank(std::vector<std::int64_t> v, double p) {
  std::sort(v.begin(), v.end());
  std::size_t rank = static_cast<std::size_t>(std::ceil(p * static_cast<double>(v.size())));
  if (rank < 1) rank = 1;
  return v[rank - 1];
}

template <std::size_t Bins>
void check_against_reference(const DurationHistogram<Bins>& h, const std::vector<std::int64_t>& v) {
  const double ps[] = {0.01, 0.5, 0.9, 0.99, 0.999, 1.0};
  const std::int64_t max = *std::max_element(v.begin(), v.end());
  for (double p : ps) {
    const std::int64_t exact = nearest_rank(v, p);
    const std::int64_t got = h.percentile_ns(p);
    CHECK_TRUE(got >= exact);
    CHECK_TRUE(got <= max);
    if (exact < static_cast<std::int64_t>(Bins) * h.bin_width_ns()) {
      CHECK_TRUE(got - exact < h.bin_width_ns());
    } else {
      CHECK_EQUAL(max, got);  // ranks in the overflow bin report the exact maximum
    }
  }
}
}  // namespace

TEST_GROUP(DurationHistogram){};

TEST(DurationHistogram, PercentilesMatchSortedReference) {
  std::mt19937_64 rng(42);
  std::lognormal_distribution<double> latency(std::log(20000.0), 0.6);  // ~20 us, long tail
  DurationHistogram<500> h(1000);  // 0..500 us in 1 us bins
  std::vector<std::int64_t> samples;
  for (int i = 0; i < 20000; ++i) {
    const auto s = static_cast<std::int64_t>(latency(rng));
    samples.push_back(s);
    h.add(s);
  }
  CHECK_EQUAL(samples.size(), h.count());
  CHECK_EQUAL(*std::max_element(samples.begin(), samples.end()), h.max_ns());
  CHECK_EQUAL(*std::min_element(samples.begin(), samples.end()), h.min_ns());
  check_against_reference(h, samples);
}

TEST(DurationHistogram, TailBeyondTheBinsIsCountedAndReportedExactly) {
  DurationHistogram<10> h(100);  // 0..1 us
  std::vector<std::int64_t> samples;
  for (int i = 0; i < 990; ++i) samples.push_back(50 + (i % 900));
  for (int i = 0; i < 10; ++i) samples.push_back(5000 + 1000 * i);  // 1 % far tail
  for (auto s : samples) h.add(s);
  std::size_t beyond = 0;
  for (auto s : samples) beyond += s >= 1000 ? 1 : 0;
  CHECK_EQUAL(beyond, h.overflow_count());
  CHECK_EQUAL(14000, h.max_ns());
  CHECK_EQUAL(14000, h.percentile_ns(1.0));
  check_against_reference(h, samples);
}

TEST(DurationHistogram, EdgeCases) {
  DurationHistogram<4> h(0);  // width <= 0 becomes 1 ns
  CHECK_EQUAL(1, h.bin_width_ns());
  CHECK_EQUAL(0, h.percentile_ns(0.5));  // empty
  h.add(-7);                             // clock read out of order: clamped, counted
  CHECK_EQUAL(1u, h.negative_count());
  CHECK_EQUAL(0, h.max_ns());
  h.add(3);
  CHECK_EQUAL(0, h.percentile_ns(0.0));   // p <= 0: the minimum
  CHECK_EQUAL(3, h.percentile_ns(7.0));   // p > 1 clamped
  CHECK_EQUAL(0, h.percentile_ns(0.5));   // rank 1 of 2
  CHECK_EQUAL(3, h.percentile_ns(0.51));  // rank 2 of 2
  CHECK_EQUAL(0, h.percentile_ns(std::nan("")));  // NaN treated as p <= 0
  h.clear();
  CHECK_EQUAL(0u, h.count());
}
