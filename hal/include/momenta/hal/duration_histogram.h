// Momenta HAL — fixed-size histogram of durations (wake-up latency, compute time) with
// percentiles, for the timing reports. No heap: the bins live in the object.
//
// Bins are linear, bin_width_ns wide; samples >= Bins * bin_width_ns go to one overflow
// bin. min and max are exact. percentile_ns(p) is the nearest-rank percentile rounded UP to
// its bin's upper edge (conservative for a latency budget) and never above the exact max:
// the true nearest-rank value v satisfies v <= percentile_ns(p) <= v + bin_width_ns for
// samples inside the bin range, and percentile_ns(p) == max for ranks in the overflow bin.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

namespace momenta {
namespace platform {

template <std::size_t Bins>
class DurationHistogram {
  static_assert(Bins >= 1, "DurationHistogram needs at least one bin");

 public:
  // bin_width_ns <= 0 is replaced by 1 ns (documented: never divides by zero).
  explicit DurationHistogram(std::int64_t bin_width_ns)
      : bin_width_ns_(bin_width_ns > 0 ? bin_width_ns : 1) {}

  // Negative samples (a clock read out of order) are clamped to 0 and counted.
  void add(std::int64_t sample_ns) {
    if (sample_ns < 0) {
      ++negative_;
      sample_ns = 0;
    }
    const std::int64_t index = sample_ns / bin_width_ns_;
    if (index >= static_cast<std::int64_t>(Bins)) {
      ++overflow_;
    } else {
      ++bins_[static_cast<std::size_t>(index)];
    }
    if (count_ == 0 || sample_ns > max_ns_) max_ns_ = sample_ns;
    if (count_ == 0 || sample_ns < min_ns_) min_ns_ = sample_ns;
    ++count_;
  }

  void clear() { *this = DurationHistogram(bin_width_ns_); }

  // p in [0, 1] (clamped; NaN counts as 0); 0 when empty.
  std::int64_t percentile_ns(double p) const {
    if (count_ == 0) return 0;
    if (std::isnan(p) || p <= 0.0) return min_ns_;  // isnan first: no FE_INVALID
    if (p > 1.0) p = 1.0;
    // Nearest rank: the smallest rank r with r >= p * count (1-based).
    const double exact_rank = p * static_cast<double>(count_);
    std::uint64_t rank = static_cast<std::uint64_t>(exact_rank);
    if (static_cast<double>(rank) < exact_rank) ++rank;
    if (rank < 1) rank = 1;
    std::uint64_t cumulative = 0;
    for (std::size_t i = 0; i < Bins; ++i) {
      cumulative += bins_[i];
      if (cumulative >= rank) {
        const std::int64_t upper = static_cast<std::int64_t>(i + 1) * bin_width_ns_ - 1;
        return upper < max_ns_ ? upper : max_ns_;
      }
    }
    return max_ns_;  // the rank lies in the overflow bin
  }

  std::uint64_t count() const { return count_; }
  std::uint64_t overflow_count() const { return overflow_; }
  std::uint64_t negative_count() const { return negative_; }
  std::int64_t max_ns() const { return max_ns_; }
  std::int64_t min_ns() const { return min_ns_; }
  std::int64_t bin_width_ns() const { return bin_width_ns_; }
  std::uint64_t bin(std::size_t i) const { return i < Bins ? bins_[i] : 0; }
  static constexpr std::size_t bins() { return Bins; }

 private:
  std::int64_t bin_width_ns_;
  std::uint64_t bins_[Bins] = {};
  std::uint64_t overflow_ = 0;
  std::uint64_t negative_ = 0;
  std::uint64_t count_ = 0;
  std::int64_t max_ns_ = 0;
  std::int64_t min_ns_ = 0;
};

}  // namespace platform
}  // namespace momenta
